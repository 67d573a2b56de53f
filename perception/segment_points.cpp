#include <algorithm>
#include <numeric>

#include "engine/random.hpp"
#include "perception/dgcnn.hpp"

namespace rescue {

std::vector<std::uint8_t> segment_points(const Segmenter& segmenter,
                                         const std::vector<float>& features) {
  const DgcnnConfig& c = segmenter.config();
  const size_t F = size_t(c.in_features), n = features.size() / F;
  if (features.size() % F != 0) throw std::invalid_argument("segment_points: ragged features");
  std::vector<std::uint8_t> labels(n, 0);
  if (n == 0) return labels;
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  Rng rng(0x5e9);
  for (size_t i = n; i > 1; --i) std::swap(order[i - 1], order[size_t(rng.uniform() * double(i))]);
  const size_t chunk = size_t(c.points);
  std::vector<float> block(chunk * F);
  for (size_t start = 0; start < n; start += chunk) {
    for (size_t i = 0; i < chunk; ++i) {
      // Padding repeats this chunk's own points (or, for a block smaller than one chunk, all).
      const size_t real = std::min(chunk, n - start);
      const std::uint32_t src = order[start + i % real];
      std::copy_n(&features[src * F], F, &block[i * F]);
    }
    const std::vector<std::uint8_t> predicted = segmenter.predict(block);
    for (size_t i = 0; i < std::min(chunk, n - start); ++i) labels[order[start + i]] = predicted[i];
  }
  return labels;
}

}  // namespace rescue
