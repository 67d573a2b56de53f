#pragma once
// Scenes shared by the tests: shipped asset paths and small arenas written inline.

#include <filesystem>
#include <string>

#include "robot/robot_params.hpp"
#include "world/arena.hpp"

namespace rescue::test {

std::filesystem::path asset(const std::string& relative);
// `text` with the first `from` replaced by `to`; a test failure if `from` is not in it.
std::string replaced(const std::string& text, const std::string& from, const std::string& to);
RobotParams p3at_params();
// A 20 x 20 m empty floor without perimeter walls, robot at (10, 10) facing +x.
Arena flat_arena();
// A 15.8 deg ramp (0.339 m over 1.2 m) at x 2.4-3.6 rising towards +x onto a platform at
// x 3.6-6.0; robot at (1.0, 2.0) facing +x.
Arena ramp_arena();
// A wall across the arena at x = `wall_x_m` (the face towards the robot at wall_x - 0.05),
// robot at (1, 5) facing +x; floor 20 x 10 m.
Arena wall_arena(double wall_x_m);

}  // namespace rescue::test
