#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "engine/fixed_rate_loop.hpp"

namespace rescue {
namespace {

TEST(FixedRateLoop, RunsEachTaskAtItsRateInOrder) {
  FixedRateLoop loop(240);
  std::vector<std::pair<char, std::int64_t>> calls;
  loop.add_task_hz("camera", 30, [&](std::int64_t t) { calls.push_back({'c', t}); });
  loop.add_task("physics", 1, [&](std::int64_t t) { calls.push_back({'p', t}); });
  for (int i = 0; i < 240; ++i) loop.step();
  int camera = 0, physics = 0;
  for (const auto& [who, tick] : calls) {
    if (who == 'c') {
      EXPECT_EQ(tick % 8, 0);
      ++camera;
    } else {
      ++physics;
    }
  }
  EXPECT_EQ(camera, 30);
  EXPECT_EQ(physics, 240);
  // Within tick 0 the camera (added first) runs before physics.
  EXPECT_EQ(calls[0].first, 'c');
  EXPECT_EQ(calls[1].first, 'p');
  EXPECT_DOUBLE_EQ(loop.sim_time_s(), 1.0);
}

TEST(FixedRateLoop, RejectsRatesThatDoNotDivideTheTickRate) {
  FixedRateLoop loop(240);
  EXPECT_THROW(loop.add_task_hz("camera", 25, [](std::int64_t) {}), std::invalid_argument);
  EXPECT_THROW(loop.add_task_hz("camera", 480, [](std::int64_t) {}), std::invalid_argument);
  EXPECT_THROW(loop.add_task("x", 0, [](std::int64_t) {}), std::invalid_argument);
  EXPECT_THROW(FixedRateLoop(0), std::invalid_argument);
}

TEST(FixedRateLoop, RunStopsOnThePredicateOrTheTickLimit) {
  FixedRateLoop loop(100);
  int count = 0;
  loop.add_task("count", 1, [&](std::int64_t) { ++count; });
  EXPECT_EQ(loop.run([&] { return count >= 10; }, 1000), 10);
  EXPECT_EQ(loop.run([] { return false; }, 5), 5);
  EXPECT_EQ(loop.tick(), 15);
}

}  // namespace
}  // namespace rescue
