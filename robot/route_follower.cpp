#include "robot/route_follower.hpp"

#include <algorithm>
#include <cmath>

namespace rescue {

RouteFollower::RouteFollower(const ControllerParams& params,
                             std::vector<Eigen::Vector2d> waypoints_m)
    : params_(params), waypoints_(std::move(waypoints_m)) {}

double RouteFollower::turn_rate(const ControllerParams& params, double heading_error_rad) {
  const double error = wrap_angle_rad(heading_error_rad);  // the short way round
  double rate = params.heading_gain * error;
  rate = std::clamp(rate, -params.max_turn_rate_radps, params.max_turn_rate_radps);
  // A skid-steer robot needs a minimum yaw command to overcome its lateral friction.
  if (std::abs(rate) < params.min_turn_rate_radps && std::abs(error) > deg_to_rad(2.0)) {
    rate = std::copysign(params.min_turn_rate_radps, error);
  }
  return rate;
}

Twist RouteFollower::update(const Pose2& pose) {
  while (!done()) {
    const Eigen::Vector2d d = waypoints_[next_] - Eigen::Vector2d(pose.x_m, pose.y_m);
    if (d.norm() > params_.waypoint_tolerance_m) break;
    ++next_;
  }
  if (done()) return Twist{};
  const Eigen::Vector2d d = waypoints_[next_] - Eigen::Vector2d(pose.x_m, pose.y_m);
  const double error = wrap_angle_rad(std::atan2(d.y(), d.x()) - pose.yaw_rad);
  Twist twist;
  twist.omega_radps = turn_rate(params_, error);
  if (std::abs(error) <= deg_to_rad(params_.turn_in_place_above_deg)) {
    twist.v_mps = params_.speed_mps;
  }
  return twist;
}

}  // namespace rescue
