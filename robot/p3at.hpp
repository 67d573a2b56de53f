#pragma once
// The Pioneer P3-AT in the physics world: a chassis box and four wheel cylinders on hinge
// motors, driven skid-steer by a (v, omega) command.

#include <array>

#include "engine/physics_world.hpp"
#include "engine/pose.hpp"
#include "robot/robot_params.hpp"

namespace rescue {

// Wheel rates (rad/s, positive rolls the robot forwards), mean of each side's two wheels.
struct WheelRates {
  double left_radps = 0.0;
  double right_radps = 0.0;
  // Each wheel's own rate (front-left, rear-left, front-right, rear-right) when per_wheel.
  bool per_wheel = false;
  std::array<double, 4> wheel_radps{};
};

// "front_left", "rear_left", "front_right", "rear_right" for wheels 0-3.
const char* wheel_name(int wheel);

class P3at {
 public:
  // Places the robot with its wheels on the ground at `ground_z_m` below `start`.
  P3at(PhysicsWorld& physics, const RobotParams& params, const Pose2& start, double ground_z_m);

  // Puts the robot back at rest at `start`, wheels on the ground at ground_z_m (as built).
  void place(const Pose2& start, double ground_z_m);

  // Sets the wheel speed targets for a body velocity (kinematic skid-steer model with the real
  // track); the motors approach them at the acceleration limit, one step_motors() at a time.
  void command(const Twist& twist);
  // Moves the motors' set points towards the targets by at most the acceleration limit over
  // dt_s; call once per physics step, before it.
  void step_motors(double dt_s);
  const Twist& last_command() const { return command_; }
  // A jammed wheel (0 front-left, 1 rear-left, 2 front-right, 3 rear-right): its motor holds
  // it at rest with its full torque whatever the command (fault injection).
  void set_wheel_stuck(int wheel, bool stuck) { stuck_.at(size_t(wheel)) = stuck; }
  bool wheel_stuck(int wheel) const { return stuck_.at(size_t(wheel)); }
  // The rate a wheel's motor is driving it at (rad/s), as the firmware knows it.
  double wheel_set_radps(int wheel) const;

  Transform T_world_body() const;  // chassis centre; x forwards, y left, z up
  Pose2 pose2() const;             // true planar pose of the chassis centre
  Eigen::Vector3d velocity_mps() const;
  WheelRates wheel_rates() const;
  // The chassis' angular velocity in its own axes (rad/s; x forwards, y left, z up): what a
  // three-axis gyro on it measures.
  Eigen::Vector3d body_rates_radps() const;
  // Chassis attitude (rad) as an IMU reports it: pitch about y (positive nose down), roll
  // about x, in the yaw-pitch-roll convention of make_transform.
  double pitch_rad() const;
  double roll_rad() const;
  // True when the chassis' up axis is more than 60 deg from vertical.
  bool tipped_over() const;
  const RobotParams& params() const { return params_; }

 private:
  PhysicsWorld& physics_;
  RobotParams params_;
  BodyId chassis_ = -1;
  // Front-left, rear-left, front-right, rear-right.
  std::array<BodyId, 4> wheels_{};
  std::array<JointId, 4> hinges_{};
  std::array<bool, 4> stuck_{};
  Twist command_;
  double target_left_radps_ = 0.0, target_right_radps_ = 0.0;
  double set_left_radps_ = 0.0, set_right_radps_ = 0.0;
};

}  // namespace rescue
