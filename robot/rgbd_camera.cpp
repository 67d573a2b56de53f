#include "robot/rgbd_camera.hpp"

#include <utility>

namespace rescue {

RgbdCamera::RgbdCamera(const CameraParams& params, Rng rng)
    : params_(params),
      intrinsics_(CameraIntrinsics::from_fov(params.width, params.height, params.hfov_deg,
                                             params.vfov_deg)),
      rng_(rng) {
  normal_table_.resize(1 << 16);
  for (float& value : normal_table_) value = float(rng_.normal());
  Transform T_link_optical = Transform::Identity();
  // Optical x = link -y, optical y = link -z, optical z = link x.
  T_link_optical.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T_body_camera_ = params.T_body_mount * T_link_optical;
}

void RgbdCamera::apply_sensor_model(DepthImage& depth) {
  const float min_z = float(params_.min_range_m), max_z = float(params_.max_range_m);
  const DepthNoiseParams& noise = params_.noise;
  const float a = float(noise.a_m), b = float(noise.b_per_m), c = float(noise.c_m);
  std::uint64_t bits = 0;
  int bits_left = 0;
  for (float& z : depth.pixels) {
    if (z < min_z || z > max_z) {
      z = 0.0f;
      continue;
    }
    if (!noise.enabled) continue;
    if (bits_left == 0) {
      bits = rng_.next_u64();
      bits_left = 4;
    }
    const float n = normal_table_[bits & 0xFFFF];
    bits >>= 16;
    --bits_left;
    const float noisy = z + (a + b * (z - c) * (z - c)) * n;
    z = (noisy >= min_z && noisy <= max_z) ? noisy : 0.0f;
  }
}

void RgbdCamera::capture(OffscreenRenderer& renderer, const Transform& T_world_body, double time_s,
                         RenderMode mode, CameraFrame& frame) {
  frame.index = frames_++;
  frame.time_s = time_s;
  frame.T_world_camera = T_world_body * T_body_camera_;
  renderer.render(intrinsics_, frame.T_world_camera, mode, render_);
  apply_sensor_model(render_.depth);
  std::swap(frame.depth, render_.depth);
  std::swap(frame.color, render_.color);
  std::swap(frame.labels, render_.labels);
}

}  // namespace rescue
