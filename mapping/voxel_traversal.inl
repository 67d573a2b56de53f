// 3D DDA used by the occupancy grid (included from occupancy_grid.hpp).
#pragma once

#include <cmath>
#include <limits>

namespace rescue {

template <typename Visit>
void traverse_voxels(const Eigen::Vector3d& from, const Eigen::Vector3d& to, Visit&& visit) {
  Eigen::Vector3i key(int(std::floor(from.x())), int(std::floor(from.y())),
                      int(std::floor(from.z())));
  const Eigen::Vector3i last(int(std::floor(to.x())), int(std::floor(to.y())),
                             int(std::floor(to.z())));
  const Eigen::Vector3d d = to - from;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;  // in units of the segment's length (t from 0 to 1)
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0) {
      step[a] = 1;
      t_delta[a] = 1.0 / d[a];
      t_max[a] = (std::floor(from[a]) + 1.0 - from[a]) / d[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      t_delta[a] = -1.0 / d[a];
      t_max[a] = (from[a] - std::floor(from[a])) / -d[a];
    } else {
      step[a] = 0;
      t_delta[a] = kInf;
      t_max[a] = kInf;
    }
  }
  // The number of voxel boundaries crossed bounds the loop against rounding.
  int remaining = std::abs(last.x() - key.x()) + std::abs(last.y() - key.y()) +
                  std::abs(last.z() - key.z());
  if (!visit(key)) return;
  while (remaining > 0) {
    const double t = std::min(t_max.x(), std::min(t_max.y(), t_max.z()));
    if (t > 1.0) break;  // rounding: the segment ends in the current voxel
    for (int a = 0; a < 3; ++a) {
      if (t_max[a] == t) {
        key[a] += step[a];
        t_max[a] += t_delta[a];
        --remaining;
      }
    }
    if (!visit(key)) return;
  }
}

}  // namespace rescue
