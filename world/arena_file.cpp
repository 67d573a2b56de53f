#include "world/arena_file.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>

#include "engine/atomic_file.hpp"
#include "engine/pose.hpp"
#include "engine/yaml_fields.hpp"

namespace rescue {

namespace {

constexpr double kEdgeTolerance_m = 1e-6;

bool inside_arena(const Arena& arena, const Eigen::Vector2d& p) {
  return p.x() >= -kEdgeTolerance_m && p.y() >= -kEdgeTolerance_m &&
         p.x() <= arena.size_m.x() + kEdgeTolerance_m &&
         p.y() <= arena.size_m.y() + kEdgeTolerance_m;
}

std::string point_text(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s << "[" << p.x() << ", " << p.y() << "]";
  return s.str();
}

void require_inside(FieldReader& reader, const std::string& key, const Arena& arena,
                    const Eigen::Vector2d& p) {
  if (!inside_arena(arena, p)) {
    reader.fail(key, "point " + point_text(p) + " lies outside the arena [0, " +
                         std::to_string(arena.size_m.x()) + "] x [0, " +
                         std::to_string(arena.size_m.y()) + "]");
  }
}

void require_footprint_inside(FieldReader& reader, const Arena& arena, const Eigen::Vector2d& at,
                              const Eigen::Vector2d& size, double heading_deg) {
  for (const Eigen::Vector2d& corner : footprint_corners(at, size, heading_deg)) {
    if (!inside_arena(arena, corner)) {
      reader.fail("", "the footprint reaches " + point_text(corner) + ", outside the arena");
    }
  }
}

Eigen::Vector2d positive_size(FieldReader& reader, const std::string& key) {
  const Eigen::Vector2d size = reader.vec2(key);
  if (!(size.x() > 0 && size.y() > 0)) {
    reader.fail(key, "expected two positive lengths, got " + point_text(size));
  }
  return size;
}

WallElement read_wall(FieldReader r, const Arena& arena) {
  WallElement wall;
  wall.from_m = r.vec2("from");
  wall.to_m = r.vec2("to");
  wall.height_m = r.positive_or("height", arena.wall_height_m);
  wall.thickness_m = r.positive_or("thickness", arena.wall_thickness_m);
  r.finish();
  require_inside(r, "from", arena, wall.from_m);
  require_inside(r, "to", arena, wall.to_m);
  if ((wall.to_m - wall.from_m).norm() < 1e-6) r.fail("to", "a wall needs two distinct ends");
  return wall;
}

InclinedRampElement read_inclined_ramp(FieldReader r, const Arena& arena) {
  InclinedRampElement ramp;
  ramp.at_m = r.vec2("at");
  ramp.size_m = positive_size(r, "size");
  ramp.rise_m = r.positive("rise");
  ramp.heading_deg = r.number_or("heading", 0.0);
  r.finish();
  if (ramp.rise_m >= ramp.size_m.x()) {
    r.fail("rise", "expected a rise below the ramp's length (slope under 45 deg)");
  }
  require_footprint_inside(r, arena, ramp.at_m, ramp.size_m, ramp.heading_deg);
  return ramp;
}

FlatRampElement read_flat_ramp(FieldReader r, const Arena& arena) {
  FlatRampElement ramp;
  ramp.at_m = r.vec2("at");
  ramp.size_m = positive_size(r, "size");
  ramp.height_m = r.positive("height");
  ramp.heading_deg = r.number_or("heading", 0.0);
  r.finish();
  require_footprint_inside(r, arena, ramp.at_m, ramp.size_m, ramp.heading_deg);
  return ramp;
}

// Distance (m) from a point to an element's footprint (0 inside).
double distance_to_element(const ArenaElement& element, const Eigen::Vector2d& p) {
  Eigen::Vector2d at, size;
  double heading_deg = 0;
  if (const auto* wall = std::get_if<WallElement>(&element)) {
    const Eigen::Vector2d d = wall->to_m - wall->from_m;
    at = 0.5 * (wall->from_m + wall->to_m);
    size = {d.norm() + wall->thickness_m, wall->thickness_m};
    heading_deg = rad_to_deg(std::atan2(d.y(), d.x()));
  } else if (const auto* ramp = std::get_if<InclinedRampElement>(&element)) {
    at = ramp->at_m, size = ramp->size_m, heading_deg = ramp->heading_deg;
  } else {
    const auto& flat = std::get<FlatRampElement>(element);
    at = flat.at_m, size = flat.size_m, heading_deg = flat.heading_deg;
  }
  const Eigen::Vector2d local = to_footprint_frame(at, heading_deg, p);
  const Eigen::Vector2d outside(std::max(std::abs(local.x()) - 0.5 * size.x(), 0.0),
                                std::max(std::abs(local.y()) - 0.5 * size.y(), 0.0));
  return outside.norm();
}

std::string element_kind(const ArenaElement& element) {
  if (std::holds_alternative<WallElement>(element)) return "wall";
  if (std::holds_alternative<InclinedRampElement>(element)) return "inclined_ramp";
  return "flat_ramp";
}

VictimPlacement read_victim(FieldReader r, const Arena& arena) {
  VictimPlacement victim;
  victim.at_m = r.vec2("at");
  victim.heading_deg = r.number_or("heading", 0.0);
  const std::string pose = r.string_or("pose", "lying");
  if (pose == "lying") {
    victim.pose = VictimPose::lying;
  } else if (pose == "sitting") {
    victim.pose = VictimPose::sitting;
  } else if (pose == "curled") {
    victim.pose = VictimPose::curled;
  } else {
    r.fail("pose", "expected lying, sitting or curled, got '" + pose + "'");
  }
  if (r.has("z")) victim.z_m = r.number("z");
  victim.height_m = r.positive_or("height", 0.8);
  if (r.has("look")) {
    const int look = r.integer("look");
    if (look < 0) r.fail("look", "expected an integer >= 0, got " + std::to_string(look));
    victim.look = look;
  }
  r.finish();
  require_inside(r, "at", arena, victim.at_m);
  return victim;
}

void check_robot_start(FieldReader& r, const Arena& arena, const ArenaCheckOptions& options,
                       const YAML::Node& elements_node) {
  const Eigen::Vector2d p = arena.robot.at_m;
  const double radius = options.robot_radius_m;
  if (arena.perimeter) {
    const double margin = radius + 0.5 * arena.wall_thickness_m;
    if (p.x() < margin || p.y() < margin || p.x() > arena.size_m.x() - margin ||
        p.y() > arena.size_m.y() - margin) {
      r.fail("at", "the robot start " + point_text(p) + " overlaps the perimeter wall (needs " +
                       std::to_string(margin) + " m of clearance)");
    }
  }
  for (size_t i = 0; i < arena.elements.size(); ++i) {
    if (distance_to_element(arena.elements[i], p) < radius) {
      r.fail("at", "the robot start " + point_text(p) + " overlaps elements[" + std::to_string(i) +
                       "] (" + element_kind(arena.elements[i]) + ", line " +
                       std::to_string(elements_node[i].Mark().line + 1) + ")");
    }
  }
  for (size_t i = 0; i < arena.victims.size(); ++i) {
    if ((arena.victims[i].at_m - p).norm() < radius + 0.5 * arena.victims[i].height_m) {
      r.fail("at",
             "the robot start " + point_text(p) + " overlaps victims[" + std::to_string(i) + "]");
    }
  }
}

Arena parse_arena_node(const YAML::Node& root, const std::string& source,
                       const ArenaCheckOptions& options) {
  FieldReader top(root, source, "");
  Arena arena;
  const std::string format = top.string("format");
  if (format != kArenaFormat) {
    top.fail("format", std::string("expected '") + kArenaFormat + "', got '" + format + "'");
  }
  arena.name = top.string("name");
  for (char c : arena.name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) {
      top.fail("name", "expected letters, digits, '_' or '-' only (it names the output folder)");
    }
  }
  arena.size_m = positive_size(top, "size");
  arena.perimeter = top.boolean_or("perimeter", true);
  if (top.has("wall_defaults")) {
    FieldReader defaults = top.map("wall_defaults");
    arena.wall_height_m = defaults.positive_or("height", 1.2);
    arena.wall_thickness_m = defaults.positive_or("thickness", 0.1);
    defaults.finish();
  }

