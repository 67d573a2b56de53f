#pragma once
// Drives through a list of waypoints with the source study's heading controller: forward at a
// fixed speed, turn the short way, turn rate proportional to the heading error, turn in place
// while the error is large.

#include <vector>

#include <Eigen/Core>

#include "engine/pose.hpp"
#include "robot/robot_params.hpp"

namespace rescue {

class RouteFollower {
 public:
  RouteFollower(const ControllerParams& params, std::vector<Eigen::Vector2d> waypoints_m);

  // The command for the robot at `pose`; advances past waypoints within the tolerance.
  // Returns a zero twist once the last waypoint is reached.
  Twist update(const Pose2& pose);

  bool done() const { return next_ >= waypoints_.size(); }
  size_t waypoints_reached() const { return next_; }
  size_t waypoint_count() const { return waypoints_.size(); }

  // The heading controller alone: the yaw rate (rad/s) for a heading error (rad).
  static double turn_rate(const ControllerParams& params, double heading_error_rad);

 private:
  ControllerParams params_;
  std::vector<Eigen::Vector2d> waypoints_;
  size_t next_ = 0;
};

}  // namespace rescue
