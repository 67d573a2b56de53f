#pragma once
// The mission's topological map: built from the metric map and its semantic classes, scored
// against the arena's truth, and written out (JSON, GraphML, a picture over the semantic map).

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/image.hpp"
#include "mapping/topology.hpp"
#include "mapping/traversability.hpp"
#include "world/arena_model.hpp"

namespace rescue {

struct TopologyOptions {
  TopologyParams graph;
  TraversabilityParams traversability;
  double history_every_s = 30.0;  // the graph is rebuilt this often during the mapping drive
  double track_radius_m = 0.25;   // ground within this of the driven track carries the robot
};

struct TopologyBuild {
  std::vector<std::uint8_t> voxel_classes;  // the semantic classes, unclassified voxels filled
  TraversabilityMap map;
  std::vector<Segment> segments;
  Topology topology;
  double build_ms = 0.0;
  std::vector<Eigen::Vector3d> track_m;  // the track it was built with
};

// Builds the graph over the maps as they are; track_m is where the robot has driven (world x, y
// and ground z, as it believes), the last point where it stands.
TopologyBuild build_mission_topology(const OccupancyGrid& grid,
                                     const std::vector<std::uint8_t>& voxel_classes,
                                     const std::vector<Eigen::Vector3d>& track_m,
                                     const TopologyOptions& options);

// Nodes per class ({"floor": 10, ...}, every class named).
nlohmann::json nodes_by_class(const Topology& topology);

// The report section `topology`: nodes, nodes_by_class, edges, edges_crossing_walls (counted
// against the true walls), edges_not_drivable (straight drives the true traversability does
// not allow), nodes_off_truth (nodes where the truth has no room for the robot), and how the
// edges were chosen.
nlohmann::json topology_report(const TopologyBuild& build, const ArenaModel& model,
                               const TraversabilityMap& truth);

// The classes file beside a mission's metric_map.grid (semantic_classes.bin: the text
// "rescue-classes/1\n", the voxel count as 8 little-endian bytes, then one SegClass or 255 per
// voxel), so that `rescue topology` can rebuild the graph from a finished mission's maps.
void save_voxel_classes(const std::filesystem::path& path,
                        const std::vector<std::uint8_t>& classes);
// Throws std::runtime_error naming the file for a missing, foreign or truncated one, or one
// whose voxel count differs from `voxel_count`.
std::vector<std::uint8_t> load_voxel_classes(const std::filesystem::path& path, size_t voxel_count);

// A top-down picture of the map, 8 pixels per cell, +y up: free cells by surface (floor
// yellow, inclined ramp blue, flat ramp pink), cells the robot's centre may not take darker,
// obstacles red, unknown grey; with `reachable` (a mask per cell), free cells outside it paler.
ColorImage traversability_image(const TraversabilityMap& map,
                                const std::vector<std::uint8_t>* reachable = nullptr);
// Pixels per cell side in traversability_image; paint_cell fills one cell's square there.
constexpr int kCellPixels = 8;
void paint_cell(ColorImage& image, const TraversabilityMap& map, const Eigen::Vector2i& cell,
                Rgb8 colour);

// The driven track as topology.json holds it (`track_m`: [[x, y, z], ...]).
nlohmann::json track_json(const std::vector<Eigen::Vector3d>& track_m);

// topology.json (nodes with class and position, edges with weights, the track), topology.graphml,
// topology.png (the graph and `path` over the top-down semantic map, nodes coloured by class)
// and traversability.png.
void write_topology_exports(const std::filesystem::path& dir, const TopologyBuild& build,
                            const OccupancyGrid& grid, const std::vector<int>& path);

}  // namespace rescue
