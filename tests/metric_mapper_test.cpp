// The mission's metric map against the arena's ground truth, and its exports.

#include <gtest/gtest.h>

#include "app/mission.hpp"
#include "app/octomap_export.hpp"
#include "test_scenes.hpp"

namespace rescue {
namespace {

MissionOptions small_mapping_mission(bool noise) {
  MissionOptions options;
  options.arena_path = test::asset("arenas/small_6x4.yaml");
  options.robot_path = test::asset("robots/p3at.yaml");
  options.write_files = false;
  options.semantic_map = false;  // the semantic map has its own tests (semantic_map_test)
  options.depth_noise = noise;
  // The true camera pose isolates the mapper from the odometry's drift (about 0.3 m by the
  // route's end, mostly wheel slip where the ramps begin); the default mission maps from
  // odometry and reports the figures it gets.
  options.map_by_ground_truth = true;
  return options;
}

TEST(MetricMap, SmallArenaRouteWithoutNoiseMeetsTheTargets) {
  MissionOptions options = small_mapping_mission(false);
  // With exact depth, a voxel the map calls occupied is cleared only by a ray through its core
  // (the default, made for noisy depth, clears it like any other: 5 mixed voxels of ~4400 end
  // free, README "Metric map").
  options.map.insert.occupied_clear_radius_voxels = 0.2;
  const MissionResult result = run_mission(options);
  ASSERT_EQ(result.stop_reason, StopReason::route_completed);
  const nlohmann::json& m = result.report["metric_map"];
  EXPECT_GE(m["occupied_precision"].get<double>(), 0.95);  // issue 3's target
  EXPECT_GE(m["occupied_recall"].get<double>(), 0.90);     // issue 3's target
  EXPECT_EQ(m["occupied_called_free"].get<size_t>(), 0u);  // issue 3's target
  EXPECT_GT(m["surface_coverage"].get<double>(), 0.4);
  // Every 3rd camera frame (10 Hz; no navigation phase without the semantic map).
  EXPECT_EQ(m["frames"].get<int>(), (result.report["frames"].get<int>() + 2) / 3);
  const auto& skipped = m["skipped_points"];
  EXPECT_GT(skipped["invalid_depth"].get<size_t>(), 0u);  // nearer than 0.8 m or beyond 3.5 m
}

TEST(MetricMap, SmallArenaRouteWithNoiseStaysAboveItsFloor) {
  const MissionResult result = run_mission(small_mapping_mission(true));
  const nlohmann::json& m = result.report["metric_map"];
  EXPECT_GE(m["occupied_precision"].get<double>(), 0.90);  // issue 3: above 0.90 with noise
  EXPECT_GE(m["occupied_recall"].get<double>(), 0.85);     // issue 3: above 0.85 with noise
}

TEST(MetricMap, ExportsAreWrittenAndTheBtFileLoadsBackInOctoMap) {
  MissionOptions options = small_mapping_mission(false);
  options.write_files = true;
  options.max_sim_time_s = 10.0;
  options.out_dir = std::filesystem::temp_directory_path() / "rescue_metric_map_test";
  std::filesystem::remove_all(options.out_dir);
  const MissionResult result = run_mission(options);
  const auto dir = options.out_dir / "small_6x4";
  for (const char* name : {"metric_map.grid", "metric_map.bt", "metric_map_occupied.ply",
                           "metric_map_top.png", "report.json"}) {
    EXPECT_GT(std::filesystem::file_size(dir / name), 0u) << name;
  }
  const OccupancyGrid grid = OccupancyGrid::load(dir / "metric_map.grid");
  EXPECT_EQ(grid.counts().occupied, result.report["metric_map"]["voxels"]["occupied"]);
  std::vector<Eigen::Vector3i> occupied, free;
  const Eigen::Vector3i dims = grid.spec().dims;
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        const VoxelState s = grid.state(Eigen::Vector3i(x, y, z));
        if (s == VoxelState::occupied) occupied.emplace_back(x, y, z);
        if (s == VoxelState::free) free.emplace_back(x, y, z);
      }
  ASSERT_GT(occupied.size(), 100u);
  EXPECT_EQ(count_occupied_in_bt(dir / "metric_map.bt", grid, occupied), occupied.size());
  EXPECT_EQ(count_occupied_in_bt(dir / "metric_map.bt", grid, free), 0u);
  std::filesystem::remove_all(options.out_dir);
}

}  // namespace
}  // namespace rescue
