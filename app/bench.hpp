#pragma once
// `rescue bench`: render, physics and mission speed on this machine.

#include <filesystem>

namespace rescue {

struct BenchOptions {
  std::filesystem::path arena_path;
  std::filesystem::path robot_path;
  int render_frames = 300;      // frames per render mode
  int physics_steps = 24000;    // physics-only steps (robot driving, no camera)
  double mission_sim_s = 60.0;  // simulated seconds of the skeleton mission
  bool full_mission = true;     // also the whole mission, every module on, with its split
};

// Runs the measurements and prints them (figures, targets and ratios) to stdout.
void run_bench(const BenchOptions& options);

}  // namespace rescue
