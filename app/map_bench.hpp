#pragma once
// `rescue bench-map`: the occupancy grid against OctoMap on identical recorded frames.

#include <filesystem>

namespace rescue {

struct MapBenchOptions {
  std::filesystem::path arena_path;
  std::filesystem::path robot_path;
  int frames = 60;              // depth frames recorded along the route
  int every = 30;               // record every N-th camera frame
  bool octomap_default = true;  // also time OctoMap's default mode (about 0.1 s a frame)
};

// Records the frames, inserts them into our grid and into octomap::OcTree (default and
// discretize modes) and prints times, memory, ratios and the voxels on which they disagree.
void run_map_bench(const MapBenchOptions& options);

}  // namespace rescue
