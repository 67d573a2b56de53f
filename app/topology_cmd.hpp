#pragma once
// `rescue topology`: rebuilds the topological map from a finished mission's maps (its
// metric_map.grid, semantic_classes.bin and the track in topology.json) with other settings,
// plans to a goal over it, and writes the exports; for trying the graph's settings without
// driving the arena again.

#include <filesystem>
#include <optional>

#include <Eigen/Core>

#include "app/topology_mapper.hpp"

namespace rescue {

struct TopologyCommandOptions {
  std::filesystem::path from;  // a mission's output folder (OUT/<arena>)
  std::filesystem::path out;   // empty: <from>/rebuilt
  TopologyOptions topology;
  std::optional<Eigen::Vector2d> goal_m;  // empty: the goal in <from>/report.json
};

// Prints the graph's size, its connected parts and the plan; returns the exit code: 0 planned,
// 3 the goal is not reachable on the graph, 2 for missing or bad input (message on stderr).
int run_topology_command(const TopologyCommandOptions& options);

}  // namespace rescue
