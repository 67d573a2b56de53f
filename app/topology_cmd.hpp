#pragma once
// `rescue topology`: rebuilds the topological map from a finished mission's maps (its
// metric_map.grid, semantic_classes.bin and the track in topology.json) with other settings,
// plans to a goal over it, and writes the exports; for trying the graph's settings without
// driving the arena again.

#include <filesystem>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/topology_mapper.hpp"
#include "mapping/occupancy_grid.hpp"

namespace rescue {

struct TopologyCommandOptions {
  std::filesystem::path from;  // a mission's output folder (OUT/<arena>)
  std::filesystem::path out;   // empty: <from>/rebuilt
  TopologyOptions topology;
  std::optional<Eigen::Vector2d> goal_m;  // empty: the goal in <from>/report.json
};

// A finished mission's saved maps: metric_map.grid, semantic_classes.bin and the track in
// topology.json (std::runtime_error naming the file and field when one is missing or bad).
struct SavedMaps {
  std::optional<OccupancyGrid> grid;
  std::vector<std::uint8_t> classes;
  std::vector<Eigen::Vector3d> track;
};
SavedMaps load_saved_maps(const std::filesystem::path& from);
// A JSON file (std::runtime_error naming it when it cannot be read or parsed).
nlohmann::json read_json_file(const std::filesystem::path& path);

// Prints the graph's size, its connected parts and the plan; returns the exit code: 0 planned,
// 3 the goal is not reachable on the graph, 2 for missing or bad input (message on stderr).
int run_topology_command(const TopologyCommandOptions& options);

}  // namespace rescue
