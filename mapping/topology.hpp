#pragma once
// The source study's topological map: segments of the semantic voxel map, nodes placed on them
// by its rules (inclined ramps: one node on the flat ground at the bottom edge; flat ramps: one
// node, or one per half when long; floor: as few nodes as cover it), edges between nearest
// nodes that never cross a wall, a minimum spanning tree over them (rerun with raised weights
// where a chosen edge crosses a wall), and Dijkstra over the result.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mapping/occupancy_grid.hpp"
#include "mapping/traversability.hpp"

namespace rescue {

// A connected region of occupied voxels of one semantic class (SegClass).
struct Segment {
  int seg_class = 0;
  size_t voxels = 0;
  Eigen::Vector3d min_m, max_m, centroid_m;  // world frame
  // Inclined ramps: the unit direction down the slope (x, y) and the slope (deg), from a plane
  // fitted to the voxel centres.
  Eigen::Vector2d downhill = Eigen::Vector2d::Zero();
  double slope_deg = 0.0;
  Eigen::Vector2d bottom_edge_m = Eigen::Vector2d::Zero();  // mid-point of the lowest edge
  // Flat ramps: the unit direction of the longer side and the extent along it (m).
  Eigen::Vector2d long_axis = Eigen::Vector2d::UnitX();
  double length_m = 0.0;
};

// Gives occupied voxels without a class (none of their points was segmented) the majority
// class of their classified 26-neighbours, `passes` times over.
void fill_unclassified(const OccupancyGrid& grid, std::vector<std::uint8_t>& voxel_classes,
                       int passes = 2);

// Connected components (26-neighbourhood) of the occupied voxels per class; components under
// `min_voxels` are dropped as noise. voxel_classes holds a SegClass or kSegIgnore per voxel.
std::vector<Segment> find_segments(const OccupancyGrid& grid,
                                   const std::vector<std::uint8_t>& voxel_classes,
                                   size_t min_voxels = 12);

struct TopoNode {
  Eigen::Vector3d position_m;  // world frame, on the surface the robot stands on
  int seg_class = 0;           // the class of the segment it stands for
  int segment = -1;            // index in the segments; -1 for floor nodes
};

struct TopoEdge {
  int a = 0, b = 0;
  double weight_m = 0.0;  // straight-line length
};

struct TopologyParams {
  double floor_cover_radius_m = 1.0;       // every reachable floor cell within this of a node
  double floor_candidate_spacing_m = 0.2;  // floor nodes are chosen from cells this far apart
  double split_flat_ramp_above_m = 1.8;    // a flat ramp longer than this gets two nodes
  double ramp_node_offset_m = 0.35;        // ramp nodes stand this far beyond the bottom edge
  double max_edge_m = 2.6;                 // candidate edges join nodes at most this far apart
  // Each floor node's nearest nodes it can drive to become candidate edges (ramp nodes: all).
  int neighbours = 6;
  int max_mst_reruns = 20;
  // Two nodes within max_edge_m whose free cells join them by a path this many times shorter
  // (after detour_slack_m) than the straight drives between nodes do get connectors along
  // that path: a passage round a wall's end the cover left without a node.
  double detour_ratio = 1.5;
  double detour_slack_m = 0.5;
  bool keep_all_free_edges = false;  // true: the tree and every edge both tests pass
};

struct Topology {
  std::vector<TopoNode> nodes;
  std::vector<TopoEdge> edges;  // the spanning tree (or every free edge, as asked)
  size_t candidate_edges = 0;
  size_t rejected_crossing_walls = 0;  // candidates the study's wall test refuses
  size_t kept_near_walls = 0;   // of them, tree edges kept as the only join of their two sides
  size_t rejected_blocked = 0;  // candidates the robot's footprint cannot follow
  int mst_reruns = 0;           // spanning trees rebuilt with raised weights
  size_t floor_cells = 0, floor_cells_covered = 0;  // reachable floor cells, and covered ones
  // Nodes added to join groups of nodes the cover left apart (a lattice point seen from two
  // groups, or points along the free cells' shortest path between them or past a detour).
  size_t connector_nodes = 0;
  size_t detours_joined = 0;  // node pairs joined by connectors where the graph went round
};

// Places the nodes and edges over the segments. Walls are the cells holding wall-class voxels
// (wall_cells, per TraversabilityMap cell), inflated by the robot's radius, for the study's
// wall test; the footprint test uses the traversability map. `start_m` is where the robot is:
// only floor reachable from it is covered.
Topology build_topology(const std::vector<Segment>& segments, const TraversabilityMap& map,
                        const std::vector<std::uint8_t>& wall_cells, const Eigen::Vector2d& start_m,
                        const TopologyParams& params);

// The cells holding a voxel of the given class (per TraversabilityMap cell of the grid).
std::vector<std::uint8_t> class_cells(const OccupancyGrid& grid,
                                      const std::vector<std::uint8_t>& voxel_classes,
                                      int seg_class);

// True when the segment a-b passes within `radius_m` of a marked cell.
bool segment_touches(const CellSpec& spec, const std::vector<std::uint8_t>& cells,
                     const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m, double radius_m);

// Kruskal's minimum spanning forest over `node_count` nodes: the indices of the chosen edges,
// in order of weight (ties by index).
std::vector<size_t> minimum_spanning_forest(size_t node_count, const std::vector<TopoEdge>& edges);

// The sizes of the graph's connected parts, largest first.
std::vector<size_t> connected_part_sizes(size_t node_count, const std::vector<TopoEdge>& edges);

// Dijkstra from `from` to `to` over undirected weighted edges: the node sequence (empty when
// `to` cannot be reached) and its length.
std::vector<int> shortest_path(size_t node_count, const std::vector<TopoEdge>& edges, int from,
                               int to, double* length_m = nullptr);

}  // namespace rescue
