#pragma once
// The arena description (format rescue-arena/1): what an arena file says, resolved and
// validated. Immutable once loaded; metres and degrees as in the file, floor at z = 0.

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace rescue {

struct WallElement {
  Eigen::Vector2d from_m, to_m;  // centre line on the floor
  double height_m = 1.2;
  double thickness_m = 0.1;
  bool operator==(const WallElement&) const = default;
};

// A wedge whose footprint is centred at `at`, `size` = [along heading, across heading], rising
// from 0 at its back edge to `rise_m` at its front edge (towards the heading).
struct InclinedRampElement {
  Eigen::Vector2d at_m;
  Eigen::Vector2d size_m;
  double rise_m = 0.339;
  double heading_deg = 0.0;
  bool operator==(const InclinedRampElement&) const = default;
};

// An elevated flat platform (the study's "straight ramp") of `height_m`.
struct FlatRampElement {
  Eigen::Vector2d at_m;
  Eigen::Vector2d size_m;
  double height_m = 0.339;
  double heading_deg = 0.0;
  bool operator==(const FlatRampElement&) const = default;
};

using ArenaElement = std::variant<WallElement, InclinedRampElement, FlatRampElement>;

enum class VictimPose { lying, sitting, curled };

struct VictimPlacement {
  Eigen::Vector2d at_m;
  double heading_deg = 0.0;  // lying, curled: towards the head; sitting: the way it faces
  VictimPose pose = VictimPose::lying;
  std::optional<double> z_m;  // absent: placed on the surface below
  double height_m = 0.8;      // standing height of the figure (NIST arenas use dolls)
  std::optional<int> look;    // clothing and skin colours (absent: from the victim's index)
  bool operator==(const VictimPlacement&) const = default;
};

struct RobotStart {
  Eigen::Vector2d at_m;
  double heading_deg = 0.0;
  bool operator==(const RobotStart&) const = default;
};

struct Arena {
  std::string name;
  Eigen::Vector2d size_m;  // floor spans [0, size_x] x [0, size_y]
  bool perimeter = true;   // walls around the edge, with wall_defaults
  double wall_height_m = 1.2;
  double wall_thickness_m = 0.1;
  std::vector<ArenaElement> elements;
  std::vector<VictimPlacement> victims;
  RobotStart robot;
  std::vector<Eigen::Vector2d> route_m;  // the mapping drive; may be empty
  Eigen::Vector2d goal_m;
  bool operator==(const Arena&) const = default;
};

std::string_view victim_pose_name(VictimPose pose);

// The corners of a rectangle centred at `at` with `size` = [along, across] turned by heading.
std::vector<Eigen::Vector2d> footprint_corners(const Eigen::Vector2d& at_m,
                                               const Eigen::Vector2d& size_m, double heading_deg);

// A floor point in a footprint's frame: x along the heading, y across, from the centre `at`.
Eigen::Vector2d to_footprint_frame(const Eigen::Vector2d& at_m, double heading_deg,
                                   const Eigen::Vector2d& point_m);

// Height (m) of the walkable surface (floor or ramp top) at a floor point; walls do not count.
double surface_height_m(const Arena& arena, const Eigen::Vector2d& point_m);

}  // namespace rescue
