#pragma once
// Robot parameters (format rescue-robot/1, assets/robots/p3at.yaml). Metres, kilograms,
// seconds, degrees in the file; radians after loading where the name says so.

#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "engine/pose.hpp"

namespace rescue {

struct ChassisParams {
  Eigen::Vector3d size_m{0.42, 0.28, 0.19};  // collision box: length, width, height
  double mass_kg = 12.0;
  double clearance_m = 0.08;  // bottom of the box above the ground
};

struct WheelParams {
  double radius_m = 0.11;
  double width_m = 0.08;
  double mass_kg = 0.5;
  double track_m = 0.40;      // distance between left and right wheel centres
  double wheelbase_m = 0.27;  // distance between front and rear axles
  double friction = 1.0;
  double max_torque_nm = 10.0;
  // Limit on the change of each wheel's rim speed (m/s^2), like the P3-AT firmware's
  // acceleration limit; a step command at full torque would pop a wheelie.
  double max_acceleration_mps2 = 0.5;
};

enum class YawSource { gyro, wheels };

struct OdometryParams {
  // Where the heading comes from: a yaw-rate gyro (as on P3-ATs with ARIA's gyro-corrected
  // odometry) or the wheel speeds alone, which a skid-steer robot's lateral slip makes poor.
  YawSource yaw_source = YawSource::gyro;
  // Track used to turn wheel speeds into a yaw rate. A skid-steer robot turns slower than its
  // wheel speeds say (lateral slip), so the effective track is wider than the real one; it is
  // calibrated by in-place turns (tests/robot_physics_test).
  double effective_track_m = 0.60;
  double linear_noise = 0.0;      // sigma of the per-step distance error, share of the distance
  double angular_noise = 0.0;     // wheels: sigma of the per-step yaw error, share of the increment
  double gyro_noise_radps = 0.0;  // gyro: white noise sigma of each reading (rad/s)
  double gyro_bias_radps = 0.0;   // gyro: constant bias (rad/s)
};

struct ControllerParams {
  int rate_hz = 30;
  double speed_mps = 0.2;
  double heading_gain = 1.5;  // yaw rate (rad/s) per rad of heading error
  double max_turn_rate_radps = 0.8;
  double min_turn_rate_radps = 0.15;  // below this a skid-steer robot does not turn at all
  double turn_in_place_above_deg = 25.0;
  double waypoint_tolerance_m = 0.12;
};

struct DepthNoiseParams {
  // Axial noise sigma(z) = a + b (z - c)^2 metres (Nguyen et al. 2012, Kinect-class sensors).
  bool enabled = true;
  double a_m = 0.0012;
  double b_per_m = 0.0019;
  double c_m = 0.4;
  double sigma_m(double z_m) const { return a_m + b_per_m * (z_m - c_m) * (z_m - c_m); }
};

struct CameraParams {
  int rate_hz = 30;
  int width = 640;
  int height = 480;
  double hfov_deg = 58.0;
  double vfov_deg = 45.0;
  double min_range_m = 0.8;
  double max_range_m = 3.5;
  Transform T_body_mount = Transform::Identity();  // camera link in the chassis frame
  DepthNoiseParams noise;
};

struct RobotParams {
  std::string name = "p3at";
  int tick_hz = 240;
  int solver_iterations = 30;
  ChassisParams chassis;
  WheelParams wheels;
  OdometryParams odometry;
  ControllerParams controller;
  CameraParams camera;
  std::string source;  // the file it came from
};

// Loads and validates a robot file; throws ConfigError ("file:line: field: expected").
RobotParams load_robot_params(const std::filesystem::path& path);
RobotParams parse_robot_params(const std::string& yaml_text, const std::string& source_name);

}  // namespace rescue
