#include "robot/wheel_odometry.hpp"

#include <algorithm>
#include <cmath>

namespace rescue {

WheelOdometry::WheelOdometry(const WheelParams& wheels, const OdometryParams& params,
                             const Pose2& start, double start_z_m, Rng rng)
    : wheels_(wheels), params_(params), pose_(start), z_m_(start_z_m), rng_(rng) {}

Transform WheelOdometry::T_world_body() const {
  return make_transform(Eigen::Vector3d(pose_.x_m, pose_.y_m, z_m_), roll_rad_, pitch_rad_,
                        pose_.yaw_rad);
}

void WheelOdometry::update(const WheelRates& rates, const Eigen::Vector3d& true_body_rates_radps,
                           double pitch_rad, double roll_rad, double dt_s) {
  pitch_rad_ = pitch_rad;
  roll_rad_ = roll_rad;
  const double left_m = rates.left_radps * wheels_.radius_m * dt_s;
  const double right_m = rates.right_radps * wheels_.radius_m * dt_s;
  double ds = 0.5 * (left_m + right_m);
  if (params_.linear_noise > 0) ds += params_.linear_noise * std::abs(ds) * rng_.normal();
  double dyaw = 0.0;
  if (params_.yaw_source == YawSource::gyro) {
    double up = true_body_rates_radps.z() + params_.gyro_bias_radps;
    if (params_.gyro_noise_radps > 0) up += params_.gyro_noise_radps * rng_.normal();
    // The heading's rate (yaw of yaw-pitch-roll) from the body rates at the IMU's attitude.
    const double left = true_body_rates_radps.y();
    dyaw = (left * std::sin(roll_rad) + up * std::cos(roll_rad)) /
           std::max(std::cos(pitch_rad), 0.1) * dt_s;
  } else {
    dyaw = (right_m - left_m) / params_.effective_track_m;
    if (params_.angular_noise > 0) dyaw += params_.angular_noise * std::abs(dyaw) * rng_.normal();
  }
  const double mid_yaw = pose_.yaw_rad + 0.5 * dyaw;
  // Positive pitch is nose down (rotation about the body's y axis): moving forward descends.
  const double horizontal = ds * std::cos(pitch_rad);
  z_m_ -= ds * std::sin(pitch_rad);
  pose_.x_m += horizontal * std::cos(mid_yaw);
  pose_.y_m += horizontal * std::sin(mid_yaw);
  pose_.yaw_rad = wrap_angle_rad(pose_.yaw_rad + dyaw);
  distance_m_ += std::abs(ds);
}

}  // namespace rescue
