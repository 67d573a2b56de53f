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
  WheelOdometry(const WheelParams& wheels, const OdometryParams& params, const Pose2& start,
                Rng rng);

  // Integrates wheel rates and the true yaw rate of the chassis (rad/s; the gyro reads it with
  // its noise and bias) held for dt_s seconds (midpoint rule).
  void update(const WheelRates& rates, double true_yaw_rate_radps, double dt_s);

  const Pose2& pose() const { return pose_; }
  double distance_m() const { return distance_m_; }

 private:
  WheelParams wheels_;
  OdometryParams params_;
  Pose2 pose_;
  double distance_m_ = 0.0;
  Rng rng_;
};

}  // namespace rescue
