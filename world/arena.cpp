#include "world/arena.hpp"

#include <algorithm>
#include <cmath>

#include "engine/pose.hpp"

namespace rescue {

std::string_view victim_pose_name(VictimPose pose) {
  switch (pose) {
    case VictimPose::lying:
      return "lying";
    case VictimPose::sitting:
      return "sitting";
    case VictimPose::curled:
      return "curled";
  }
  return "lying";
}

std::vector<Eigen::Vector2d> footprint_corners(const Eigen::Vector2d& at_m,
                                               const Eigen::Vector2d& size_m, double heading_deg) {
  const double c = std::cos(deg_to_rad(heading_deg)), s = std::sin(deg_to_rad(heading_deg));
  const Eigen::Vector2d along(c, s), across(-s, c);
  const Eigen::Vector2d a = 0.5 * size_m.x() * along, b = 0.5 * size_m.y() * across;
  return {at_m - a - b, at_m + a - b, at_m + a + b, at_m - a + b};
}

Eigen::Vector2d to_footprint_frame(const Eigen::Vector2d& at_m, double heading_deg,
                                   const Eigen::Vector2d& point_m) {
  const double c = std::cos(deg_to_rad(heading_deg)), s = std::sin(deg_to_rad(heading_deg));
  const Eigen::Vector2d d = point_m - at_m;
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

namespace {

bool inside(const Eigen::Vector2d& local, const Eigen::Vector2d& size_m) {
  return std::abs(local.x()) <= 0.5 * size_m.x() && std::abs(local.y()) <= 0.5 * size_m.y();
}

}  // namespace

double surface_height_m(const Arena& arena, const Eigen::Vector2d& point_m) {
  double height = 0.0;
  for (const ArenaElement& element : arena.elements) {
    if (const auto* ramp = std::get_if<InclinedRampElement>(&element)) {
      const Eigen::Vector2d local = to_footprint_frame(ramp->at_m, ramp->heading_deg, point_m);
      if (inside(local, ramp->size_m)) {
        const double t = local.x() / ramp->size_m.x() + 0.5;  // 0 at the back, 1 at the front
        height = std::max(height, t * ramp->rise_m);
      }
    } else if (const auto* flat = std::get_if<FlatRampElement>(&element)) {
      if (inside(to_footprint_frame(flat->at_m, flat->heading_deg, point_m), flat->size_m)) {
        height = std::max(height, flat->height_m);
      }
    }
  }
  return height;
}

}  // namespace rescue
