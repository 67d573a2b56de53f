#include "world/victim_figure.hpp"

#include <algorithm>
#include <array>

namespace rescue {

namespace {

constexpr std::array<Color, 6> kClothing = {Color{0.80f, 0.15f, 0.12f}, Color{0.10f, 0.35f, 0.75f},
                                            Color{0.95f, 0.65f, 0.10f}, Color{0.15f, 0.55f, 0.25f},
                                            Color{0.55f, 0.20f, 0.60f}, Color{0.90f, 0.90f, 0.85f}};
constexpr std::array<Color, 4> kSkin = {Color{0.96f, 0.80f, 0.69f}, Color{0.78f, 0.57f, 0.44f},
                                        Color{0.55f, 0.38f, 0.26f}, Color{0.36f, 0.24f, 0.16f}};
constexpr std::array<Color, 3> kTrousers = {Color{0.12f, 0.14f, 0.22f}, Color{0.35f, 0.30f, 0.22f},
                                            Color{0.25f, 0.25f, 0.25f}};

FigurePart sphere(Eigen::Vector3d c, double r, Color color) {
  FigurePart p;
  p.kind = FigurePart::Kind::sphere;
  p.a_m = c;
  p.radius_m = r;
  p.color = color;
  return p;
}
FigurePart capsule(Eigen::Vector3d a, Eigen::Vector3d b, double r, Color color) {
  FigurePart p = sphere(a, r, color);
  p.kind = FigurePart::Kind::capsule;
  p.b_m = b;
  return p;
}
FigurePart box(Eigen::Vector3d c, Eigen::Vector3d half, Color color) {
  FigurePart p = sphere(c, 0, color);
  p.kind = FigurePart::Kind::box;
  p.half_extents_m = half;
  return p;
}

// Parts of a figure 1 m tall in its own frame (x along the heading, z up from the ground).
std::vector<FigurePart> unit_parts(VictimPose pose, Color clothing, Color skin, Color trousers,
                                   Eigen::Vector3d& torso_centre) {
  using V = Eigen::Vector3d;
  std::vector<FigurePart> parts;
  if (pose == VictimPose::lying) {  // on its back, head towards +x
    torso_centre = V(0.16, 0, 0.09);
    parts.push_back(box(torso_centre, V(0.15, 0.12, 0.075), clothing));
    parts.push_back(sphere(V(0.42, 0, 0.09), 0.085, skin));
    for (double side : {-1.0, 1.0}) {
      parts.push_back(
          capsule(V(0.27, side * 0.16, 0.07), V(0.03, side * 0.21, 0.05), 0.04, clothing));
      parts.push_back(sphere(V(0.0, side * 0.22, 0.045), 0.04, skin));
      parts.push_back(
          capsule(V(0.0, side * 0.07, 0.065), V(-0.45, side * 0.10, 0.06), 0.06, trousers));
    }
  } else if (pose == VictimPose::curled) {  // on its side facing -y, knees drawn up
    torso_centre = V(0.14, 0, 0.13);
    parts.push_back(box(torso_centre, V(0.14, 0.075, 0.12), clothing));
    parts.push_back(sphere(V(0.37, -0.03, 0.12), 0.085, skin));
    // The legs lie one on the other: hip to knee forward (-y), knee to foot back.
    for (double z : {0.06, 0.17}) {
      parts.push_back(capsule(V(0.0, 0, z), V(0.10, -0.24, z), 0.06, trousers));
      parts.push_back(capsule(V(0.10, -0.24, z), V(-0.16, -0.26, z), 0.055, trousers));
    }
    // The upper arm reaches towards the knees, the lower one lies under the head.
    parts.push_back(capsule(V(0.25, -0.04, 0.22), V(0.22, -0.24, 0.14), 0.04, clothing));
    parts.push_back(sphere(V(0.21, -0.27, 0.12), 0.04, skin));
    parts.push_back(capsule(V(0.25, 0.0, 0.045), V(0.40, -0.17, 0.045), 0.04, clothing));
    parts.push_back(sphere(V(0.43, -0.19, 0.045), 0.04, skin));
  } else {  // sitting on the ground, legs stretched towards +x, back upright
    torso_centre = V(-0.05, 0, 0.30);
    parts.push_back(box(torso_centre, V(0.08, 0.12, 0.16), clothing));
    parts.push_back(sphere(V(-0.05, 0, 0.55), 0.085, skin));
    for (double side : {-1.0, 1.0}) {
      parts.push_back(
          capsule(V(-0.05, side * 0.16, 0.42), V(0.15, side * 0.18, 0.18), 0.04, clothing));
      parts.push_back(sphere(V(0.17, side * 0.18, 0.15), 0.04, skin));
      parts.push_back(
          capsule(V(-0.02, side * 0.07, 0.06), V(0.42, side * 0.09, 0.06), 0.06, trousers));
    }
  }
  return parts;
}

}  // namespace

VictimFigure build_victim_figure(const VictimPlacement& placement, double ground_z_m, int index) {
  // Looks 0-71 are the 72 combinations of clothing (look % 6), skin tone and trousers; looks
  // next to each other differ in all three.
  const auto look = static_cast<size_t>(placement.look.value_or(index));
  Eigen::Vector3d torso_local;
  std::vector<FigurePart> local =
      unit_parts(placement.pose, kClothing[look % 6], kSkin[(look / 6 + look) % 4],
                 kTrousers[(look / 24 + look) % 3], torso_local);
  const double scale = placement.height_m;
  VictimFigure figure;
  figure.T_world_figure = make_transform(
      Eigen::Vector3d(placement.at_m.x(), placement.at_m.y(), placement.z_m.value_or(ground_z_m)),
      0, 0, deg_to_rad(placement.heading_deg));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  for (FigurePart part : local) {
    part.a_m *= scale;
    part.b_m *= scale;
    part.radius_m *= scale;
    part.half_extents_m *= scale;
    // Local bounds before moving the part into the world.
    const Eigen::Vector3d reach = part.kind == FigurePart::Kind::box
                                      ? part.half_extents_m
                                      : Eigen::Vector3d::Constant(part.radius_m);
    lo = lo.cwiseMin(part.a_m - reach);
    hi = hi.cwiseMax(part.a_m + reach);
    if (part.kind == FigurePart::Kind::capsule) {
      lo = lo.cwiseMin(part.b_m - reach);
      hi = hi.cwiseMax(part.b_m + reach);
    }
    part.a_m = figure.T_world_figure * part.a_m;
    part.b_m = figure.T_world_figure * part.b_m;
    figure.parts.push_back(part);
  }
  lo.z() = std::max(lo.z(), 0.0);
  figure.box_centre_m = 0.5 * (lo + hi);
  figure.box_half_extents_m = 0.5 * (hi - lo);
  figure.torso_centre_m = figure.T_world_figure * (scale * torso_local);
  return figure;
}

namespace {

// The figure's spheres and capsules are drawn as polyhedra of kSegments around (and
// kSegments / 2 + 1 rings from pole to pole), which lie inside the true shapes: a point counts as
// inside only within the radius that every facet keeps, so the truth never holds a point a ray
// of the rendered image passes through.
constexpr int kSegments = 12;
const double kInscribed = std::cos(kPi / kSegments) * std::cos(kPi / (2.0 * (kSegments / 2 + 1)));

}  // namespace

bool figure_contains(const VictimFigure& figure, const Eigen::Vector3d& point_m) {
  for (const FigurePart& part : figure.parts) {
    switch (part.kind) {
      case FigurePart::Kind::sphere:
        if ((point_m - part.a_m).norm() <= kInscribed * part.radius_m) return true;
        break;
      case FigurePart::Kind::capsule: {
        const Eigen::Vector3d d = part.b_m - part.a_m;
        const double t = std::clamp((point_m - part.a_m).dot(d) / d.squaredNorm(), 0.0, 1.0);
        if ((point_m - (part.a_m + t * d)).norm() <= kInscribed * part.radius_m) return true;
        break;
      }
      case FigurePart::Kind::box: {
        const Eigen::Vector3d local =
            figure.T_world_figure.linear().transpose() * (point_m - part.a_m);
        if ((local.cwiseAbs().array() <= part.half_extents_m.array()).all()) return true;
        break;
      }
    }
  }
  return false;
}

void add_figure_mesh(Mesh& mesh, const VictimFigure& figure, std::int32_t label) {
  for (const FigurePart& part : figure.parts) {
    switch (part.kind) {
      case FigurePart::Kind::sphere:
        add_sphere(mesh, part.a_m, part.radius_m, part.color, label, kSegments);
        break;
      case FigurePart::Kind::capsule:
        add_capsule(mesh, part.a_m, part.b_m, part.radius_m, part.color, label, kSegments);
        break;
      case FigurePart::Kind::box: {
        Transform T = figure.T_world_figure;
        T.translation() = part.a_m;
        add_box(mesh, T, part.half_extents_m, part.color, label);
        break;
      }
    }
  }
}

}  // namespace rescue
