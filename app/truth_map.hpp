#pragma once
// The arena's true traversability and walls, the yardsticks of the topological map and of the
// navigation: what a robot knowing the arena exactly could drive, and which edges truly cross a
// wall.

#include <vector>

#include <Eigen/Core>

#include "mapping/traversability.hpp"
#include "world/arena_model.hpp"

namespace rescue {

// The true surfaces and obstacles on cells of `spec`: per cell centre, the highest floor, ramp
// or platform top (found by bisection on the solid's exact shape), walls and victims as
// obstacles.
TraversabilityMap true_traversability(const ArenaModel& model, const CellSpec& spec,
                                      const TraversabilityParams& params);

// The floor the robot's body (params without margin) can reach from a start (world x, y) in
// the true arena: the cells its centre can reach, the yardstick of exploration's coverage.
class ReachableFloor {
 public:
  ReachableFloor(const ArenaModel& model, const CellSpec& spec, const TraversabilityParams& body,
                 const Eigen::Vector2d& start_m);
  size_t cells() const { return cells_.size(); }
  double area_m2() const { return double(cells_.size()) * spec_.resolution_m * spec_.resolution_m; }
  // The share (0 to 1) of those cells where `map` (on the same cells) knows a walkable surface.
  double observed_share(const TraversabilityMap& map) const;
  // Of the cells not observed, how many the map holds as unknown and as obstacles.
  void missing(const TraversabilityMap& map, size_t& unknown, size_t& obstacle) const;
  // The cells not observed, clustered 8-connected, largest first: where an exploration left
  // reachable floor unseen.
  struct MissingRegion {
    size_t cells = 0, unknown = 0, obstacle = 0;
    Eigen::Vector2d centroid_m{0.0, 0.0};
    Eigen::Vector2d min_m{0.0, 0.0}, max_m{0.0, 0.0};  // the cells' centres' bounds
  };
  std::vector<MissingRegion> missing_regions(const TraversabilityMap& map) const;

 private:
  // Throws std::invalid_argument unless `map` has the truth's cells (the indices are shared).
  void check_cells(const TraversabilityMap& map) const;
  std::vector<size_t> cells_;
  CellSpec spec_;
};

// True when the segment a-b (world, m) crosses a true wall's footprint.
bool crosses_true_wall(const ArenaModel& model, const Eigen::Vector2d& a_m,
                       const Eigen::Vector2d& b_m);

}  // namespace rescue
