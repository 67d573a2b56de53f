// Scenario tests: the real mission code through the real loop on the shipped small arena.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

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
  // Every top-level field is one a scenario's expectation may name.
  const std::vector<std::string>& known = report_fields();
  for (const auto& [key, value] : r.items()) {
    EXPECT_NE(std::find(known.begin(), known.end(), key), known.end()) << key;
  }
}

TEST(Mission, TheReportTimesEveryModuleAndRendersOnlyWhatIsRead) {
  MissionOptions options = small_mission();
  options.max_sim_time_s = 20.0;
  const MissionResult result = run_mission(options);
  const nlohmann::json& r = result.report;
  const nlohmann::json& t = r["timing"];
  for (const char* module : {"setup", "physics", "controller", "render_full", "render_depth",
                             "metric_map", "victim_detector", "victims_in_view", "other"}) {
    ASSERT_TRUE(t.contains(module)) << module << " in " << t.dump(2);
    EXPECT_GT(t[module]["calls"].get<std::int64_t>(), 0) << module;
    EXPECT_GE(t[module]["ms_total"].get<double>(), 0.0) << module;
  }
  // Physics at 240 Hz and the controller at 30 Hz over the 20 s (one tick either way).
  EXPECT_NEAR(t["physics"]["calls"].get<double>(), 240 * 20, 1);
  EXPECT_NEAR(t["controller"]["calls"].get<double>(), 30 * 20, 1);
  // The main thread's modules and `other` add up to the wall time (the shares to 1).
  double shares = 0.0;
  for (const auto& [module, entry] : t.items()) {
    if (entry["thread"] == "main") shares += entry["share_of_wall"].get<double>();
  }
  EXPECT_NEAR(shares, 1.0, 1e-6);
  // The camera's 600 frames: every 6th in full (the detector's colour, the truth's labels),
  // the other 3rd ones depth only (the metric map at 10 Hz), the rest not rendered at all.
  const nlohmann::json& f = r["frames_rendered"];
  EXPECT_EQ(r["frames"].get<int>(), 600);
  EXPECT_EQ(f["full"].get<int>(), 100);
  EXPECT_EQ(f["depth_only"].get<int>(), 100);
  EXPECT_EQ(f["skipped"].get<int>(), 400);
  EXPECT_EQ(r["metric_map"]["frames"].get<int>(), 200);
  EXPECT_DOUBLE_EQ(r["rates_hz"]["metric_map"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(r["rates_hz"]["victim_detector"].get<double>(), 5.0);
}

TEST(Mission, TheWallsSeenBeforeHoldAGyroThatDrifts) {
  // A gyro biased by 0.001 rad/s: the odometry's heading drifts 0.06 deg a second, and every
  // wall seen later is mapped turned by that much more.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rescue_wall_match";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ifstream in(test::asset("robots/p3at.yaml"));
  std::stringstream robot;
  robot << in.rdbuf();
  std::string text = robot.str();
  const std::string bias = "gyro_bias: 0.0 ";
  ASSERT_NE(text.find(bias), std::string::npos);
  text.replace(text.find(bias), bias.size(), "gyro_bias: 0.001 ");
  std::ofstream(dir / "p3at_biased.yaml") << text;
  MissionOptions options = small_mission();
  options.robot_path = dir / "p3at_biased.yaml";
  options.navigate = false;
  options.victim_search = false;
  options.steer_by_ground_truth = true;  // the same drive with or without the matcher
  options.height_anchor = false;
  options.wall_match = false;
  const MissionResult plain = run_mission(options);
  options.wall_match = true;
  const MissionResult matched = run_mission(options);
  std::filesystem::remove_all(dir);
  const nlohmann::json& a = plain.report["mapping_odometry"];
  const nlohmann::json& b = matched.report["mapping_odometry"];
  // Measured: 0.46 m and 4.2 deg off at the route's end without the matcher, 0.23 m and
  // 2.5 deg with it (the walls first seen on the way carry the drift of their time).
  EXPECT_LT(b["yaw_error_deg"].get<double>(), 0.75 * a["yaw_error_deg"].get<double>())
      << a.dump(2) << b.dump(2);
  EXPECT_LT(b["position_error_m"].get<double>(), 0.75 * a["position_error_m"].get<double>())
      << a.dump(2) << b.dump(2);
  EXPECT_GT(b["wall_match"]["corrections"].get<int>(), 5) << b.dump(2);
  EXPECT_TRUE(a["wall_match"].is_null());
  // The drift through the drive (a camera frame's worth short of its end at most): the largest
  // at least the end's, the mean under it, a sample every 10 s from the start; the matcher's
  // mean the smaller (measured: 0.13 m without it, 0.07 m with).
  for (const nlohmann::json* m : {&a, &b}) {
    const double end_m = (*m)["position_error_m"].get<double>();
    const double max_m = (*m)["max_position_error_m"].get<double>();
    EXPECT_GE(max_m, end_m - 0.01) << m->dump(2);
    EXPECT_LT((*m)["mean_position_error_m"].get<double>(), max_m) << m->dump(2);
    const nlohmann::json& timeline = (*m)["error_timeline"];
    ASSERT_GE(timeline.size(), 5u) << m->dump(2);
    EXPECT_DOUBLE_EQ(timeline[0][0].get<double>(), 0.0);
    EXPECT_NEAR(timeline[0][1].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(timeline[0][5].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(timeline[1][0].get<double>() - timeline[0][0].get<double>(), 10.0, 0.1);
    for (const nlohmann::json& sample : timeline) {
      ASSERT_EQ(sample.size(), 6u) << sample.dump();
      // The height error, signed, in its place: 0 at the start, then what the ramps' climbs
      // leave without the height anchor (measured: up to 0.053 m at 100 s on this drive).
      EXPECT_LT(std::abs(sample[5].get<double>()), 0.1) << sample.dump();
      EXPECT_NEAR(std::hypot(sample[3].get<double>(), sample[4].get<double>()),
                  sample[1].get<double>(), 1e-9)
          << sample.dump();
    }
  }
  EXPECT_LT(b["mean_position_error_m"].get<double>(), a["mean_position_error_m"].get<double>());
}

TEST(Mission, ReportIsWrittenAtomicallyIntoTheArenaFolder) {
  MissionOptions options = small_mission();
  options.write_files = true;
  options.max_sim_time_s = 3.0;
  options.video = true;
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
  // The report, the metric map's exports and pictures; no temporary file may be left behind.
  EXPECT_EQ(files, (std::set<std::string>{"report.json", "metric_map.grid", "metric_map.bt",
                                          "metric_map_occupied.ply", "metric_map_top.png",
                                          "victims", "pictures", "mission.avi"}));
  // The video: a frame per detector frame (every 6th of the 90 camera frames), renamed from
  // its temporary name once complete.
  EXPECT_EQ(result.report["video"]["frames"].get<int>(), 15);
  EXPECT_GT(std::filesystem::file_size(options.out_dir / "small_6x4" / "mission.avi"), 100000u);
  // The route was not completed: the map's picture at its end only.
  EXPECT_GT(std::filesystem::file_size(options.out_dir / "small_6x4" / "pictures" /
                                       "metric_map_3d_100.png"),
            10000u);
  std::filesystem::remove_all(options.out_dir);
}

TEST(Mission, TheReportRecordsTheOptionsItRanWith) {
  MissionOptions options = small_mission();
  options.max_sim_time_s = 1.0;
  options.navigate = false;
  options.plane_floor = false;
  options.wall_match = false;
  options.topology.traversability.level_ramps_are_floor = false;
  options.exploration.frontiers.path_cost_power = 2.0;
  options.depth_noise = false;
  options.topology.graph.detour_ratio = std::numeric_limits<double>::infinity();
  const nlohmann::json o = run_mission(options).report["options"];
  EXPECT_EQ(o["plane-floor"], false) << o.dump(2);
  EXPECT_EQ(o["wall-match"], false);
  EXPECT_EQ(o["height-anchor"], true);  // the defaults
  EXPECT_EQ(o["look-at-start"], true);
  EXPECT_EQ(o["goals-by-view"], true);
  EXPECT_DOUBLE_EQ(o["turn-cost"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(o["ramp-cost"].get<double>(), 0.2 / 0.12);
  EXPECT_DOUBLE_EQ(o["unknown-gain"].get<double>(), 0.1);
  EXPECT_EQ(o["look-round"], false);
  EXPECT_EQ(o["tour"], false);
  EXPECT_EQ(o["frontier-gain-cap"], 40);
  EXPECT_DOUBLE_EQ(o["look-faced"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(o["look-hold"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(o["explore-turn-rate"].get<double>(), 1.2);
  EXPECT_DOUBLE_EQ(o["turn-in-place-above"].get<double>(), 0.0);
  EXPECT_EQ(o["level-ramp-goals"], false);
  EXPECT_EQ(o["uphill-goals"], false);
  EXPECT_DOUBLE_EQ(o["pass-progress"].get<double>(), 2.0);
  EXPECT_EQ(o["class-fill-passes"], 2);
  EXPECT_EQ(o["final-class-fill-passes"], 8);
  EXPECT_EQ(o["final-min-cluster"], 4);
  EXPECT_EQ(o["level-ramps-are-floor"], false);
  EXPECT_EQ(o["hit-heights"], true);
  EXPECT_EQ(o["anchor-level-only"], true);
  EXPECT_DOUBLE_EQ(o["frontier-path-power"].get<double>(), 2.0);
  EXPECT_EQ(o["no-depth-noise"], true);
  EXPECT_EQ(o["no-semantic"], true);  // small_mission() leaves the semantic map out
  EXPECT_EQ(o["no-navigate"], true);
  EXPECT_EQ(o["explore"], false);  // the arena has a route
  EXPECT_EQ(o["seg-model"], "shipped");
  EXPECT_EQ(o["det-threshold"], "operating");
  EXPECT_EQ(o["detour-ratio"], "inf");  // as --detour-ratio takes it (JSON has no infinity)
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
