#include "world/arena_model.hpp"

#include <cmath>

namespace rescue {

namespace {

ArenaSolid wall_solid(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double height_m,
                      double thickness_m) {
  const Eigen::Vector2d d = to - from;
  const Eigen::Vector2d mid = 0.5 * (from + to);
  ArenaSolid solid;
  solid.cls = SemanticClass::wall;
  solid.T_world_box = make_transform(Eigen::Vector3d(mid.x(), mid.y(), 0.5 * height_m), 0, 0,
                                     std::atan2(d.y(), d.x()));
  // Extended by half the thickness at each end so that walls meeting at a corner close it.
  solid.half_extents_m = {0.5 * (d.norm() + thickness_m), 0.5 * thickness_m, 0.5 * height_m};
  return solid;
}

ArenaSolid platform_solid(const Eigen::Vector2d& at, const Eigen::Vector2d& size, double height_m,
                          double heading_deg) {
  ArenaSolid solid;
  solid.T_world_box = make_transform(Eigen::Vector3d(at.x(), at.y(), 0.5 * height_m), 0, 0,
                                     deg_to_rad(heading_deg));
  solid.half_extents_m = {0.5 * size.x(), 0.5 * size.y(), 0.5 * height_m};
  return solid;
}

Color color_of(SemanticClass cls) {
  switch (cls) {
    case SemanticClass::floor:
      return {0.62f, 0.58f, 0.50f};
    case SemanticClass::wall:
      return {0.85f, 0.80f, 0.70f};
    case SemanticClass::inclined_ramp:
      return {0.70f, 0.52f, 0.32f};
    case SemanticClass::flat_ramp:
      return {0.55f, 0.42f, 0.28f};
    default:
      return {0.5f, 0.5f, 0.5f};
  }
}

}  // namespace

ArenaModel compile_arena(const Arena& arena) {
  ArenaModel model;
  model.arena = arena;
  int next_instance = 1;
  const double sx = arena.size_m.x(), sy = arena.size_m.y();

  ArenaSolid floor;
  floor.cls = SemanticClass::floor;
  floor.T_world_box.translation() = Eigen::Vector3d(0.5 * sx, 0.5 * sy, -0.05);
  floor.half_extents_m = {0.5 * sx, 0.5 * sy, 0.05};
  floor.instance = next_instance++;
  model.solids.push_back(floor);

  if (arena.perimeter) {
    const Eigen::Vector2d corners[4] = {{0, 0}, {sx, 0}, {sx, sy}, {0, sy}};
    for (int i = 0; i < 4; ++i) {
      ArenaSolid wall =
          wall_solid(corners[i], corners[(i + 1) % 4], arena.wall_height_m, arena.wall_thickness_m);
      wall.instance = next_instance++;
      model.solids.push_back(wall);
    }
  }

  for (size_t e = 0; e < arena.elements.size(); ++e) {
    ArenaSolid solid;
    if (const auto* w = std::get_if<WallElement>(&arena.elements[e])) {
      solid = wall_solid(w->from_m, w->to_m, w->height_m, w->thickness_m);
    } else if (const auto* r = std::get_if<InclinedRampElement>(&arena.elements[e])) {
      solid.cls = SemanticClass::inclined_ramp;
      solid.shape = ArenaSolid::Shape::wedge;
      // footprint_corners: back-right, front-right, front-left, back-left.
      const auto corners = footprint_corners(r->at_m, r->size_m, r->heading_deg);
      const double top_z[4] = {0.0, r->rise_m, r->rise_m, 0.0};
      for (int i = 0; i < 4; ++i) {
        solid.bottom_m.emplace_back(corners[size_t(i)].x(), corners[size_t(i)].y(), 0.0);
        solid.top_m.emplace_back(corners[size_t(i)].x(), corners[size_t(i)].y(), top_z[i]);
      }
    } else {
      const auto& f = std::get<FlatRampElement>(arena.elements[e]);
      solid = platform_solid(f.at_m, f.size_m, f.height_m, f.heading_deg);
      solid.cls = SemanticClass::flat_ramp;
    }
    solid.instance = next_instance++;
    solid.element_index = int(e);
    model.solids.push_back(solid);
  }

  for (size_t v = 0; v < arena.victims.size(); ++v) {
    const VictimPlacement& placement = arena.victims[v];
    VictimTruth truth;
    truth.instance = next_instance++;
    truth.victim_index = int(v);
    truth.figure = build_victim_figure(placement, surface_height_m(arena, placement.at_m), int(v));
    truth.position_m = truth.figure.torso_centre_m;
    model.victims.push_back(truth);
  }
  return model;
}

Mesh build_arena_mesh(const ArenaModel& model, int without_victim) {
  Mesh mesh;
  for (const ArenaSolid& solid : model.solids) {
    const std::int32_t label = pack_label(solid.cls, solid.instance);
    if (solid.shape == ArenaSolid::Shape::box) {
      add_box(mesh, solid.T_world_box, solid.half_extents_m, color_of(solid.cls), label);
    } else {
      add_prism(mesh, solid.bottom_m, solid.top_m, color_of(solid.cls), label);
    }
  }
  for (size_t i = 0; i < model.victims.size(); ++i) {
    const VictimTruth& victim = model.victims[i];
    if (int(i) == without_victim) continue;
    add_figure_mesh(mesh, victim.figure, pack_label(SemanticClass::victim, victim.instance));
  }
  return mesh;
}

Mesh build_victim_mesh(const VictimTruth& victim) {
  Mesh mesh;
  add_figure_mesh(mesh, victim.figure, pack_label(SemanticClass::victim, victim.instance));
  return mesh;
}

bool solid_contains(const ArenaSolid& solid, const Eigen::Vector3d& point_m) {
  if (solid.shape == ArenaSolid::Shape::box) {
    const Eigen::Vector3d local = solid.T_world_box.inverse() * point_m;
    return (local.cwiseAbs().array() <= solid.half_extents_m.array()).all();
  }
  // Wedge: inside the footprint and below the sloped top. Corners: back-right, front-right,
  // front-left, back-left (footprint_corners' order).
  const Eigen::Vector2d p(point_m.x(), point_m.y());
  const Eigen::Vector2d back = solid.bottom_m[0].head<2>(), front = solid.bottom_m[1].head<2>();
  const Eigen::Vector2d left = solid.bottom_m[3].head<2>();
  const Eigen::Vector2d along = front - back, across = left - back;
  const double s = (p - back).dot(along) / along.squaredNorm();
  const double t = (p - back).dot(across) / across.squaredNorm();
  if (s < 0 || s > 1 || t < 0 || t > 1 || point_m.z() < 0) return false;
  return point_m.z() <= s * solid.top_m[1].z();
}

std::vector<BodyId> add_arena_bodies(const ArenaModel& model, PhysicsWorld& physics,
                                     const Material& ground, bool plane_floor) {
  for (const ArenaSolid& solid : model.solids) {
    if (plane_floor && solid.cls == SemanticClass::floor && solid.element_index < 0) {
      physics.add_static_plane(solid.T_world_box.translation().z() + solid.half_extents_m.z(),
                               ground);
    } else if (solid.shape == ArenaSolid::Shape::box) {
      physics.add_static_box(solid.T_world_box, solid.half_extents_m, ground);
    } else {
      std::vector<Eigen::Vector3d> points = solid.bottom_m;
      for (size_t i = 0; i < solid.top_m.size(); ++i) {
        if ((solid.top_m[i] - solid.bottom_m[i]).norm() > 1e-9) points.push_back(solid.top_m[i]);
      }
      physics.add_static_convex(points, ground);
    }
  }
  std::vector<BodyId> victims;
  for (const VictimTruth& victim : model.victims) {
    Transform T = victim.figure.T_world_figure;
    T.translation() = T * victim.figure.box_centre_m;
    victims.push_back(physics.add_static_box(T, victim.figure.box_half_extents_m, ground));
  }
  return victims;
}

}  // namespace rescue
