#pragma once
// Random NIST-style arenas on the 1.2 m grid, for training and testing the perception modules
// on arenas they were not tuned on. The same seed and size give the same arena.

#include <cstdint>
#include <string>

#include "world/arena.hpp"

namespace rescue {

// The largest side generate_arena accepts (m).
inline constexpr double kArenaGenMaxSide = 200.0;

struct ArenaGenOptions {
  std::uint64_t seed = 1;
  // Requested size (m); rounded down to whole 1.2 m cells, at least 3 x 3 cells.
  double width_m = 7.2, height_m = 6.0;
};

inline constexpr double kArenaCell = 1.2;

// An arena of walls on cell edges, elevated flat ramps (one or two cells, 0.21-0.44 m high)
// each reached by an inclined ramp of the same rise, free-standing inclined ramps of 10-20 deg,
// victims (lying, sitting or curled; 0.65-1.0 m; 72 looks) in dead-end floor cells, about a
// third of them in a box (a wall 0.35-0.6 m high across half of the dead end's opening), a robot
// start and a route that visits every other floor cell (a depth-first tour over cells whose shared
// edge has no wall, so every leg is a straight drive between neighbouring cell centres), and a goal
// in the floor cell farthest from the start. Passes load_arena_file's checks.
Arena generate_arena(const ArenaGenOptions& options);

}  // namespace rescue
