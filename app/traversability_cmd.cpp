#include "app/traversability_cmd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "app/explorer.hpp"
#include "app/topology_cmd.hpp"
#include "mapping/frontiers.hpp"
#include "mapping/topology.hpp"

namespace rescue {

namespace {

char kind_letter(CellKind k) {
  switch (k) {
    case CellKind::unknown:
      return '.';
    case CellKind::floor:
      return 'f';
    case CellKind::inclined_ramp:
      return 'r';
    case CellKind::flat_ramp:
      return 'p';
    case CellKind::obstacle:
      return '#';
  }
  return '?';
}

// The clusters with a cell between c0 and c1, with their goals from `from` or why none.
void print_frontiers(const TraversabilityMap& map, const Eigen::Vector2d& from,
                     const Eigen::Vector2i& c0, const Eigen::Vector2i& c1,
                     const FrontierParams& params) {
  const std::vector<double> distance_m = map.distances_from({map.index(map.cell_of(from))});
  std::vector<FrontierCluster> clusters = find_frontiers(map, params);
  score_frontiers(map, distance_m, params, clusters);
  size_t shown = 0;
  for (const FrontierCluster& cluster : clusters) {
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    bool inside = false;
    for (const size_t i : cluster.cells) {
      const Eigen::Vector2i c = map.cell_at(i);
      inside = inside || (c.x() >= c0.x() && c.x() <= c1.x() && c.y() >= c0.y() && c.y() <= c1.y());
      lo = lo.cwiseMin(map.centre_of(c));
      hi = hi.cwiseMax(map.centre_of(c));
    }
    if (!inside) continue;
    ++shown;
    std::printf(
        "frontier: %zu cells round (%.2f, %.2f), x %.2f-%.2f, y %.2f-%.2f: ", cluster.cells.size(),
        cluster.centroid_m.x(), cluster.centroid_m.y(), lo.x(), hi.x(), lo.y(), hi.y());
    if (cluster.goal_cell != SIZE_MAX) {
      const Eigen::Vector2d g = map.centre_of(map.cell_at(cluster.goal_cell));
      std::printf("goal (%.2f, %.2f), path %.2f m, looking at (%.2f, %.2f), score %.2f\n", g.x(),
                  g.y(), cluster.path_m, cluster.look_at_m.x(), cluster.look_at_m.y(),
                  cluster.score);
      continue;
    }
    const GoalRefusals why = explain_goals(map, distance_m, params, cluster);
    std::printf(
        "no goal; of %zu (frontier cell, view ring cell) pairs: %zu not free, %zu not reached, "
        "%zu on an inclined ramp, %zu not level round, %zu near a rising ramp, %zu unseen "
        "looking at assumed ground, %zu nearer than the camera's lower edge, %zu behind an "
        "obstacle, %zu hidden by a surface above the line of sight, %zu usable\n",
        why.tried, why.blocked, why.unreached, why.on_ramp, why.not_level, why.near_ramp,
        why.from_unseen, why.too_near, why.behind_obstacle, why.below_surface, why.usable);
  }
  std::printf(
      "frontiers: %zu of %zu clusters in the region, goals from (%.2f, %.2f) (the explorer's "
      "given-up frontiers, tilt spots and assumed start are not in the saved maps)\n",
      shown, clusters.size(), from.x(), from.y());
}

}  // namespace

int run_traversability_command(const TraversabilityCommandOptions& options) {
  SavedMaps saved;
  std::vector<Eigen::Vector2d> victims;
  TraversabilityParams params = options.params;
  // As the mission's explorer builds it (app/mission.cpp), but for the start's assumed floor.
  ExplorationOptions exploration;
  std::string rules = "the defaults";
  std::string final_note;
  try {
    saved = load_saved_maps(options.from);
    const std::filesystem::path report_path = options.from / "report.json";
    // The report is needed for the victims; without them a folder without one takes the defaults.
    const nlohmann::json report = options.with_victims || std::filesystem::exists(report_path)
                                      ? read_json_file(report_path)
                                      : nlohmann::json::object();
    if (report.contains("options") && report["options"].is_object()) {
      const nlohmann::json& o = report["options"];
      const auto field = [&](const char* key, bool boolean) {
        nlohmann::json v = o.value(key, nlohmann::json());
        if (boolean ? !v.is_boolean() : !v.is_number()) {
          throw std::runtime_error(report_path.string() + ": field options." + key +
                                   (boolean ? ": expected true or false" : ": expected a number"));
        }
        return v;
      };
      if (!options.fitted_ramp_slopes_given)
        params.fitted_ramp_slopes = field("fitted-ramp-slopes", true).get<bool>();
      if (!options.level_ramps_given)
        params.level_ramps_are_floor = field("level-ramps-are-floor", true).get<bool>();
      if (!options.robot_radius_given)
        params.robot_radius_m = field("robot-radius", false).get<double>();
      exploration.path_clearance_m = field("path-clearance", false).get<double>();
      const auto whole = [&](const char* key, int lo, int hi) {
        const double n = field(key, false).get<double>();
        if (!(n >= lo && n <= hi && n == std::floor(n))) {
          throw std::runtime_error(report_path.string() + ": field options." + key +
                                   ": expected a whole number from " + std::to_string(lo) + " to " +
                                   std::to_string(hi));
        }
        return int(n);
      };
      // Reports before session 37 had no class-fill-passes: their runs filled two voxels deep;
      // before session 38 they had no final rules (ExplorationOptions::final_class_fill_passes).
      exploration.class_fill_passes =
          o.contains("class-fill-passes") ? whole("class-fill-passes", 0, 100) : 2;
      const nlohmann::json final_from =
          report.contains("exploration") && report["exploration"].is_object()
              ? report["exploration"].value("final_rules_from_s", nlohmann::json())
              : nlohmann::json();
      if (!final_from.is_null() && !final_from.is_number()) {
        throw std::runtime_error(report_path.string() +
                                 ": field exploration.final_rules_from_s: expected a number or "
                                 "null");
      }
      if (final_from.is_number() && o.contains("final-class-fill-passes")) {
        exploration.class_fill_passes = whole("final-class-fill-passes", 0, 100);
        exploration.frontiers.min_cluster_cells = whole("final-min-cluster", 1, 1000);
        final_note = " (the explorer's final rules, from its first check before ending)";
      }
      if (!options.hit_heights_given)
        params.hit_height_surfaces =
            o.contains("hit-heights") && field("hit-heights", true).get<bool>();
      // Reports before session 28 had no ramp cost: their runs counted ramps as the floor.
      exploration.ramp_cost_factor =
          o.contains("ramp-cost") ? field("ramp-cost", false).get<double>() : 1.0;
      // The goal rules, in reports since sessions 24-27.
      FrontierParams& f = exploration.frontiers;
      if (o.contains("goals-by-view")) f.goals_by_view = field("goals-by-view", true).get<bool>();
      if (o.contains("look-at-start"))
        f.assumed_is_frontier = field("look-at-start", true).get<bool>();
      if (o.contains("level-ramp-goals"))
        f.level_ramp_goals = field("level-ramp-goals", true).get<bool>();
      if (o.contains("uphill-goals")) f.uphill_goals = field("uphill-goals", true).get<bool>();
      if (o.contains("goal-ramp-clearance"))
        f.goal_ramp_clearance_m = field("goal-ramp-clearance", false).get<double>();
      rules = "the run's own (report.json options)";
    }
    if (options.with_victims) {
      if (report.contains("victims") && report["victims"].is_object() &&
          report["victims"].contains("list")) {
        for (const nlohmann::json& v : report["victims"]["list"]) {
          const nlohmann::json& p = v.value("position_m", nlohmann::json());
          if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number()) {
            throw std::runtime_error(report_path.string() +
                                     ": field victims.list[].position_m: expected [x, y, z]");
          }
          victims.emplace_back(p[0].get<double>(), p[1].get<double>());
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rescue traversability: %s\n", e.what());
    return 2;
  }
  const OccupancyGrid& grid = *saved.grid;
  std::vector<std::uint8_t> classes = saved.classes;
  fill_unclassified(grid, classes, exploration.class_fill_passes);
  TraversabilityMap map =
      TraversabilityMap::from_maps(grid, classes, explorer_traversability(params, exploration));
  map.mark_driven(saved.track, options.track_radius_m);
  mark_found_victims(map, victims, exploration);
  map.update_margins();

  Eigen::Vector2d from = options.from_m ? *options.from_m : saved.track.back().head<2>();
  // Beside a wall the robot's own cell may be blocked by the margin: the nearest free one, as
  // the explorer plans from.
  Eigen::Vector2d nearest = from;
  if (map.nearest_free(from, 0.5, nearest)) from = nearest;
  const CellSpec& map_spec = map.spec();
  if (!map.contains(map.cell_of(from))) {
    const Eigen::Vector2d lo = map_spec.origin_m;
    const Eigen::Vector2d hi = lo + map_spec.resolution_m * map_spec.dims.cast<double>();
    std::fprintf(stderr,
                 "rescue traversability: --at %.2f %.2f: expected a point inside the map (x %.2f "
                 "to %.2f, y %.2f to %.2f)\n",
                 from.x(), from.y(), lo.x(), hi.x(), lo.y(), hi.y());
    return 2;
  }
  const std::vector<std::uint8_t> reach = map.reachable_from(from);
  const CellSpec& spec = map.spec();
  const Eigen::Vector2d lo = spec.origin_m;
  const Eigen::Vector2d hi = lo + spec.resolution_m * spec.dims.cast<double>();
  std::array<double, 4> r = options.region_m.value_or(std::array{lo.x(), hi.x(), lo.y(), hi.y()});
  const Eigen::Vector2i c0 = map.cell_of({std::max(r[0], lo.x()), std::max(r[2], lo.y())});
  const Eigen::Vector2i c1 =
      map.cell_of({std::min(r[1], hi.x() - 1e-6), std::min(r[3], hi.y() - 1e-6)});
  if (c1.x() < c0.x() || c1.y() < c0.y()) {
    std::fprintf(stderr,
                 "rescue traversability: --region: expected x0 < x1, y0 < y1 inside the map\n");
    return 2;
  }
  if (options.heights) {
    std::printf(
        "legend: per cell, a digit: walkable (floor, inclined or flat ramp), its surface height "
        "in tenths of a metre (9: 0.9 m and above), free or not%s; '#': an obstacle; '.': "
        "unknown\n",
        options.drops ? " ('v': beside a drop, its margin blocks)" : "");
  } else {
    std::printf(
        "legend: per cell, a digit: free and reached from (%.2f, %.2f), its surface height in "
        "tenths of a metre (9: 0.9 m and above); lower-case f r p: free, not reached (floor, "
        "inclined ramp, flat ramp); upper-case F R P and #: blocked by the margins (# an "
        "obstacle); '.': unknown\n",
        from.x(), from.y());
  }
  // Column labels: over the cell at each whole metre its last digit ('-' for a negative one),
  // and under them the cell's tenths above that metre (x = -0.1 m: 9 above the -1 m mark).
  for (int row = 0; row < 2; ++row) {
    std::printf("%7s", row == 0 ? "x" : "");
    for (int x = c0.x(); x <= c1.x(); ++x) {
      const int tenths =
          int(std::lround(map.centre_of(Eigen::Vector2i(x, c0.y())).x() * 10.0 - 0.5));
      const int metre = int(std::floor(tenths / 10.0)), units = tenths - 10 * metre;
      const char mark = metre < 0 ? '-' : char('0' + metre % 10);
      std::printf("%c", row == 0 ? (units == 0 ? mark : ' ') : char('0' + units));
    }
    std::printf("\n");
  }
  const std::vector<std::uint8_t> drops = options.drops ? map.drops() : std::vector<std::uint8_t>();
  const auto height_digit = [&](size_t i) {
    return char('0' + std::clamp(int(std::lround(map.surface_z_m(i) * 10.0)), 0, 9));
  };
  size_t free_cells = 0, reached = 0;
  for (int y = c1.y(); y >= c0.y(); --y) {
    std::printf("%6.2f ", map.centre_of(Eigen::Vector2i(c0.x(), y)).y());
    for (int x = c0.x(); x <= c1.x(); ++x) {
      const size_t i = map.index({x, y});
      const CellKind k = map.kind(i);
      char ch = kind_letter(k);
      if (options.heights) {
        if (walkable(k)) ch = options.drops && drops[i] ? 'v' : height_digit(i);
      } else if (k != CellKind::unknown && k != CellKind::obstacle) {
        if (!map.free(i)) {
          ch = char(ch - 'a' + 'A');
        } else if (reach[i]) {
          ch = height_digit(i);
        }
      }
      free_cells += map.free(i);
      reached += reach[i] != 0;
      std::printf("%c", ch);
    }
    std::printf("\n");
  }
  const double cell_m2 = spec.resolution_m * spec.resolution_m;
  std::printf("region: %.1f m^2 free, %.1f m^2 of it reached; %zu victims marked\n",
              cell_m2 * double(free_cells), cell_m2 * double(reached), victims.size());
  std::printf(
      "rules: %s but as given: fitted ramp slopes %s, level ramps are floor %s, hit heights %s, "
      "robot radius %.2f m, path clearance %.2f m, ramp cost %.2f, classes filled %d voxels "
      "deep, frontier clusters of %d cells%s\n",
      rules.c_str(), params.fitted_ramp_slopes ? "on" : "off",
      params.level_ramps_are_floor ? "on" : "off", params.hit_height_surfaces ? "on" : "off",
      params.robot_radius_m, exploration.path_clearance_m, exploration.ramp_cost_factor,
      exploration.class_fill_passes, exploration.frontiers.min_cluster_cells, final_note.c_str());
  if (options.level_ramp_goals) exploration.frontiers.level_ramp_goals = *options.level_ramp_goals;
  if (options.uphill_goals) exploration.frontiers.uphill_goals = *options.uphill_goals;
  if (options.frontiers) print_frontiers(map, from, c0, c1, exploration.frontiers);
  return 0;
}

}  // namespace rescue
