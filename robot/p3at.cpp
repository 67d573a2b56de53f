#include "robot/p3at.hpp"

#include <algorithm>
#include <cmath>

namespace rescue {

namespace {
constexpr bool kLeftSide[4] = {true, true, false, false};
}

P3at::P3at(PhysicsWorld& physics, const RobotParams& params, const Pose2& start, double ground_z_m)
    : physics_(physics), params_(params) {
  const ChassisParams& c = params.chassis;
  const WheelParams& w = params.wheels;
  const double chassis_z = c.clearance_m + 0.5 * c.size_m.z();
  const Transform T_world_start = make_transform(
      Eigen::Vector3d(start.x_m, start.y_m, ground_z_m + chassis_z), 0, 0, start.yaw_rad);
  Material chassis_material;
  chassis_material.friction = 0.5;
  chassis_ = physics.add_dynamic_box(T_world_start, 0.5 * c.size_m, c.mass_kg, chassis_material);

  Material tyre;
  tyre.friction = w.friction;
  const double xs[4] = {0.5 * w.wheelbase_m, -0.5 * w.wheelbase_m, 0.5 * w.wheelbase_m,
                        -0.5 * w.wheelbase_m};
  for (int i = 0; i < 4; ++i) {
    const double y = (kLeftSide[i] ? 0.5 : -0.5) * w.track_m;
    const Eigen::Vector3d pivot_in_chassis(xs[i], y, w.radius_m - chassis_z);
    Transform T_world_wheel = T_world_start;
    T_world_wheel.translation() = T_world_start * pivot_in_chassis;
    wheels_[size_t(i)] =
        physics.add_dynamic_cylinder(T_world_wheel, w.radius_m, 0.5 * w.width_m, w.mass_kg, tyre);
    // The cylinder's axis is its local y, parallel to the chassis' y: rotation about +y rolls
    // the wheel forwards.
    hinges_[size_t(i)] =
        physics.add_hinge(chassis_, wheels_[size_t(i)], pivot_in_chassis, Eigen::Vector3d::UnitY(),
                          Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  }
  command(Twist{});
  step_motors(0.0);
}

void P3at::command(const Twist& twist) {
  command_ = twist;
  const WheelParams& w = params_.wheels;
  target_left_radps_ = (twist.v_mps - 0.5 * w.track_m * twist.omega_radps) / w.radius_m;
  target_right_radps_ = (twist.v_mps + 0.5 * w.track_m * twist.omega_radps) / w.radius_m;
}

void P3at::step_motors(double dt_s) {
  const WheelParams& w = params_.wheels;
  const double max_change = w.max_acceleration_mps2 / w.radius_m * dt_s;
  set_left_radps_ += std::clamp(target_left_radps_ - set_left_radps_, -max_change, max_change);
  set_right_radps_ += std::clamp(target_right_radps_ - set_right_radps_, -max_change, max_change);
  for (int i = 0; i < 4; ++i) {
    physics_.set_hinge_motor(hinges_[size_t(i)], kLeftSide[i] ? set_left_radps_ : set_right_radps_,
                             w.max_torque_nm);
  }
}

Transform P3at::T_world_body() const {
  return physics_.body_pose(chassis_);
}

Pose2 P3at::pose2() const {
  const Transform T = T_world_body();
  return Pose2{T.translation().x(), T.translation().y(), yaw_of(T)};
}

Eigen::Vector3d P3at::velocity_mps() const {
  return physics_.body_linear_velocity_mps(chassis_);
}

WheelRates P3at::wheel_rates() const {
  WheelRates rates;
  for (int i = 0; i < 4; ++i) {
    const double rate = physics_.hinge_rate_rad_s(hinges_[size_t(i)]);
    (kLeftSide[i] ? rates.left_radps : rates.right_radps) += 0.5 * rate;
  }
  return rates;
}

double P3at::yaw_rate_radps() const {
  return physics_.body_angular_velocity_radps(chassis_).dot(T_world_body().linear().col(2));
}

double P3at::pitch_rad() const {
  return std::asin(std::clamp(-T_world_body().linear()(2, 0), -1.0, 1.0));
}

double P3at::roll_rad() const {
  const Eigen::Matrix3d R = T_world_body().linear();
  return std::atan2(R(2, 1), R(2, 2));
}

bool P3at::tipped_over() const {
  return T_world_body().linear().col(2).z() < std::cos(deg_to_rad(60.0));
}

}  // namespace rescue
