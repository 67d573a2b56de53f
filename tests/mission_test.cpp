// Scenario tests: the real mission code through the real loop on the shipped small arena.

#include <set>

#include <gtest/gtest.h>

#include "app/mission.hpp"
#include "test_scenes.hpp"
#include "world/arena_file.hpp"

namespace rescue {
namespace {

MissionOptions small_mission() {
  MissionOptions options;
  options.arena_path = test::asset("arenas/small_6x4.yaml");
  options.robot_path = test::asset("robots/p3at.yaml");
  options.write_files = false;
  options.semantic_map = false;  // the semantic map has its own tests (semantic_map_test)
  return options;
}

TEST(Mission, SmallArenaCompletesItsRoute) {
  const MissionResult result = run_mission(small_mission());
  EXPECT_EQ(result.stop_reason, StopReason::route_completed) << result.report.dump(2);
  const nlohmann::json& r = result.report;
  EXPECT_TRUE(r["route_completed"].get<bool>());
  EXPECT_EQ(r["waypoints_reached"], r["waypoints"]);
  // The route is ~13 m of straight lines; the drive is that plus turning on the spot.
  EXPECT_GT(r["distance_m"].get<double>(), 12.0);
  EXPECT_LT(r["distance_m"].get<double>(), 18.0);
  // The camera ran at 30 Hz throughout.
  EXPECT_NEAR(r["frames"].get<double>(), 30.0 * r["sim_time_s"].get<double>(), 1.0);
  // Steering by gyro odometry ends near where the odometry thinks it is.
  EXPECT_LT(r["odometry"]["position_error_m"].get<double>(), 0.35);
  // The route shows the camera every victim (from the label image: what a detector could see).
  EXPECT_EQ(r["victims_in_view"]["seen"], r["victims_in_view"]["total"]);
  // The shipped detector finds and places them (issue 6's targets: every victim, within 0.3 m,
  // at most one false victim).
  const nlohmann::json& v = r["victims"];
  EXPECT_EQ(v["found"], v["true_count"]) << v.dump(2);
  EXPECT_LE(v["false_victims"].get<int>(), 1) << v.dump(2);
  EXPECT_LE(v["max_error_m"].get<double>(), 0.3) << v.dump(2);
  for (const char* key : {"arena", "seed", "sim_time_s", "wall_time_s", "real_time_factor",
                          "frames", "distance_m", "route_completed", "final_pose"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
}

TEST(Mission, ReportIsWrittenAtomicallyIntoTheArenaFolder) {
  MissionOptions options = small_mission();
  options.write_files = true;
  options.max_sim_time_s = 3.0;
  options.out_dir = std::filesystem::temp_directory_path() / "rescue_mission_test";
  std::filesystem::remove_all(options.out_dir);
  const MissionResult result = run_mission(options);
  EXPECT_EQ(result.stop_reason, StopReason::timed_out);
  EXPECT_EQ(result.report_path, options.out_dir / "small_6x4" / "report.json");
  ASSERT_TRUE(std::filesystem::exists(result.report_path));
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(options.out_dir / "small_6x4")) {
    files.insert(entry.path().filename().string());
  }
  // The report and the metric map's exports; no temporary file may be left behind.
  EXPECT_EQ(files,
            (std::set<std::string>{"report.json", "metric_map.grid", "metric_map.bt",
                                   "metric_map_occupied.ply", "metric_map_top.png", "victims"}));
  std::filesystem::remove_all(options.out_dir);
}

TEST(Mission, ARobotThatLeavesTheArenaStopsAndSaysSo) {
  SimulationOptions options;
  options.camera_enabled = false;
  Simulation sim(test::flat_arena(), test::p3at_params(), options);  // no perimeter walls
  sim.set_command_override(Twist{0.5, 0.0});
  // 10 m to the edge at 0.5 m/s: 20 s, then it drives off the floor.
  EXPECT_EQ(sim.run(60.0), StopReason::left_arena);
  EXPECT_LT(sim.loop().sim_time_s(), 30.0);
}

TEST(Mission, ARobotThatTipsOverStopsAndSaysSo) {
  // A 40 deg ramp (1.0 m over 1.2 m): well past the P3-AT's ~19 deg climb limit.
  const Arena steep = parse_arena(
      "format: rescue-arena/1\nname: steep\nsize: [8, 4]\nperimeter: false\nelements:\n"
      "  - inclined_ramp: {at: [3.0, 2.0], size: [1.2, 2.4], rise: 1.0, heading: 0}\n"
      "  - flat_ramp: {at: [4.2, 2.0], size: [1.2, 2.4], height: 1.0}\n"
      "robot: {at: [1.0, 2.0], heading: 0}\ngoal: [7, 2]\n",
      "steep");
  SimulationOptions options;
  options.camera_enabled = false;
  Simulation sim(steep, test::p3at_params(), options);
  sim.set_command_override(Twist{0.3, 0.0});
  EXPECT_EQ(sim.run(60.0), StopReason::tipped_over);
  EXPECT_TRUE(sim.robot().tipped_over());
}

TEST(Mission, AnArenaWithoutARouteStopsAtOnce) {
  SimulationOptions options;
  options.camera_enabled = false;
  Simulation sim(test::flat_arena(), test::p3at_params(), options);
  EXPECT_EQ(sim.run(10.0), StopReason::no_route);
  EXPECT_EQ(sim.loop().tick(), 0);
}

TEST(Determinism, SameArenaAndSeedGiveTheSamePoseHash) {
  // Noisy odometry steers the robot, so the seed reaches the poses.
  RobotParams robot = test::p3at_params();
  robot.odometry.gyro_noise_radps = 0.02;
  robot.odometry.linear_noise = 0.05;
  const Arena arena = load_arena_file(test::asset("arenas/small_6x4.yaml"));
  auto hash_of = [&](std::uint64_t seed) {
    SimulationOptions options;
    options.seed = seed;
    Simulation sim(arena, robot, options);
    sim.run(20.0);
    return sim.pose_hash();
  };
  const std::uint64_t first = hash_of(5);
  EXPECT_EQ(first, hash_of(5));
  EXPECT_NE(first, hash_of(6)) << "the seed must reach the run";
}

}  // namespace
}  // namespace rescue
