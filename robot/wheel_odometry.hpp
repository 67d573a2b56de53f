#pragma once
// Odometry: integrates wheel rates (distance) and a yaw-rate gyro or the wheels (heading) into
// a planar pose, with optional noise.

#include "engine/pose.hpp"
#include "engine/random.hpp"
#include "robot/p3at.hpp"
#include "robot/robot_params.hpp"

namespace rescue {

class WheelOdometry {
 public:
  // `start_z_m`: the chassis centre's height at the start.
  WheelOdometry(const WheelParams& wheels, const OdometryParams& params, const Pose2& start,
                double start_z_m, Rng rng);

  // Integrates wheel rates and the chassis' true angular velocity in its own axes (rad/s;
  // the gyro reads its up axis with its noise and bias, the others exactly) held for dt_s
  // seconds (midpoint rule). `pitch_rad` and `roll_rad` are the chassis attitude an IMU
  // reports (exact here): on a slope the wheel distance is split into its horizontal and
  // vertical parts, so the odometry also tracks height, and the heading's rate is the body
  // rates' yaw-pitch-roll rate (tilted, the chassis turns about its own up axis, not the
  // vertical: a heading from that axis' rate alone is 1.1 deg off after an eighth of a turn on
  // a 15.8 deg ramp, and stays off once the robot leaves it).
  void update(const WheelRates& rates, const Eigen::Vector3d& true_body_rates_radps,
              double pitch_rad, double roll_rad, double dt_s);

  const Pose2& pose() const { return pose_; }
  double z_m() const { return z_m_; }
  // Moves the height by dz_m (a correction from outside the wheels: HeightAnchor).
  void correct_height(double dz_m) { z_m_ += dz_m; }
  // Moves the position by (dx_m, dy_m) and turns the heading by dyaw_rad (world frame; a
  // correction from outside the wheels: WallMatcher).
  void correct_pose(double dx_m, double dy_m, double dyaw_rad) {
    pose_.x_m += dx_m;
    pose_.y_m += dy_m;
    pose_.yaw_rad = wrap_angle_rad(pose_.yaw_rad + dyaw_rad);
  }
  // The odometry's 3D chassis pose: its x, y, yaw and height with the IMU's roll and pitch.
  Transform T_world_body() const;
  double distance_m() const { return distance_m_; }

 private:
  WheelParams wheels_;
  OdometryParams params_;
  Pose2 pose_;
  double z_m_ = 0.0;
  double pitch_rad_ = 0.0, roll_rad_ = 0.0;
  double distance_m_ = 0.0;
  Rng rng_;
};

}  // namespace rescue
