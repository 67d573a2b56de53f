#pragma once
// Pinhole camera intrinsics. Image coordinates: u right, v down, pixel (i, j) covers
// [i, i + 1) x [j, j + 1). Camera (optical) frame: x right, y down, z forward, metres.

#include <cmath>

#include <Eigen/Core>

#include "engine/pose.hpp"

namespace rescue {

struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0;  // focal lengths (pixels)
  double cx = 0, cy = 0;  // principal point (pixels)

  // Intrinsics of a centred pinhole with the given full fields of view (degrees).
  static CameraIntrinsics from_fov(int width, int height, double hfov_deg, double vfov_deg) {
    CameraIntrinsics k;
    k.width = width;
    k.height = height;
    k.fx = 0.5 * width / std::tan(0.5 * deg_to_rad(hfov_deg));
    k.fy = 0.5 * height / std::tan(0.5 * deg_to_rad(vfov_deg));
    k.cx = 0.5 * width;
    k.cy = 0.5 * height;
    return k;
  }

  // The optical-frame point seen at the centre of pixel (u, v) at depth z_m.
  Eigen::Vector3d back_project(int u, int v, double z_m) const {
    return {(u + 0.5 - cx) / fx * z_m, (v + 0.5 - cy) / fy * z_m, z_m};
  }
};

}  // namespace rescue
