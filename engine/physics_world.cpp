#include "engine/physics_world.hpp"

#include <stdexcept>

#include <btBulletDynamicsCommon.h>

namespace rescue {

namespace {

btVector3 to_bt(const Eigen::Vector3d& v) {
  return {btScalar(v.x()), btScalar(v.y()), btScalar(v.z())};
}
Eigen::Vector3d from_bt(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}

btTransform to_bt(const Transform& T) {
  const Eigen::Quaterniond q(T.linear());
  return btTransform(
      btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())),
      to_bt(T.translation()));
}

Transform from_bt(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Transform T = Transform::Identity();
  T.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  T.translation() = from_bt(t.getOrigin());
  return T;
}

}  // namespace

struct PhysicsWorld::Impl {
  PhysicsSettings settings;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<std::unique_ptr<btHingeConstraint>> hinges;

  BodyId add_body(std::unique_ptr<btCollisionShape> shape, const btTransform& pose, double mass_kg,
                  const Material& material) {
    btVector3 inertia(0, 0, 0);
    if (mass_kg > 0) shape->calculateLocalInertia(btScalar(mass_kg), inertia);
    auto state = std::make_unique<btDefaultMotionState>(pose);
    btRigidBody::btRigidBodyConstructionInfo info(btScalar(mass_kg), state.get(), shape.get(),
                                                  inertia);
    info.m_friction = btScalar(material.friction);
    info.m_rollingFriction = btScalar(material.rolling_friction);
    info.m_restitution = btScalar(material.restitution);
    auto body = std::make_unique<btRigidBody>(info);
    if (mass_kg > 0) body->setActivationState(DISABLE_DEACTIVATION);
    world.addRigidBody(body.get());
    shapes.push_back(std::move(shape));
    motion_states.push_back(std::move(state));
    bodies.push_back(std::move(body));
    return BodyId(bodies.size()) - 1;
  }

  btRigidBody& body(BodyId id) const {
    if (id < 0 || size_t(id) >= bodies.size()) throw std::out_of_range("physics: no such body");
    return *bodies[size_t(id)];
  }
  btHingeConstraint& hinge(JointId id) const {
    if (id < 0 || size_t(id) >= hinges.size()) throw std::out_of_range("physics: no such joint");
    return *hinges[size_t(id)];
  }
};

PhysicsWorld::PhysicsWorld(PhysicsSettings settings) : impl_(std::make_unique<Impl>()) {
  if (settings.tick_hz <= 0 || settings.solver_iterations <= 0) {
    throw std::invalid_argument("physics: tick rate and solver iterations must be positive");
  }
  impl_->settings = settings;
  impl_->world.setGravity(to_bt(settings.gravity_mps2));
  impl_->world.getSolverInfo().m_numIterations = settings.solver_iterations;
}

PhysicsWorld::~PhysicsWorld() {
  for (auto& hinge : impl_->hinges) impl_->world.removeConstraint(hinge.get());
  for (auto& body : impl_->bodies) {
    if (body->isInWorld()) impl_->world.removeRigidBody(body.get());
  }
}

void PhysicsWorld::remove_body(BodyId body) {
  btRigidBody* b = impl_->bodies.at(size_t(body)).get();
  if (b->isInWorld()) impl_->world.removeRigidBody(b);
}

BodyId PhysicsWorld::add_static_box(const Transform& T_world_box,
                                    const Eigen::Vector3d& half_extents_m,
                                    const Material& material) {
  return impl_->add_body(std::make_unique<btBoxShape>(to_bt(half_extents_m)), to_bt(T_world_box),
                         0.0, material);
}

BodyId PhysicsWorld::add_static_plane(double height_m, const Material& material) {
  btTransform pose;
  pose.setIdentity();
  return impl_->add_body(
      std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), btScalar(height_m)), pose, 0.0,
      material);
}

BodyId PhysicsWorld::add_static_convex(const std::vector<Eigen::Vector3d>& points_world_m,
                                       const Material& material) {
  if (points_world_m.size() < 4) throw std::invalid_argument("physics: a hull needs 4 points");
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points_world_m) centre += p;
  centre /= double(points_world_m.size());
  auto hull = std::make_unique<btConvexHullShape>();
  for (const auto& p : points_world_m) hull->addPoint(to_bt(p - centre), false);
  hull->recalcLocalAabb();
  hull->setMargin(0.0f);  // the hull is the exact surface; boxes keep Bullet's inner margin
  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(to_bt(centre));
  return impl_->add_body(std::move(hull), pose, 0.0, material);
}

