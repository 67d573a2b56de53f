#pragma once
// Rigid-body physics (Bullet) behind plain types: static and dynamic bodies, hinge motors, one
// fixed step per call. No Bullet type leaves this module.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "engine/pose.hpp"

namespace rescue {

struct PhysicsSettings {
  int tick_hz = 240;           // fixed steps per simulated second
  int solver_iterations = 30;  // constraint solver iterations per step
  Eigen::Vector3d gravity_mps2{0.0, 0.0, -9.81};
};

struct Material {
  double friction = 1.0;  // Coulomb coefficient; a contact uses the product of both bodies'
  double rolling_friction = 0.0;
  double restitution = 0.0;
};

using BodyId = int;
using JointId = int;

class PhysicsWorld {
 public:
  explicit PhysicsWorld(PhysicsSettings settings = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // A fixed box of half extents (m) at T_world_box.
  BodyId add_static_box(const Transform& T_world_box, const Eigen::Vector3d& half_extents_m,
                        const Material& material);
  // The fixed ground: a level plane at height_m, without end. Bullet's contacts of the wheels'
  // cylinders with a box the size of an arena's floor lose precision away from its centre: a
  // P3-AT's full turn in place slid its chassis 4-10 cm 2-25 m from the centre, up to 1.4 cm
  // at it; on a plane under 1 mm anywhere (measured in session 22).
  BodyId add_static_plane(double height_m, const Material& material);
  // A fixed convex hull of points given in the world frame (m).
  BodyId add_static_convex(const std::vector<Eigen::Vector3d>& points_world_m,
                           const Material& material);
  // A moving box (mass in kg); never put to sleep.
  BodyId add_dynamic_box(const Transform& T_world_box, const Eigen::Vector3d& half_extents_m,
                         double mass_kg, const Material& material);
  // A moving cylinder whose axis is the body's local y axis (a wheel).
  BodyId add_dynamic_cylinder(const Transform& T_world_body, double radius_m, double half_width_m,
                              double mass_kg, const Material& material);

  // A hinge between two bodies; pivots and axes are given in each body's frame. Collisions
  // between the two bodies are disabled.
  JointId add_hinge(BodyId a, BodyId b, const Eigen::Vector3d& pivot_in_a_m,
                    const Eigen::Vector3d& axis_in_a, const Eigen::Vector3d& pivot_in_b_m,
                    const Eigen::Vector3d& axis_in_b);
  // Drives the hinge towards a rate of b relative to a (rad/s) with at most max_torque_nm.
  void set_hinge_motor(JointId joint, double target_rad_s, double max_torque_nm);
  // Rate of b relative to a about the hinge axis (rad/s).
  double hinge_rate_rad_s(JointId joint) const;

  Transform body_pose(BodyId body) const;  // T_world_body
  // Moves a dynamic body to T_world_body at rest (velocities and forces cleared).
  void place_body(BodyId body, const Transform& T_world_body);
  Eigen::Vector3d body_linear_velocity_mps(BodyId body) const;  // world frame
  Eigen::Vector3d body_angular_velocity_radps(BodyId body) const;

  // Takes a body out of the world for good: nothing collides with it any more.
  void remove_body(BodyId body);

  // Advances the world by exactly one fixed step of 1 / tick_hz seconds.
  void step();
  double dt_s() const;
  const PhysicsSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rescue
