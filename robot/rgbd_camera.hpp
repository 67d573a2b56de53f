#pragma once
// The RGB-D camera (modelled on the ASUS Xtion): pinhole intrinsics from the fields of view,
// a mount on the chassis, range gating and range-dependent axial depth noise.

#include <cstdint>

#include "engine/camera_intrinsics.hpp"
#include "engine/offscreen_renderer.hpp"
#include "engine/random.hpp"
#include "robot/robot_params.hpp"

namespace rescue {

struct CameraFrame {
  std::int64_t index = 0;                            // frames captured so far by this camera
  double time_s = 0.0;                               // simulated time of capture
  Transform T_world_camera = Transform::Identity();  // true optical frame (z fwd, y down)
  ColorImage color;                                  // empty for a depth-only capture
  DepthImage depth;   // noisy metres; 0 outside [min_range, max_range] or nothing hit
  LabelImage labels;  // exact packed labels; empty for a depth-only capture
};

class RgbdCamera {
 public:
  RgbdCamera(const CameraParams& params, Rng rng);

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const CameraParams& params() const { return params_; }
  // Optical frame in the chassis frame: mount * (x right, y down, z forward).
  const Transform& T_body_camera() const { return T_body_camera_; }
  // Frames so far, rendered or skipped (the sensor's frame counter).
  std::int64_t frames_captured() const { return frames_; }

  // Renders the view from the chassis pose T_world_body and applies the sensor model.
  void capture(OffscreenRenderer& renderer, const Transform& T_world_body, double time_s,
               RenderMode mode, CameraFrame& frame);
  // Counts a frame that nobody reads without rendering it (its index is used up).
  void skip() { ++frames_; }

  // Applies range gating and noise to an exact depth image in place.
  void apply_sensor_model(DepthImage& depth);

 private:
  CameraParams params_;
  CameraIntrinsics intrinsics_;
  Transform T_body_camera_;
  Rng rng_;
  // Standard normal samples drawn once from rng_; each pixel's noise picks one with 16 random
  // bits (one generator call per four pixels: the per-pixel polar method halved the mission's
  // speed).
  std::vector<float> normal_table_;
  RenderOutput render_;
  std::int64_t frames_ = 0;
};

}  // namespace rescue