  const YAML::Node elements = top.has("elements") ? top.node("elements") : YAML::Node();
  if (elements && !elements.IsNull() && !elements.IsSequence()) {
    top.fail("elements", "expected a list of elements");
  }
  for (size_t i = 0; elements.IsSequence() && i < elements.size(); ++i) {
    const std::string path = "elements[" + std::to_string(i) + "]";
    const YAML::Node item = elements[i];
    if (!item.IsMap() || item.size() != 1) {
      throw ConfigError(
          config_error_text(source, item, path,
                            "expected one of {wall: ...}, {inclined_ramp: ...}, {flat_ramp: ...}"));
    }
    const std::string kind = item.begin()->first.Scalar();
    FieldReader fields(item.begin()->second, source, path + "." + kind);
    if (kind == "wall") {
      arena.elements.emplace_back(read_wall(fields, arena));
    } else if (kind == "inclined_ramp") {
      arena.elements.emplace_back(read_inclined_ramp(fields, arena));
    } else if (kind == "flat_ramp") {
      arena.elements.emplace_back(read_flat_ramp(fields, arena));
    } else {
      throw ConfigError(config_error_text(
          source, item.begin()->first, path,
          "unknown element '" + kind + "' (expected wall, inclined_ramp or flat_ramp)"));
    }
  }

