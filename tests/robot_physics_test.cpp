// The P3-AT in Bullet: speed tracking, ramp climbing and holding, closed-loop turning.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "app/simulation.hpp"
#include "test_scenes.hpp"
#include "world/arena_file.hpp"

namespace rescue {
namespace {

SimulationOptions physics_only() {
  SimulationOptions options;
  options.camera_enabled = false;
  return options;
}

void run_for(Simulation& sim, double seconds) {
  const int ticks = int(std::lround(seconds * sim.loop().tick_hz()));
  for (int i = 0; i < ticks; ++i) sim.step();
}

TEST(RobotPhysics, HoldsCommandedSpeedOnTheFlat) {
  Simulation sim(test::flat_arena(), test::p3at_params(), physics_only());
  sim.set_command_override(Twist{0.2, 0.0});
  run_for(sim, 2.0);  // accelerate
  const Eigen::Vector3d start = sim.robot().T_world_body().translation();
  run_for(sim, 5.0);
  const double speed = (sim.robot().T_world_body().translation() - start).norm() / 5.0;
  EXPECT_NEAR(speed, 0.2, 0.2 * 0.02);  // the 2 %
}

TEST(RobotPhysics, ClimbsARampAndHoldsStillOnIt) {
  Simulation sim(test::ramp_arena(), test::p3at_params(), physics_only());
  sim.set_command_override(Twist{0.2, 0.0});
  // Drive until the chassis centre is in the middle of the ramp (x = 3.0).
  for (int i = 0; i < 240 * 30 && sim.robot().T_world_body().translation().x() < 3.0; ++i) {
    sim.step();
  }
  const Transform on_slope = sim.robot().T_world_body();
  ASSERT_GE(on_slope.translation().x(), 3.0) << "the robot did not reach the ramp's middle";
  const double pitch_deg = rad_to_deg(std::asin(-on_slope.linear()(2, 0)));
  EXPECT_NEAR(pitch_deg, -15.8, 1.5) << "chassis should lie along the 15.8 deg slope";
  sim.set_command_override(Twist{0.0, 0.0});
  run_for(sim, 0.5);  // let the stop settle
  const Eigen::Vector3d held = sim.robot().T_world_body().translation();
  run_for(sim, 3.0);
  const double creep = (sim.robot().T_world_body().translation() - held).norm();
  EXPECT_LT(creep, 0.02) << "slid " << creep << " m in 3 s";  // the 2 cm

  // And it gets up onto the platform.
  sim.set_command_override(Twist{0.2, 0.0});
  run_for(sim, 6.0);
  const Eigen::Vector3d top = sim.robot().T_world_body().translation();
  EXPECT_GT(top.x(), 4.0);
  // On the platform the chassis centre is at platform height + clearance + half its height.
  EXPECT_NEAR(top.z(), 0.339 + 0.175, 0.02);
}

TEST(RobotPhysics, ClosedLoopTurnReachesCommandedHeading) {
  const RobotParams params = test::p3at_params();
  for (double target_deg : {90.0, -135.0, 180.0}) {
    Simulation sim(test::flat_arena(), params, physics_only());
    const double target = deg_to_rad(target_deg);
    for (int i = 0; i < 240 * 20; ++i) {
      if (i % (240 / params.controller.rate_hz) == 0) {
        const double error = wrap_angle_rad(target - sim.robot().pose2().yaw_rad);
        sim.set_command_override(Twist{0.0, RouteFollower::turn_rate(params.controller, error)});
      }
      sim.step();
    }
    const double error_deg = rad_to_deg(wrap_angle_rad(target - sim.robot().pose2().yaw_rad));
    EXPECT_LT(std::abs(error_deg), 2.0) << "target " << target_deg;  // the 2 deg
  }
}

TEST(RobotPhysics, InPlaceTurnSlipsLikeASkidSteerRobot) {
  // Lateral friction makes a skid-steer robot turn slower than its wheels say; the odometry's
  // effective track encodes that ratio (field notes: 0.6-0.7).
  const RobotParams params = test::p3at_params();
  Simulation sim(test::flat_arena(), params, physics_only());
  sim.set_command_override(Twist{0.0, 0.5});
  run_for(sim, 1.0);
  const double yaw0 = sim.robot().pose2().yaw_rad;
  run_for(sim, 2.0);
  const double rate = wrap_angle_rad(sim.robot().pose2().yaw_rad - yaw0) / 2.0;
  const double ratio = rate / 0.5;
  EXPECT_GT(ratio, 0.55);
  EXPECT_LT(ratio, 0.8);
  EXPECT_NEAR(params.wheels.track_m / params.odometry.effective_track_m, ratio, 0.08)
      << "effective_track in p3at.yaml no longer matches the simulated slip";
}

TEST(RobotPhysics, GyroOdometryTracksAStraightDriveAndATurn) {
  Simulation sim(test::flat_arena(), test::p3at_params(), physics_only());
  sim.set_command_override(Twist{0.2, 0.0});
  run_for(sim, 5.0);
  sim.set_command_override(Twist{0.0, 0.6});
  run_for(sim, 3.0);
  sim.set_command_override(Twist{0.2, 0.0});
  run_for(sim, 5.0);
  const Pose2 truth = sim.robot().pose2(), odom = sim.odometry().pose();
  // Wheel distance overestimates slightly while turning in place (wheels slip); 3 cm over 2 m.
  EXPECT_LT(std::hypot(truth.x_m - odom.x_m, truth.y_m - odom.y_m), 0.03);
  EXPECT_LT(std::abs(rad_to_deg(wrap_angle_rad(truth.yaw_rad - odom.yaw_rad))), 0.5);
}

TEST(RobotPhysics, GyroOdometryKeepsItsHeadingThroughATurnOnARamp) {
  // Turning on a 15.8 deg slope, the chassis turns about its own up axis, off the vertical: the
  // heading (the chassis' x axis in the level plane) turns faster than that axis' rate facing
  // up or down the slope and slower facing across, 1.1 deg apart after an eighth of a turn
  // (0 after a quarter). A heading integrated from a yaw gyro alone keeps that error once the
  // robot leaves the slope (1.4 deg at a roll on the large arena's ridge, kept for 600 s).
  Simulation sim(test::ramp_arena(), test::p3at_params(), physics_only());
  sim.set_command_override(Twist{0.2, 0.0});
  for (int i = 0; i < 240 * 30 && sim.robot().T_world_body().translation().x() < 3.0; ++i) {
    sim.step();
  }
  ASSERT_GE(sim.robot().T_world_body().translation().x(), 3.0) << "the ramp's middle not reached";
  const auto heading_error_deg = [&] {
    return rad_to_deg(wrap_angle_rad(sim.robot().pose2().yaw_rad - sim.odometry().pose().yaw_rad));
  };
  const double before = heading_error_deg();
  const double yaw0 = sim.robot().pose2().yaw_rad;
  sim.set_command_override(Twist{0.0, 0.6});
  double turned = 0.0, last = yaw0;
  for (int i = 0; i < 240 * 20 && turned < 0.25 * M_PI; ++i) {
    sim.step();
    turned += wrap_angle_rad(sim.robot().pose2().yaw_rad - last);
    last = sim.robot().pose2().yaw_rad;
  }
  sim.set_command_override(Twist{0.0, 0.0});
  run_for(sim, 0.5);
  ASSERT_GE(turned, 0.25 * M_PI) << "the robot did not turn an eighth on the ramp";
  // The gyro and the attitude read exactly here.
  EXPECT_LT(std::abs(heading_error_deg() - before), 0.1) << "turned " << rad_to_deg(turned);
}

TEST(RobotPhysics, OnAPlaneFloorAnInPlaceTurnLeavesTheChassisWhereItWas) {
  // On a box the size of the large arena's floor, Bullet's contacts lose precision away from
  // its centre: a full turn in place slid the chassis 9-10 cm 25 m from it. With the floor
  // as a plane (SimulationOptions::plane_floor): under 1 cm anywhere, either way round.
  const RobotParams params = test::p3at_params();
  const auto slide_m = [&](const std::string& at, double rate, bool plane) {
    SimulationOptions options = physics_only();
    options.plane_floor = plane;
    Simulation sim(parse_arena("format: rescue-arena/1\nname: floor\nsize: [52, 15]\n"
                               "perimeter: false\nrobot: {at: " +
                                   at + ", heading: 90}\ngoal: [1, 1]\n",
                               "floor"),
                   params, options);
    run_for(sim, 1.0);  // settle on the wheels
    const Pose2 start = sim.robot().pose2();
    sim.set_command_override(Twist{0.0, rate});
    double turned = 0.0, last = start.yaw_rad;
    for (int i = 0; i < 240 * 30 && turned < 2.0 * M_PI; ++i) {
      sim.step();
      turned += std::abs(wrap_angle_rad(sim.robot().pose2().yaw_rad - last));
      last = sim.robot().pose2().yaw_rad;
    }
    EXPECT_GE(turned, 2.0 * M_PI) << "at " << at << ", rate " << rate;
    sim.set_command_override(Twist{0.0, 0.0});
    run_for(sim, 1.0);
    const Pose2 end = sim.robot().pose2();
    return std::hypot(end.x_m - start.x_m, end.y_m - start.y_m);
  };
  for (const std::string at : {"[26.0, 7.5]", "[1.2, 7.5]"}) {
    for (const double rate : {0.8, -0.8}) {
      EXPECT_LT(slide_m(at, rate, true), 0.01) << "at " << at << ", rate " << rate;
    }
  }
  // The box's slide, 25 m from its centre (measured 9 cm): what the plane is for.
  EXPECT_GT(slide_m("[1.2, 7.5]", 0.8, false), 0.03);
}

}  // namespace
}  // namespace rescue
