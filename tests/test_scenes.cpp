#include "test_scenes.hpp"

#include <gtest/gtest.h>

#include "world/arena_file.hpp"

namespace rescue::test {

std::filesystem::path asset(const std::string& relative) {
  return std::filesystem::path(RESCUE_TEST_ASSETS) / relative;
}

std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  std::string result = text;
  const size_t at = result.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the text";
  if (at != std::string::npos) result.replace(at, from.size(), to);
  return result;
}

RobotParams p3at_params() {
  return load_robot_params(asset("robots/p3at.yaml"));
}

Arena flat_arena() {
  return parse_arena(
      "format: rescue-arena/1\nname: flat\nsize: [20, 20]\nperimeter: false\n"
      "robot: {at: [10, 10], heading: 0}\ngoal: [1, 1]\n",
      "flat");
}

Arena ramp_arena() {
  return parse_arena(
      "format: rescue-arena/1\nname: ramp\nsize: [8, 4]\nperimeter: false\n"
      "elements:\n"
      "  - inclined_ramp: {at: [3.0, 2.0], size: [1.2, 2.4], rise: 0.339, heading: 0}\n"
      "  - flat_ramp: {at: [4.8, 2.0], size: [2.4, 2.4], height: 0.339}\n"
      "robot: {at: [1.0, 2.0], heading: 0}\ngoal: [7, 2]\n",
      "ramp");
}

Arena wall_arena(double wall_x_m) {
  const std::string x = std::to_string(wall_x_m);
  return parse_arena(
      "format: rescue-arena/1\nname: wall\nsize: [20, 10]\nperimeter: false\n"
      "elements:\n  - wall: {from: [" +
          x + ", 0.5], to: [" + x +
          ", 9.5], height: 2.0}\n"
          "robot: {at: [1, 5], heading: 0}\ngoal: [1, 1]\n",
      "wall");
}

}  // namespace rescue::test
