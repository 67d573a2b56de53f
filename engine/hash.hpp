#pragma once
// FNV-1a, 64 bit: the hash of poses, maps and files across the project (determinism checks,
// the grid file's checksum).

#include <cstddef>
#include <cstdint>

namespace rescue {

inline constexpr std::uint64_t kFnvOffset = 0xCBF29CE484222325ull;

// Folds `size` bytes into `hash` (start from kFnvOffset) and returns it.
inline std::uint64_t fnv1a(std::uint64_t hash, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 0x100000001B3ull;
  return hash;
}

}  // namespace rescue
