#include "app/map_bench.hpp"

#include <chrono>
#include <cstdio>
#include <memory>

#include <octomap/OcTree.h>

#include "app/simulation.hpp"
#include "mapping/occupancy_grid.hpp"
#include "world/arena_file.hpp"

namespace rescue {

namespace {

using Clock = std::chrono::steady_clock;

struct RecordedFrame {
  DepthImage depth;
  Transform T_world_camera;
};

std::vector<RecordedFrame> record(const MapBenchOptions& options, const Arena& arena,
                                  RobotParams robot, CameraIntrinsics& intrinsics) {
  SimulationOptions sim_options;
  sim_options.camera_mode = RenderMode::depth_only;
  sim_options.steer_by_ground_truth = true;
  Simulation sim(arena, robot, sim_options);
  intrinsics = sim.camera().intrinsics();
  std::vector<RecordedFrame> frames;
  sim.set_frame_callback([&](const CameraFrame& frame) {
    if (frame.index % options.every != 0) return;
    frames.push_back({frame.depth, frame.T_world_camera});
    if (int(frames.size()) >= options.frames) sim.request_stop();
  });
  sim.run(sim.route_time_budget_s());
  return frames;
}

octomap::Pointcloud to_octomap_cloud(const RecordedFrame& f, const CameraIntrinsics& k) {
  octomap::Pointcloud cloud;
  cloud.reserve(f.depth.pixels.size());
  for (int v = 0; v < f.depth.height; ++v) {
    for (int u = 0; u < f.depth.width; ++u) {
      const float z = f.depth.at(u, v);
      if (!(z > 0)) continue;
      const Eigen::Vector3d p = f.T_world_camera * k.back_project(u, v, z);
      cloud.push_back(float(p.x()), float(p.y()), float(p.z()));
    }
  }
  return cloud;
}

struct Run {
  double ms_per_frame = 0;
  double points_per_s = 0;
  size_t memory_bytes = 0;
};

// A grid aligned with OctoMap's voxels (boundaries at multiples of the resolution).
GridSpec octomap_aligned_spec(const Arena& arena, double res) {
  GridSpec spec;
  spec.resolution_m = res;
  spec.origin_m = Eigen::Vector3d(-0.2, -0.2, -0.2);
  spec.dims =
      Eigen::Vector3i(int(std::ceil((arena.size_m.x() + 0.4) / res)),
                      int(std::ceil((arena.size_m.y() + 0.4) / res)), int(std::ceil(2.6 / res)));
  return spec;
}

}  // namespace

void run_map_bench(const MapBenchOptions& options) {
  const Arena arena = load_arena_file(options.arena_path);
  RobotParams robot = load_robot_params(options.robot_path);
  CameraIntrinsics k;
  const auto frames = record(options, arena, robot, k);
  size_t valid_points = 0;
  std::vector<octomap::Pointcloud> clouds;
  for (const RecordedFrame& f : frames) {
    clouds.push_back(to_octomap_cloud(f, k));
    valid_points += clouds.back().size();
  }
  const size_t pixels = frames.size() * size_t(k.width) * size_t(k.height);
  std::printf(
      "rescue bench-map: arena %s, %zu frames of %dx%d (%zu valid points), 0.1 m, "
      "max range %.1f m\n",
      arena.name.c_str(), frames.size(), k.width, k.height, valid_points, robot.camera.max_range_m);
  const double res = 0.1;
  const double max_range = robot.camera.max_range_m;

  // Ours with OctoMap's clearing (no free-space cap, no margin, every voxel passed, rays to
  // voxel centres).
  InsertParams same;
  same.max_range_m = max_range;
  same.free_range_m = 0;
  same.surface_margin_m = 0;
  same.clear_radius_voxels = 1.0;
  same.occupied_clear_radius_voxels = 1.0;
  same.trace_to_points = false;
  InsertParams mission_params;  // ours as the mission runs it
  mission_params.max_range_m = max_range;
  // Each contender runs kRepeats times on a fresh map, interleaved, and keeps its fastest run:
  // this machine is shared, and single runs vary by up to 2x.
  constexpr int kRepeats = 3;
  const GridSpec spec = octomap_aligned_spec(arena, res);
  // The same frames into a grid the size of the 52 x 15 m arena (same origin, so every point
  // lands in the same voxel): the cost per frame must not depend on the grid's size.
  GridSpec large_spec = spec;
  large_spec.dims.x() = std::max(spec.dims.x(), int(std::ceil(52.4 / res)));
  large_spec.dims.y() = std::max(spec.dims.y(), int(std::ceil(15.4 / res)));
  auto run_ours = [&](const InsertParams& params, std::unique_ptr<OccupancyGrid>& grid,
                      const GridSpec& grid_spec) {
    grid = std::make_unique<OccupancyGrid>(grid_spec, OccupancyParams{});
    const auto t0 = Clock::now();
    for (const RecordedFrame& f : frames) grid->insert_depth(f.depth, k, f.T_world_camera, params);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  auto run_octomap = [&](bool discretize, std::unique_ptr<octomap::OcTree>& tree) {
    tree = std::make_unique<octomap::OcTree>(res);
    const auto t0 = Clock::now();
    for (size_t i = 0; i < frames.size(); ++i) {
      const Eigen::Vector3d o = frames[i].T_world_camera.translation();
      tree->insertPointCloud(clouds[i], octomap::point3d(float(o.x()), float(o.y()), float(o.z())),
                             max_range, false, discretize);
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  std::unique_ptr<OccupancyGrid> ours_grid, mission_grid, large_grid;
  std::unique_ptr<octomap::OcTree> fast_tree, slow_tree;
  double ours_s = 1e30, mission_s = 1e30, large_s = 1e30, fast_s = 1e30, slow_s = 0.0;
  for (int r = 0; r < kRepeats; ++r) {
    ours_s = std::min(ours_s, run_ours(same, ours_grid, spec));
    mission_s = std::min(mission_s, run_ours(mission_params, mission_grid, spec));
    large_s = std::min(large_s, run_ours(mission_params, large_grid, large_spec));
    fast_s = std::min(fast_s, run_octomap(true, fast_tree));
  }
  // OctoMap's default mode is slow enough that one run's noise does not matter.
  if (options.octomap_default) slow_s = run_octomap(false, slow_tree);
  const OccupancyGrid& ours = *ours_grid;
  const octomap::OcTree& fast = *fast_tree;

  // confusion[ours][theirs], states as VoxelState (unknown, free, occupied).
  size_t confusion[3][3] = {};
  auto disagreement = [&](const OccupancyGrid& grid, const octomap::OcTree& tree, size_t& known) {
    size_t differ = 0;
    known = 0;
    for (auto& row_counts : confusion)
      for (size_t& c : row_counts) c = 0;
    const Eigen::Vector3i dims = grid.spec().dims;
    for (int z = 0; z < dims.z(); ++z)
      for (int y = 0; y < dims.y(); ++y)
        for (int x = 0; x < dims.x(); ++x) {
          const Eigen::Vector3i key(x, y, z);
          const Eigen::Vector3d c = grid.centre_of(key);
          const octomap::OcTreeNode* node =
              tree.search(octomap::point3d(float(c.x()), float(c.y()), float(c.z())));
          const VoxelState theirs = !node                       ? VoxelState::unknown
                                    : tree.isNodeOccupied(node) ? VoxelState::occupied
                                                                : VoxelState::free;
          const VoxelState mine = grid.state(key);
          ++confusion[int(mine)][int(theirs)];
          if (mine == VoxelState::unknown && theirs == VoxelState::unknown) continue;
          ++known;
          differ += mine != theirs;
        }
    return differ;
  };

  const double n = double(frames.size());
  auto row = [&](const char* what, double seconds, size_t memory) {
    std::printf("%-40s %8.2f ms/frame %8.1f Mpoints/s %8.1f MB\n", what, 1000.0 * seconds / n,
                double(pixels) / seconds / 1e6, double(memory) / (1024.0 * 1024.0));
  };
  const size_t grid_bytes = ours.memory_bytes();
  row("ours, OctoMap's clearing", ours_s, grid_bytes);
  row("ours, mission settings", mission_s, grid_bytes);
  char large_what[64];
  std::snprintf(large_what, sizeof large_what, "ours, mission settings, %.0f x %.0f m grid",
                large_spec.dims.x() * res, large_spec.dims.y() * res);
  row(large_what, large_s, large_grid->memory_bytes());
  row("OctoMap insertPointCloud, discretize", fast_s, fast.memoryUsage());
  if (options.octomap_default) {
    row("OctoMap insertPointCloud, default", slow_s, slow_tree->memoryUsage());
  }
  std::printf("speed-up over OctoMap discretize: %.1fx (target >= 3x)\n", fast_s / ours_s);
  std::printf("same frames, large grid / own grid: %+.0f %% per frame (target within 15 %%)\n",
              100.0 * (large_s / mission_s - 1.0));
  if (options.octomap_default) {
    std::printf("speed-up over OctoMap default:    %.1fx (target >= 30x)\n", slow_s / ours_s);
  }
  size_t known = 0;
  const size_t differ_fast = disagreement(ours, fast, known);
  std::printf(
      "voxels classified differently from OctoMap discretize: %zu of %zu known (%.3f %%, "
      "target < 0.5 %%)\n",
      differ_fast, known, 100.0 * double(differ_fast) / double(std::max<size_t>(known, 1)));
  const char* names[3] = {"unknown", "free", "occupied"};
  std::printf("  ours \\ OctoMap discretize: %10s %10s %10s\n", names[0], names[1], names[2]);
  for (int a = 0; a < 3; ++a) {
    std::printf("  %-26s %10zu %10zu %10zu\n", names[a], confusion[a][0], confusion[a][1],
                confusion[a][2]);
  }
  if (options.octomap_default) {
    const size_t differ_slow = disagreement(ours, *slow_tree, known);
    std::printf(
        "voxels classified differently from OctoMap default:    %zu of %zu known (%.3f %%)\n",
        differ_slow, known, 100.0 * double(differ_slow) / double(std::max<size_t>(known, 1)));
  }
}

}  // namespace rescue
