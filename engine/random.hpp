#pragma once
// Seeded random numbers: xoshiro256++ seeded through splitmix64. Fast enough for per-pixel
// sensor noise, and the same sequence on every platform (unlike std:: distributions).

#include <cstdint>

namespace rescue {

class Rng {
 public:
  explicit Rng(std::uint64_t seed);

  std::uint64_t next_u64();
  // Uniform in [0, 1).
  double uniform();
  // Standard normal (mean 0, sigma 1), Marsaglia's polar method.
  double normal();
  // A new generator whose stream is independent of this one (for one module of a run).
  Rng split();

 private:
  std::uint64_t s_[4];
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

// Mixes a seed with a stream name so that modules get different, reproducible streams.
std::uint64_t derive_seed(std::uint64_t seed, const char* stream);

}  // namespace rescue
