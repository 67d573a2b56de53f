#pragma once
// The compiled arena: every solid with its semantic class, instance id and exact geometry (the
// ground truth), the victims, and builders for the render mesh and the physics bodies.

#include <vector>

#include "engine/labels.hpp"
#include "engine/mesh.hpp"
#include "engine/physics_world.hpp"
#include "world/arena.hpp"
#include "world/victim_figure.hpp"

namespace rescue {

struct ArenaSolid {
  enum class Shape { box, wedge };
  SemanticClass cls = SemanticClass::none;
  int instance = 0;        // unique over the arena, also across classes
  int element_index = -1;  // index in Arena::elements; -1 for the floor and the perimeter
  Shape shape = Shape::box;
  // box: placed at T_world_box with half extents (m)
  Transform T_world_box = Transform::Identity();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
  // wedge: bottom and top rings in the world frame, counter-clockwise from above; top[i] is
  // above bottom[i] (equal where the wedge has zero height)
  std::vector<Eigen::Vector3d> bottom_m, top_m;
};

struct VictimTruth {
  int instance = 0;
  int victim_index = 0;        // index in Arena::victims
  Eigen::Vector3d position_m;  // torso centre, world frame
  VictimFigure figure;
};

struct ArenaModel {
  Arena arena;
  std::vector<ArenaSolid> solids;
  std::vector<VictimTruth> victims;
};

// Compiles a validated arena. Instance ids start at 1: the floor, then the perimeter walls,
// then the elements in file order, then the victims.
ArenaModel compile_arena(const Arena& arena);

// One mesh with every solid and victim, each vertex labelled pack_label(class, instance);
// `without_victim` (an index in model.victims) leaves that victim out.
Mesh build_arena_mesh(const ArenaModel& model, int without_victim = -1);
// One victim's figure alone, labelled as in the arena mesh.
Mesh build_victim_mesh(const VictimTruth& victim);

// True when a point (world frame, m) lies inside the solid (boundary included).
bool solid_contains(const ArenaSolid& solid, const Eigen::Vector3d& point_m);

// Adds every solid and victim as a static body; with plane_floor, the floor slab's top as a
// plane (PhysicsWorld::add_static_plane says why).
// Returns the victims' bodies, one per victim in model.victims' order.
std::vector<BodyId> add_arena_bodies(const ArenaModel& model, PhysicsWorld& physics,
                                     const Material& ground, bool plane_floor = false);

}  // namespace rescue
