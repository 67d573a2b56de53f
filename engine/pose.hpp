#pragma once
// Plain geometric data shared by every module: rigid poses, planar poses and velocity commands.

#include <Eigen/Geometry>

namespace rescue {

// A rigid transform. `T_a_b` maps coordinates in frame b into frame a (metres).
using Transform = Eigen::Isometry3d;

// A pose on the floor plane: position (m) and heading (rad, counter-clockwise from +x).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// A body velocity command: forward speed (m/s) and yaw rate (rad/s, counter-clockwise).
struct Twist {
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

// Wraps an angle to (-pi, pi].
double wrap_angle_rad(double angle_rad);

// Degrees to radians and back.
constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double deg) {
  return deg * kPi / 180.0;
}
constexpr double rad_to_deg(double rad) {
  return rad * 180.0 / kPi;
}

// Heading (rad) of a transform's x axis projected on the floor plane.
double yaw_of(const Transform& T_world_body);

// A transform from a translation (m) and roll, pitch, yaw (rad, applied yaw * pitch * roll).
Transform make_transform(const Eigen::Vector3d& translation_m, double roll_rad, double pitch_rad,
                         double yaw_rad);

}  // namespace rescue