  const YAML::Node victims = top.has("victims") ? top.node("victims") : YAML::Node();
  if (victims && !victims.IsNull() && !victims.IsSequence()) {
    top.fail("victims", "expected a list of victims");
  }
  for (size_t i = 0; victims.IsSequence() && i < victims.size(); ++i) {
    const std::string path = "victims[" + std::to_string(i) + "]";
    FieldReader fields(victims[i], source, path);
    arena.victims.push_back(read_victim(fields, arena));
    for (size_t e = 0; e < arena.elements.size(); ++e) {
      if (std::holds_alternative<WallElement>(arena.elements[e]) &&
          distance_to_element(arena.elements[e], arena.victims.back().at_m) < 1e-9) {
        fields.fail("at", "the victim stands inside elements[" + std::to_string(e) + "] (wall)");
      }
    }
  }

  FieldReader robot = top.map("robot");
  arena.robot.at_m = robot.vec2("at");
  arena.robot.heading_deg = robot.number_or("heading", 0.0);
  robot.finish();
  require_inside(robot, "at", arena, arena.robot.at_m);
  check_robot_start(robot, arena, options, elements);

  if (top.has("route")) {
    const YAML::Node route = top.node("route");
    if (!route.IsSequence()) top.fail("route", "expected a list of [x, y] points");
    for (size_t i = 0; i < route.size(); ++i) {
      const std::string field = "route[" + std::to_string(i) + "]";
      const Eigen::Vector2d p = read_numbers(route[i], source, field, 2);
      if (!inside_arena(arena, p)) {
        throw ConfigError(config_error_text(source, route[i], field,
                                            "point " + point_text(p) + " lies outside the arena"));
      }
      arena.route_m.push_back(p);
    }
  }
  arena.goal_m = top.vec2("goal");
  require_inside(top, "goal", arena, arena.goal_m);
  top.finish();
  return arena;
}

// Shortest text that reads back as the same double.
std::string num(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string vec(const Eigen::Vector2d& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + "]";
}

}  // namespace

Arena parse_arena(const std::string& yaml_text, const std::string& source_name,
                  const ArenaCheckOptions& options) {
  return parse_arena_node(load_yaml_text(yaml_text, source_name), source_name, options);
}

Arena load_arena_file(const std::filesystem::path& path, const ArenaCheckOptions& options) {
  return parse_arena_node(load_yaml_file(path), path.string(), options);
}

std::string arena_to_yaml(const Arena& arena) {
  std::ostringstream out;
  out << "format: " << kArenaFormat << "\n";
  out << "name: " << arena.name << "\n";
  out << "size: " << vec(arena.size_m) << "\n";
  out << "perimeter: " << (arena.perimeter ? "true" : "false") << "\n";
  out << "wall_defaults: {height: " << num(arena.wall_height_m)
      << ", thickness: " << num(arena.wall_thickness_m) << "}\n";
  out << "elements:" << (arena.elements.empty() ? " []" : "") << "\n";
  for (const ArenaElement& element : arena.elements) {
    if (const auto* w = std::get_if<WallElement>(&element)) {
      out << "  - wall: {from: " << vec(w->from_m) << ", to: " << vec(w->to_m)
          << ", height: " << num(w->height_m) << ", thickness: " << num(w->thickness_m) << "}\n";
    } else if (const auto* r = std::get_if<InclinedRampElement>(&element)) {
      out << "  - inclined_ramp: {at: " << vec(r->at_m) << ", size: " << vec(r->size_m)
          << ", rise: " << num(r->rise_m) << ", heading: " << num(r->heading_deg) << "}\n";
    } else {
      const auto& f = std::get<FlatRampElement>(element);
      out << "  - flat_ramp: {at: " << vec(f.at_m) << ", size: " << vec(f.size_m)
          << ", height: " << num(f.height_m) << ", heading: " << num(f.heading_deg) << "}\n";
    }
  }
  out << "victims:" << (arena.victims.empty() ? " []" : "") << "\n";
  for (const VictimPlacement& v : arena.victims) {
    out << "  - {at: " << vec(v.at_m) << ", heading: " << num(v.heading_deg)
        << ", pose: " << victim_pose_name(v.pose) << ", height: " << num(v.height_m);
    if (v.z_m) out << ", z: " << num(*v.z_m);
    if (v.look) out << ", look: " << *v.look;
    out << "}\n";
  }
  out << "robot: {at: " << vec(arena.robot.at_m) << ", heading: " << num(arena.robot.heading_deg)
      << "}\n";
  if (!arena.route_m.empty()) {
    out << "route: [";
    for (size_t i = 0; i < arena.route_m.size(); ++i) {
      out << (i ? ", " : "") << vec(arena.route_m[i]);
    }
    out << "]\n";
  }
  out << "goal: " << vec(arena.goal_m) << "\n";
  return out.str();
}

void save_arena_file(const std::filesystem::path& path, const Arena& arena) {
  write_file_atomic(path, arena_to_yaml(arena));
}

}  // namespace rescue
