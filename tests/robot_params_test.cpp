#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/yaml_fields.hpp"
#include "test_scenes.hpp"

namespace rescue {
namespace {

std::string shipped_text() {
  std::ifstream in(test::asset("robots/p3at.yaml"));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_of(const std::string& text) {
  try {
    parse_robot_params(text, "robot.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RobotParams, ShippedP3atMatchesTheFieldNotes) {
  const RobotParams p = test::p3at_params();
  EXPECT_EQ(p.tick_hz, 240);
  EXPECT_EQ(p.solver_iterations, 30);
  EXPECT_DOUBLE_EQ(p.wheels.track_m, 0.40);
  EXPECT_NEAR(2.0 * p.wheels.radius_m, 0.215, 0.01);
  EXPECT_DOUBLE_EQ(p.controller.speed_mps, 0.2);
  EXPECT_EQ(p.camera.width, 640);
  EXPECT_EQ(p.camera.height, 480);
  EXPECT_DOUBLE_EQ(p.camera.hfov_deg, 58.0);
  EXPECT_DOUBLE_EQ(p.camera.vfov_deg, 45.0);
  EXPECT_DOUBLE_EQ(p.camera.min_range_m, 0.8);
  EXPECT_DOUBLE_EQ(p.camera.max_range_m, 3.5);
  EXPECT_EQ(p.camera.rate_hz, 30);
}

TEST(RobotParams, BadValuesNameTheLineAndField) {
  const std::string text = shipped_text();
  EXPECT_NE(error_of(test::replaced(text, "rate_hz: 30\n  width", "rate_hz: 25\n  width"))
                .find("camera.rate_hz: expected a rate that divides the physics tick rate of 240"),
            std::string::npos);
  EXPECT_NE(error_of(test::replaced(text, "radius: 0.11", "radius: -0.11"))
                .find("wheels.radius: expected a positive number"),
            std::string::npos);
  EXPECT_NE(error_of(test::replaced(text, "max_range: 3.5", "max_range: 0.5"))
                .find("camera.max_range: expected max_range above min_range"),
            std::string::npos);
  EXPECT_NE(error_of(test::replaced(text, "yaw_source: gyro", "yaw_source: compass"))
                .find("odometry.yaw_source: expected gyro or wheels"),
            std::string::npos);
  EXPECT_NE(error_of(text + "extra: 1\n").find("extra: unknown field"), std::string::npos);
  // The line of the offending field is named.
  const std::string error = error_of(test::replaced(text, "mass: 12.0", "mass: heavy"));
  const size_t line =
      std::count(text.begin(), text.begin() + long(text.find("mass: 12.0")), '\n') + 1;
  EXPECT_NE(error.find("robot.yaml:" + std::to_string(line) + ": chassis.mass"), std::string::npos)
      << error;
}

}  // namespace
}  // namespace rescue
