#include "mapping/point_cloud.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include "engine/atomic_file.hpp"

namespace rescue {

void depth_to_world_points(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                           const Transform& T_world_camera, int stride, const LabelImage* labels,
                           PointCloud& out) {
  if (depth.width != intrinsics.width || depth.height != intrinsics.height) {
    throw std::invalid_argument("depth_to_world_points: image size differs from intrinsics");
  }
  if (labels && (labels->width != depth.width || labels->height != depth.height)) {
    throw std::invalid_argument("depth_to_world_points: label image size differs from depth");
  }
  if (stride < 1) throw std::invalid_argument("depth_to_world_points: stride must be >= 1");
  out.clear();
  const Eigen::Matrix3f R = T_world_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_world_camera.translation().cast<float>();
  const float inv_fx = float(1.0 / intrinsics.fx), inv_fy = float(1.0 / intrinsics.fy);
  for (int v = 0; v < depth.height; v += stride) {
    const float ry = (float(v) + 0.5f - float(intrinsics.cy)) * inv_fy;
    for (int u = 0; u < depth.width; u += stride) {
      const float z = depth.at(u, v);
      if (z <= 0.0f) continue;
      const float rx = (float(u) + 0.5f - float(intrinsics.cx)) * inv_fx;
      const Eigen::Vector3f p = R * Eigen::Vector3f(rx * z, ry * z, z) + t;
      out.x_m.push_back(p.x());
      out.y_m.push_back(p.y());
      out.z_m.push_back(p.z());
      if (labels) out.labels.push_back(labels->at(u, v));
    }
  }
}

void write_ply(const std::filesystem::path& path, const PointCloud& cloud) {
  const bool labelled = !cloud.labels.empty();
  const bool coloured = !cloud.rgb.empty();
  if ((labelled && cloud.labels.size() != cloud.size()) ||
      (coloured && cloud.rgb.size() != 3 * cloud.size())) {
    throw std::invalid_argument("write_ply: labels or colours do not match the points");
  }
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment rescue point cloud\n";
  header += "element vertex " + std::to_string(cloud.size()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (coloured) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (labelled) header += "property int label\n";
  header += "end_header\n";
  const size_t colour_at = 12, label_at = coloured ? 15 : 12;
  const size_t record = label_at + (labelled ? 4 : 0);
  std::vector<std::byte> bytes(header.size() + record * cloud.size());
  std::memcpy(bytes.data(), header.data(), header.size());
  std::byte* p = bytes.data() + header.size();
  for (size_t i = 0; i < cloud.size(); ++i, p += record) {
    std::memcpy(p, &cloud.x_m[i], 4);
    std::memcpy(p + 4, &cloud.y_m[i], 4);
    std::memcpy(p + 8, &cloud.z_m[i], 4);
    if (coloured) std::memcpy(p + colour_at, &cloud.rgb[3 * i], 3);
    if (labelled) std::memcpy(p + label_at, &cloud.labels[i], 4);
  }
  write_file_atomic(path, bytes);
}

}  // namespace rescue
