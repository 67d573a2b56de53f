#include "perception/seg_baseline.hpp"

#include <cmath>
#include <unordered_map>

#include <Eigen/Eigenvalues>

namespace rescue {

std::vector<std::uint8_t> baseline_labels(const std::vector<float>& features,
                                          const BaselineOptions& o) {
  const size_t n = features.size() / kSegFeatures;
  std::vector<Eigen::Vector3d> p(n);
  for (size_t i = 0; i < n; ++i) {
    const float* f = &features[i * kSegFeatures];
    p[i] = Eigen::Vector3d(f[0], f[1], f[2]);
  }
  // A hash grid of radius-sized cells: neighbours lie in the 27 cells around a point's.
  const double cell = o.radius_m;
  auto key = [&](const Eigen::Vector3d& q, int dx, int dy, int dz) {
    const auto x = std::int64_t(std::floor(q.x() / cell)) + dx;
    const auto y = std::int64_t(std::floor(q.y() / cell)) + dy;
    const auto z = std::int64_t(std::floor(q.z() / cell)) + dz;
    return std::uint64_t((x & 0x1FFFFF) | ((y & 0x1FFFFF) << 21) | ((z & 0x1FFFFF) << 42));
  };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  for (size_t i = 0; i < n; ++i) grid[key(p[i], 0, 0, 0)].push_back(std::uint32_t(i));
  const double cos_h = std::cos(o.horizontal_max_deg * M_PI / 180.0);
  const double cos_r = std::cos(o.ramp_max_deg * M_PI / 180.0);
  const double cos_w = std::cos(o.wall_min_deg * M_PI / 180.0);
  const double r2 = o.radius_m * o.radius_m;
  std::vector<std::uint8_t> labels(n, std::uint8_t(SegClass::floor));
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    int count = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = grid.find(key(p[i], dx, dy, dz));
          if (it == grid.end()) continue;
          for (std::uint32_t j : it->second) {
            if ((p[j] - p[i]).squaredNorm() > r2) continue;
            mean += p[j];
            second += p[j] * p[j].transpose();
            ++count;
          }
        }
    const bool low = p[i].z() < o.floor_max_z_m;
    if (count < 3) {
      labels[i] = std::uint8_t(low ? SegClass::floor : SegClass::wall);
      continue;
    }
    mean /= count;
    const Eigen::Matrix3d cov = second / count - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
    const double nz = std::abs(solver.eigenvectors().col(0).z());  // smallest: the normal
    SegClass c;
    if (nz >= cos_h) {
      c = low ? SegClass::floor : SegClass::flat_ramp;
    } else if (nz >= cos_r) {
      c = SegClass::inclined_ramp;
    } else if (nz <= cos_w) {
      c = SegClass::wall;
    } else {  // edges and corners: the nearer of ramp and wall by tilt
      c = nz >= 0.5 * (cos_r + cos_w) ? SegClass::inclined_ramp : SegClass::wall;
    }
    labels[i] = std::uint8_t(c);
  }
  return labels;
}

}  // namespace rescue