BodyId PhysicsWorld::add_dynamic_box(const Transform& T_world_box,
                                     const Eigen::Vector3d& half_extents_m, double mass_kg,
                                     const Material& material) {
  if (!(mass_kg > 0)) throw std::invalid_argument("physics: a dynamic body needs a mass");
  return impl_->add_body(std::make_unique<btBoxShape>(to_bt(half_extents_m)), to_bt(T_world_box),
                         mass_kg, material);
}

BodyId PhysicsWorld::add_dynamic_cylinder(const Transform& T_world_body, double radius_m,
                                          double half_width_m, double mass_kg,
                                          const Material& material) {
  if (!(mass_kg > 0)) throw std::invalid_argument("physics: a dynamic body needs a mass");
  auto shape = std::make_unique<btCylinderShape>(
      btVector3(btScalar(radius_m), btScalar(half_width_m), btScalar(radius_m)));
  return impl_->add_body(std::move(shape), to_bt(T_world_body), mass_kg, material);
}

JointId PhysicsWorld::add_hinge(BodyId a, BodyId b, const Eigen::Vector3d& pivot_in_a_m,
                                const Eigen::Vector3d& axis_in_a,
                                const Eigen::Vector3d& pivot_in_b_m,
                                const Eigen::Vector3d& axis_in_b) {
  auto hinge =
      std::make_unique<btHingeConstraint>(impl_->body(a), impl_->body(b), to_bt(pivot_in_a_m),
                                          to_bt(pivot_in_b_m), to_bt(axis_in_a), to_bt(axis_in_b));
  impl_->world.addConstraint(hinge.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
  impl_->hinges.push_back(std::move(hinge));
  return JointId(impl_->hinges.size()) - 1;
}

void PhysicsWorld::set_hinge_motor(JointId joint, double target_rad_s, double max_torque_nm) {
  // Bullet's motor limit is an impulse per step: torque x dt. Its target is the rate of A
  // relative to B, the opposite sign of this API's.
  impl_->hinge(joint).enableAngularMotor(true, btScalar(-target_rad_s),
                                         btScalar(max_torque_nm * dt_s()));
}

double PhysicsWorld::hinge_rate_rad_s(JointId joint) const {
  const btHingeConstraint& hinge = impl_->hinge(joint);
  const btRigidBody& a = hinge.getRigidBodyA();
  const btRigidBody& b = hinge.getRigidBodyB();
  const btVector3 axis_world =
      a.getWorldTransform().getBasis() * hinge.getAFrame().getBasis().getColumn(2);
  return double((b.getAngularVelocity() - a.getAngularVelocity()).dot(axis_world));
}

Transform PhysicsWorld::body_pose(BodyId body) const {
  return from_bt(impl_->body(body).getWorldTransform());
}

void PhysicsWorld::place_body(BodyId body, const Transform& T_world_body) {
  btRigidBody& b = impl_->body(body);
  b.setWorldTransform(to_bt(T_world_body));
  if (b.getMotionState()) b.getMotionState()->setWorldTransform(to_bt(T_world_body));
  b.setInterpolationWorldTransform(to_bt(T_world_body));
  b.setLinearVelocity(btVector3(0, 0, 0));
  b.setAngularVelocity(btVector3(0, 0, 0));
  b.setInterpolationLinearVelocity(btVector3(0, 0, 0));
  b.setInterpolationAngularVelocity(btVector3(0, 0, 0));
  b.clearForces();
  b.activate(true);
}

Eigen::Vector3d PhysicsWorld::body_linear_velocity_mps(BodyId body) const {
  return from_bt(impl_->body(body).getLinearVelocity());
}

Eigen::Vector3d PhysicsWorld::body_angular_velocity_radps(BodyId body) const {
  return from_bt(impl_->body(body).getAngularVelocity());
}

void PhysicsWorld::step() {
  // maxSubSteps = 0: one step of exactly dt, never Bullet's variable-step accumulator.
  impl_->world.stepSimulation(btScalar(dt_s()), 0, btScalar(dt_s()));
}

double PhysicsWorld::dt_s() const {
  return 1.0 / impl_->settings.tick_hz;
}
const PhysicsSettings& PhysicsWorld::settings() const {
  return impl_->settings;
}

}  // namespace rescue
