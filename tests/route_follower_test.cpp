#include <gtest/gtest.h>

#include "robot/route_follower.hpp"
#include "test_scenes.hpp"

namespace rescue {
namespace {

TEST(RouteFollower, TurnsTheShortWayWithARateThatFallsAsTheErrorCloses) {
  const ControllerParams c = test::p3at_params().controller;
  // 270 deg to the left is 90 deg to the right: turn right (negative yaw rate).
  EXPECT_LT(RouteFollower::turn_rate(c, deg_to_rad(270.0)), 0.0);
  EXPECT_GT(RouteFollower::turn_rate(c, deg_to_rad(-270.0)), 0.0);
  const double big = RouteFollower::turn_rate(c, deg_to_rad(60.0));
  const double medium = RouteFollower::turn_rate(c, deg_to_rad(20.0));
  const double small = RouteFollower::turn_rate(c, deg_to_rad(8.0));
  EXPECT_GE(big, medium);
  EXPECT_GT(medium, small);
  EXPECT_LE(big, c.max_turn_rate_radps);
  EXPECT_GE(small, c.min_turn_rate_radps);
}

TEST(RouteFollower, DrivesForwardWhenAlignedAndTurnsInPlaceWhenNot) {
  const ControllerParams c = test::p3at_params().controller;
  RouteFollower follower(c, {{2.0, 0.0}, {2.0, 2.0}});
  const Twist ahead = follower.update(Pose2{0, 0, 0});
  EXPECT_DOUBLE_EQ(ahead.v_mps, c.speed_mps);
  EXPECT_NEAR(ahead.omega_radps, 0.0, 1e-12);
  const Twist behind = follower.update(Pose2{0, 0, kPi});
  EXPECT_DOUBLE_EQ(behind.v_mps, 0.0);
  EXPECT_NE(behind.omega_radps, 0.0);
  // Within the tolerance of the first waypoint the follower moves on to the second.
  follower.update(Pose2{2.0 - 0.5 * c.waypoint_tolerance_m, 0, 0});
  EXPECT_EQ(follower.waypoints_reached(), 1u);
  follower.update(Pose2{2.0, 2.0, 0});
  EXPECT_TRUE(follower.done());
  const Twist stop = follower.update(Pose2{2.0, 2.0, 0});
  EXPECT_EQ(stop.v_mps, 0.0);
  EXPECT_EQ(stop.omega_radps, 0.0);
}

}  // namespace
}  // namespace rescue
