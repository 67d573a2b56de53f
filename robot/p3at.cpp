#include "robot/p3at.hpp"

#include <algorithm>
#include <cmath>

namespace rescue {

namespace {
constexpr bool kLeftSide[4] = {true, true, false, false};
}

namespace {

// The chassis' and the wheels' poses for the robot standing at `start`.
struct Placement {
  Transform chassis;
  std::array<Transform, 4> wheels;
  std::array<Eigen::Vector3d, 4> pivots_in_chassis;
};

Placement placement(const RobotParams& params, const Pose2& start, double ground_z_m) {
  const ChassisParams& c = params.chassis;
  const WheelParams& w = params.wheels;
  const double chassis_z = c.clearance_m + 0.5 * c.size_m.z();
  Placement p;
  p.chassis = make_transform(Eigen::Vector3d(start.x_m, start.y_m, ground_z_m + chassis_z), 0, 0,
                             start.yaw_rad);
  const double xs[4] = {0.5 * w.wheelbase_m, -0.5 * w.wheelbase_m, 0.5 * w.wheelbase_m,
                        -0.5 * w.wheelbase_m};
  for (size_t i = 0; i < 4; ++i) {
    const double y = (kLeftSide[i] ? 0.5 : -0.5) * w.track_m;
    p.pivots_in_chassis[i] = Eigen::Vector3d(xs[i], y, w.radius_m - chassis_z);
    p.wheels[i] = p.chassis;
    p.wheels[i].translation() = p.chassis * p.pivots_in_chassis[i];
  }
  return p;
}

}  // namespace

P3at::P3at(PhysicsWorld& physics, const RobotParams& params, const Pose2& start, double ground_z_m)
    : physics_(physics), params_(params) {
  const ChassisParams& c = params.chassis;
  const WheelParams& w = params.wheels;
  const Placement p = placement(params, start, ground_z_m);
  Material chassis_material;
  chassis_material.friction = 0.5;
  chassis_ = physics.add_dynamic_box(p.chassis, 0.5 * c.size_m, c.mass_kg, chassis_material);

  Material tyre;
  tyre.friction = w.friction;
  for (size_t i = 0; i < 4; ++i) {
    wheels_[i] =
        physics.add_dynamic_cylinder(p.wheels[i], w.radius_m, 0.5 * w.width_m, w.mass_kg, tyre);
    // The cylinder's axis is its local y, parallel to the chassis' y: rotation about +y rolls
    // the wheel forwards.
    hinges_[i] =
        physics.add_hinge(chassis_, wheels_[i], p.pivots_in_chassis[i], Eigen::Vector3d::UnitY(),
                          Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  }
  command(Twist{});
  step_motors(0.0);
}

void P3at::place(const Pose2& start, double ground_z_m) {
  const Placement p = placement(params_, start, ground_z_m);
  physics_.place_body(chassis_, p.chassis);
  for (size_t i = 0; i < 4; ++i) physics_.place_body(wheels_[i], p.wheels[i]);
  command(Twist{});
  set_left_radps_ = set_right_radps_ = 0.0;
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
    const double set = kLeftSide[i] ? set_left_radps_ : set_right_radps_;
    physics_.set_hinge_motor(hinges_[size_t(i)], stuck_[size_t(i)] ? 0.0 : set, w.max_torque_nm);
  }
}

const char* wheel_name(int wheel) {
  static const char* const names[4] = {"front_left", "rear_left", "front_right", "rear_right"};
  return wheel >= 0 && wheel < 4 ? names[wheel] : "none";
}

double P3at::wheel_set_radps(int wheel) const {
  return kLeftSide[wheel] ? set_left_radps_ : set_right_radps_;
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
  rates.per_wheel = true;
  for (int i = 0; i < 4; ++i) {
    const double rate = physics_.hinge_rate_rad_s(hinges_[size_t(i)]);
    rates.wheel_radps[size_t(i)] = rate;
    (kLeftSide[i] ? rates.left_radps : rates.right_radps) += 0.5 * rate;
  }
  return rates;
}

Eigen::Vector3d P3at::body_rates_radps() const {
  return T_world_body().linear().transpose() * physics_.body_angular_velocity_radps(chassis_);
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
