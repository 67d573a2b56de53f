#pragma once
// Structure-of-arrays point clouds and their construction from depth images.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "engine/camera_intrinsics.hpp"
#include "engine/image.hpp"
#include "engine/pose.hpp"

namespace rescue {

struct PointCloud {
  std::vector<float> x_m, y_m, z_m;  // one entry per point, in the cloud's frame
  std::vector<std::int32_t> labels;  // packed labels, or empty when unlabelled
  std::vector<std::uint8_t> rgb;     // 3 per point (red, green, blue), or empty
  size_t size() const { return x_m.size(); }
  void clear() {
    x_m.clear();
    y_m.clear();
    z_m.clear();
    labels.clear();
    rgb.clear();
  }
};

// Back-projects every `stride`-th valid pixel (depth > 0) of a depth image into the world
// frame. If `labels` is given (same size as depth) each point keeps its pixel's label.
// Reuses the storage of `out`.
void depth_to_world_points(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                           const Transform& T_world_camera, int stride, const LabelImage* labels,
                           PointCloud& out);

// Writes a binary little-endian PLY (x, y, z as float; red, green, blue as uchar and label as
// int when present) atomically.
void write_ply(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace rescue
