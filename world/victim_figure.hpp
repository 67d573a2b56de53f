#pragma once
// Human-like victim figures built from primitives: head, torso, arms and legs, lying or sitting.

#include <vector>

#include <Eigen/Core>

#include "engine/mesh.hpp"
#include "world/arena.hpp"

namespace rescue {

struct FigurePart {
  enum class Kind { sphere, capsule, box } kind = Kind::sphere;
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();             // sphere/box centre, capsule end
  Eigen::Vector3d b_m = Eigen::Vector3d::Zero();             // capsule other end
  double radius_m = 0;                                       // sphere, capsule
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  // box (axis-aligned in the figure)
  Color color;
};

struct VictimFigure {
  // Parts in the world frame.
  std::vector<FigurePart> parts;
  Eigen::Vector3d torso_centre_m;  // the victim's reference position (world)
  // Bounding box of the figure in its own frame (x along heading), placed at T_world_figure.
  Transform T_world_figure;
  Eigen::Vector3d box_centre_m;        // in the figure frame
  Eigen::Vector3d box_half_extents_m;  // in the figure frame
};

// Builds the figure of victim number `index` standing on `ground_z_m`; its colours come from the
// placement's look, else from the index, so that neighbouring victims look different.
VictimFigure build_victim_figure(const VictimPlacement& placement, double ground_z_m, int index);

// True when a point (world frame, m) lies inside one of the figure's parts as drawn (within
// the facets of its rounded parts).
bool figure_contains(const VictimFigure& figure, const Eigen::Vector3d& point_m);

// Appends the figure's triangles with the given packed label.
void add_figure_mesh(Mesh& mesh, const VictimFigure& figure, std::int32_t label);

}  // namespace rescue
