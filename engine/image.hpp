#pragma once
// Plain image containers passed between modules. Row-major, row 0 at the top.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rescue {

template <typename Pixel>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<Pixel> pixels;  // width * height, row-major

  Image() = default;
  Image(int w, int h, Pixel fill = Pixel{})
      : width(w), height(h), pixels(std::size_t(w) * h, fill) {}
  Pixel& at(int u, int v) { return pixels[std::size_t(v) * width + u]; }
  const Pixel& at(int u, int v) const { return pixels[std::size_t(v) * width + u]; }
  bool empty() const { return pixels.empty(); }
};

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};

using ColorImage = Image<Rgb8>;
// Metric depth along the optical axis (m); 0 marks an invalid pixel.
using DepthImage = Image<float>;
// Per pixel: semantic class in the high 16 bits, instance id in the low 16 (see labels.hpp).
using LabelImage = Image<std::int32_t>;

}  // namespace rescue
