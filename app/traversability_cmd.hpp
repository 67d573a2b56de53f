#pragma once
// `rescue traversability`: the map the explorer plans on, rebuilt from a finished mission's
// saved maps and printed cell by cell over a region: what each cell is, whether the margins
// block it, its height, and whether the robot reaches it from a point. For reading why a way
// is closed without driving the arena again.

#include <array>
#include <filesystem>
#include <optional>

#include <Eigen/Core>

#include "mapping/traversability.hpp"

namespace rescue {

struct TraversabilityCommandOptions {
  std::filesystem::path from;  // a mission's output folder (OUT/<arena>)
  // x0 x1 y0 y1 (m); empty: the whole map.
  std::optional<std::array<double, 4>> region_m;
  // Reachability from here; empty: from where the track ends.
  std::optional<Eigen::Vector2d> from_m;
  TraversabilityParams params;  // the explorer's rules are set on top (level wheels, ramp sides)
  // Which of params' rules the command line gave; the others are the run's own, from the
  // report's `options` (fitted-ramp-slopes, level-ramps-are-floor, robot-radius,
  // path-clearance, ramp-cost: 1 where a report written before session 28 has none, and
  // hit-heights: off where one written before session 35 has none, as its run had it), or
  // params' when the report has no `options` (one written before session 24).
  bool fitted_ramp_slopes_given = false, level_ramps_given = false, robot_radius_given = false;
  bool hit_heights_given = false;
  bool with_victims = true;  // the found victims (report.json) as the explorer's obstacles
  // Every walkable cell's surface height as its digit, free or blocked, reached or not (what
  // the margins and the reach hide: a ramp's layers, a step the map holds).
  bool heights = false;
  // Over that, 'v' on the walkable cells beside a drop (a platform's or a ramp's side): with
  // the obstacles, the cells whose margins block.
  bool drops = false;
  // The frontier clusters with a cell in the region, each with the goal score_frontiers gives
  // it from the reachability's point, or why it has none (explain_goals); the goal rules are
  // the run's own (goals-by-view, goal-ramp-clearance, look-at-start).
  bool frontiers = false;
  std::optional<bool> level_ramp_goals;  // FrontierParams::level_ramp_goals; empty: the run's
  std::optional<bool> uphill_goals;      // FrontierParams::uphill_goals; empty: the run's
  double track_radius_m = 0.25;          // TopologyOptions::track_radius_m
};

// Prints the legend, the region's rows (north at the top) and the areas; returns 0, or 2 for
// missing or bad input (message on stderr).
int run_traversability_command(const TraversabilityCommandOptions& options);

}  // namespace rescue
