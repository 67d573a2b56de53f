#pragma once
// The arena's true traversability and walls, the yardsticks of the topological map and of the
// navigation: what a robot knowing the arena exactly could drive, and which edges truly cross a
// wall.

#include <Eigen/Core>

#include "mapping/traversability.hpp"
#include "world/arena_model.hpp"

namespace rescue {

// The true surfaces and obstacles on cells of `spec`: per cell centre, the highest floor, ramp
// or platform top (found by bisection on the solid's exact shape), walls and victims as
// obstacles.
TraversabilityMap true_traversability(const ArenaModel& model, const CellSpec& spec,
                                      const TraversabilityParams& params);

// True when the segment a-b (world, m) crosses a true wall's footprint.
bool crosses_true_wall(const ArenaModel& model, const Eigen::Vector2d& a_m,
                       const Eigen::Vector2d& b_m);

}  // namespace rescue
