// Scenario files: the shipped ones load, bad ones are refused with the file, line and field,
// and expectations are checked against a report without ever passing silently. (The shipped
// small scenarios are run end to end by the `scenarios_small` test.)

#include <fstream>

#include <gtest/gtest.h>

#include "app/scenario.hpp"
#include "engine/yaml_fields.hpp"
#include "test_scenes.hpp"

namespace rescue {
namespace {

class ScenarioFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rescue_scenario_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Writes a scenario over the shipped small arena: `body` follows the arena line.
  std::filesystem::path write(const std::string& body) {
    const auto path = dir_ / "s.yaml";
    std::ofstream(path) << "format: rescue-scenario/1\n"
                        << "arena: " << test::asset("arenas/small_6x4.yaml").string() << "\n"
                        << body;
    return path;
  }

  // The error load_scenario throws for `body` (empty if it loads).
  std::string error_of(const std::string& body) {
    try {
      load_scenario(write(body));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  std::filesystem::path dir_;
};

TEST_F(ScenarioFiles, EveryShippedScenarioLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::asset("scenarios"))) {
    if (entry.path().extension() != ".yaml") continue;
    const Scenario s = load_scenario(entry.path());
    EXPECT_FALSE(s.expectations.empty()) << entry.path();
    EXPECT_TRUE(s.mission.arena.has_value());
    ++count;
  }
  EXPECT_GE(count, 4);  // both arenas, noisy sensing, a generated arena
}

TEST_F(ScenarioFiles, OverridesReachTheMission) {
  const Scenario s = load_scenario(write(R"(name: quick
seed: 9
plane_floor: false
route: [[0.6, 1.8], [1.5, 1.2]]
goal: [1.0, 1.0]
sensing:
  depth_noise_scale: 2.0
  odometry: {gyro_bias: 0.001}
rates: {metric_map: 15, victim_detector: 10, semantic_points: 30, segmentation_passes: 1}
modules: {navigate: false}
navigation: {ramp_passages: false}
localization: {wall_match: false, anchor_level_only: false}
exploration: {level_ramps_are_floor: false, look_at_start: false, frontier_path_power: 2,
              narrow_to_finish: true, fitted_ramp_slopes: false, hit_heights: false,
              goal_ramp_clearance_m: 0.3,
              goals_by_view: false, turn_cost_m: 0.4, ramp_cost: 1.25, unknown_gain: 0.3,
              look_round: true, tour: true, frontier_gain_cap: 60, near_gain_cap: 150, look_faced_deg: 15,
              look_hold_s: 0.5, turn_in_place_above_deg: 40, turn_rate: 1.6,
              level_ramp_goals: true, uphill_goals: true, pass_progress_m2: 3,
              class_fill_passes: 5, final_class_fill_passes: 12,
              final_min_cluster: 5}
expect:
  - route_completed == true
)"));
  EXPECT_EQ(s.name, "quick");
  EXPECT_EQ(s.mission.seed, 9u);
  EXPECT_FALSE(s.mission.plane_floor);
  ASSERT_EQ(s.mission.arena->route_m.size(), 2u);
  EXPECT_EQ(s.mission.arena->goal_m, Eigen::Vector2d(1.0, 1.0));
  const RobotParams shipped = load_robot_params(test::asset("robots/p3at.yaml"));
  EXPECT_DOUBLE_EQ(s.mission.robot->camera.noise.a_m, 2.0 * shipped.camera.noise.a_m);
  EXPECT_DOUBLE_EQ(s.mission.robot->camera.noise.b_per_m, 2.0 * shipped.camera.noise.b_per_m);
  EXPECT_DOUBLE_EQ(s.mission.robot->odometry.gyro_bias_radps, 0.001);
  EXPECT_EQ(s.mission.map.every_n_frames, 2);  // 15 Hz of the 30 Hz camera
  EXPECT_EQ(s.mission.victims.every_n_frames, 3);
  EXPECT_EQ(s.mission.semantic.every_n_frames, 1);
  EXPECT_DOUBLE_EQ(s.mission.semantic.segment_every_s, 1.0);
  EXPECT_FALSE(s.mission.navigate);
  EXPECT_FALSE(s.mission.navigation.ramp_passages);
  EXPECT_TRUE(s.mission.victim_search);
  EXPECT_FALSE(s.mission.wall_match);
  EXPECT_TRUE(s.mission.height_anchor);  // the default
  EXPECT_FALSE(s.mission.anchor.level_only);
  EXPECT_TRUE(s.mission.explore);
  EXPECT_FALSE(s.mission.topology.traversability.level_ramps_are_floor);
  EXPECT_FALSE(s.mission.topology.traversability.fitted_ramp_slopes);
  EXPECT_FALSE(s.mission.topology.traversability.hit_height_surfaces);
  EXPECT_DOUBLE_EQ(s.mission.exploration.frontiers.goal_ramp_clearance_m, 0.3);
  EXPECT_FALSE(s.mission.exploration.frontiers.assumed_is_frontier);
  EXPECT_FALSE(s.mission.exploration.frontiers.goals_by_view);
  EXPECT_DOUBLE_EQ(s.mission.exploration.frontiers.turn_cost_m_per_rad, 0.4);
  EXPECT_DOUBLE_EQ(s.mission.exploration.ramp_cost_factor, 1.25);
  EXPECT_DOUBLE_EQ(s.mission.exploration.frontiers.unknown_gain, 0.3);
  EXPECT_TRUE(s.mission.exploration.look_round);
  EXPECT_TRUE(s.mission.exploration.frontiers.tour);
  EXPECT_EQ(s.mission.exploration.frontiers.gain_cap_cells, 60);
  EXPECT_EQ(s.mission.exploration.frontiers.near_gain_cap_cells, 150);
  EXPECT_DOUBLE_EQ(s.mission.exploration.look_faced_deg, 15.0);
  EXPECT_DOUBLE_EQ(s.mission.exploration.look_hold_s, 0.5);
  EXPECT_DOUBLE_EQ(s.mission.exploration.turn_in_place_above_deg, 40.0);
  EXPECT_DOUBLE_EQ(s.mission.exploration.turn_rate_radps, 1.6);
  EXPECT_TRUE(s.mission.exploration.frontiers.level_ramp_goals);
  EXPECT_TRUE(s.mission.exploration.frontiers.uphill_goals);
  EXPECT_DOUBLE_EQ(s.mission.exploration.pass_progress_m2, 3.0);
  EXPECT_EQ(s.mission.exploration.class_fill_passes, 5);
  EXPECT_EQ(s.mission.exploration.final_class_fill_passes, 12);
  EXPECT_EQ(s.mission.exploration.final_min_cluster_cells, 5);
  EXPECT_DOUBLE_EQ(s.mission.exploration.frontiers.path_cost_power, 2.0);
  EXPECT_TRUE(s.mission.exploration.narrow_to_finish);
  EXPECT_FALSE(s.mission.exploration.second_looks);
}

TEST_F(ScenarioFiles, BadFilesAreRefusedWithTheLineAndField) {
  // Each: the body, then what the message must contain.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"expect: [route_completed == true]\nspeed: 3\n", "s.yaml:4: speed: unknown field"},
      {"expect:\n  - victims.fonud >= 3 and more\n", "s.yaml:4: expect[0]:"},
      {"expect:\n  - victim.found >= 3\n", "'victim' is not a field of the report"},
      {"expect:\n  - navigation.goal_reached >= true\n", "'>=' compares numbers"},
      {"expect:\n  - victims.found\n", "expected '<report field> <op> <value>'"},
      {"rates: {metric_map: 7}\nexpect: [route_completed == true]\n",
       "rates.metric_map: expected a rate that divides the camera's 30 Hz"},
      {"route: [[0.6, 1.8], [9.0, 1.0]]\nexpect: [route_completed == true]\n",
       "s.yaml:3: route[1]: expected a point on the arena's floor"},
      {"goal: [1.0]\nexpect: [route_completed == true]\n", "goal: expected a list of 2 numbers"},
      {"sensing: {odometry: {gyro_drift: 1}}\nexpect: [route_completed == true]\n",
       "sensing.odometry.gyro_drift: unknown field"},
      {"generated_arena: {seed: 3}\nexpect: [route_completed == true]\n",
       "expected exactly one of 'arena'"},
      {"localization: {wall_matcher: true}\nexpect: [route_completed == true]\n",
       "localization.wall_matcher: unknown field"},
      {"localization: {height_anchor: 2}\nexpect: [route_completed == true]\n",
       "localization.height_anchor:"},
      {"navigation: {ramp_passage: false}\nexpect: [route_completed == true]\n",
       "navigation.ramp_passage: unknown field"},
      {"exploration: {frontier_path_power: 5}\nexpect: [route_completed == true]\n",
       "exploration.frontier_path_power: expected a number from 1 to 4"},
      {"exploration: {near_gain_cap: 2.5}\nexpect: [route_completed == true]\n",
       "exploration.near_gain_cap: expected a whole number of cells"},
      {"exploration: {class_fill_passes: 2.5}\nexpect: [route_completed == true]\n",
       "exploration.class_fill_passes: expected a whole number from 0 to 100"},
      {"exploration: {final_class_fill_passes: -1}\nexpect: [route_completed == true]\n",
       "exploration.final_class_fill_passes: expected a whole number from 0 to 100"},
      {"exploration: {final_min_cluster: 0}\nexpect: [route_completed == true]\n",
       "exploration.final_min_cluster: expected a whole number > 0, got '0'"},

      {"exploration: {ramp_cost: 0.5}\nexpect: [route_completed == true]\n",
       "exploration.ramp_cost: expected a number from 1 to 100"},
      {"exploration: {look_faced_deg: 40}\nexpect: [route_completed == true]\n",
       "exploration.look_faced_deg: expected degrees from 0.5 to 29"},
      {"exploration: {turn_in_place_above_deg: -5}\nexpect: [route_completed == true]\n",
       "exploration.turn_in_place_above_deg: expected degrees from 0 to 90"},
      {"exploration: {turn_rate: 9}\nexpect: [route_completed == true]\n",
       "exploration.turn_rate: expected rad/s from 0 to 5 (0: the robot's controller)"},
      {"exploration: {look_at_start: yes please}\nexpect: [route_completed == true]\n",
       "exploration.look_at_start:"},
      {"seed: 1\n", "missing required field 'expect'"},
      {"expect: []\n", "expect: expected a list of expectations"},
  };
  for (const auto& [body, expected] : cases) {
    const std::string error = error_of(body);
    EXPECT_NE(error.find(expected), std::string::npos)
        << "body:\n"
        << body << "error: " << error << "\nexpected: " << expected;
  }
}

TEST_F(ScenarioFiles, AMissingArenaFileIsNamed) {
  const auto path = dir_ / "s.yaml";
  std::ofstream(path) << "format: rescue-scenario/1\narena: nowhere.yaml\nexpect: [seed == 1]\n";
  try {
    load_scenario(path);
    FAIL() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere.yaml"), std::string::npos) << e.what();
  }
}

TEST(Expectations, AreMetFallShortOrCannotBeChecked) {
  const nlohmann::json report = {
      {"route_completed", true},
      {"stop_reason", "route_completed"},
      {"victims", {{"found", 3}, {"max_error_m", 0.25}, {"list", {{{"frames", 7}}}}}}};
  auto expectation = [](std::string field, std::string op, nlohmann::json value) {
    Expectation e;
    e.field = std::move(field);
    e.op = std::move(op);
    e.value = std::move(value);
    e.text = e.field + " " + e.op + " " + e.value.dump();
    return e;
  };
  const std::vector<Expectation> expectations = {
      expectation("victims.found", ">=", 3),                // met
      expectation("victims.found", ">", 3),                 // short
      expectation("victims.max_error_m", "<=", 0.3),        // met
      expectation("route_completed", "==", true),           // met
      expectation("route_completed", "!=", true),           // short
      expectation("stop_reason", "==", "route_completed"),  // met (a text)
      expectation("victims.list.0.frames", "==", 7),        // met (a list element)
      expectation("victims.list.1.frames", "==", 7),        // no element 1
      expectation("victims.fonud", ">=", 3),                // no such field
      expectation("route_completed", ">=", 1),              // not a number
      expectation("stop_reason", "==", true),               // not comparable
  };
  const std::vector<ExpectationOutcome> o = check_expectations(expectations, report);
  ASSERT_EQ(o.size(), expectations.size());
  const std::vector<bool> met = {true, false, true,  true,  false, true,
                                 true, false, false, false, false};
  const std::vector<bool> problem = {false, false, false, false, false, false,
                                     false, true,  true,  true,  true};
  for (size_t i = 0; i < o.size(); ++i) {
    EXPECT_EQ(o[i].met, met[i]) << expectations[i].text;
    EXPECT_EQ(!o[i].problem.empty(), problem[i]) << expectations[i].text << ": " << o[i].problem;
  }
  // The missing field's message names where the path ended and what is there.
  EXPECT_NE(o[8].problem.find("under victims (which has: found, list, max_error_m)"),
            std::string::npos)
      << o[8].problem;
  EXPECT_EQ(o[1].actual, 3);
}

}  // namespace
}  // namespace rescue
