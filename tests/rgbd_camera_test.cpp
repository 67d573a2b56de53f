// The RGB-D camera: exact depth, labels, field of view, and the range-dependent noise model.

#include <cmath>

#include <gtest/gtest.h>

#include "app/simulation.hpp"
#include "test_scenes.hpp"

namespace rescue {
namespace {

RobotParams camera_params(bool noise) {
  RobotParams params = test::p3at_params();
  params.camera.noise.enabled = noise;
  params.camera.T_body_mount = make_transform({0.15, 0.0, 0.2}, 0, 0, 0);  // level camera
  return params;
}

CameraFrame capture(Simulation& sim) {
  CameraFrame frame;
  RgbdCamera camera(sim.robot_params().camera, Rng(7));
  camera.capture(*sim.renderer(), sim.robot().T_world_body(), 0.0, RenderMode::color_depth_label,
                 frame);
  return frame;
}

// Distance along the optical axis from the camera to the wall's near face.
double expected_wall_depth(const Simulation& sim, double wall_x_m) {
  const Transform T = sim.robot().T_world_body() * sim.camera().T_body_camera();
  return (wall_x_m - 0.05) - T.translation().x();
}

TEST(RgbdCamera, WallDepthIsExactWithoutNoise) {
  const double wall_x = 3.0;
  SimulationOptions options;
  Simulation sim(test::wall_arena(wall_x), camera_params(false), options);
  const CameraFrame frame = capture(sim);
  const double expected = expected_wall_depth(sim, wall_x);
  const CameraIntrinsics& k = sim.camera().intrinsics();
  int checked = 0;
  // Upper half of the image: the wall (the floor fills the lower rows).
  for (int v = 10; v < k.height / 2 - 10; v += 7) {
    for (int u = 0; u < k.width; u += 11) {
      ASSERT_EQ(label_class(frame.labels.at(u, v)), SemanticClass::wall) << u << "," << v;
      EXPECT_NEAR(frame.depth.at(u, v), expected, 0.005);  // the 5 mm
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(RgbdCamera, LabelsNameTheElementAtKnownPixels) {
  SimulationOptions options;
  Simulation sim(test::wall_arena(3.0), camera_params(false), options);
  const CameraFrame frame = capture(sim);
  const CameraIntrinsics& k = sim.camera().intrinsics();
  // Centre row, centre column looks straight at the wall (instance 2: floor is 1).
  EXPECT_EQ(label_class(frame.labels.at(k.width / 2, k.height / 4)), SemanticClass::wall);
  EXPECT_EQ(label_instance(frame.labels.at(k.width / 2, k.height / 4)), 2);
  // The bottom row sees the floor in front of the robot.
  EXPECT_EQ(label_class(frame.labels.at(k.width / 2, k.height - 1)), SemanticClass::floor);
  EXPECT_EQ(label_instance(frame.labels.at(k.width / 2, k.height - 1)), 1);
  // The top row looks 22.5 deg up from 0.375 m: at 2.7 m it meets the 2 m wall at ~1.5 m, so
  // it shows the lit wall, not the background.
  EXPECT_EQ(label_class(frame.labels.at(k.width / 2, 0)), SemanticClass::wall);
  EXPECT_NE(frame.color.at(k.width / 2, 0), (Rgb8{150, 170, 190}));
}

TEST(RgbdCamera, FieldOfViewMatchesTheIntrinsics) {
  const double wall_x = 3.0;
  SimulationOptions options;
  Simulation sim(test::wall_arena(wall_x), camera_params(false), options);
  const CameraFrame frame = capture(sim);
  const CameraIntrinsics& k = sim.camera().intrinsics();
  EXPECT_NEAR(2.0 * rad_to_deg(std::atan(0.5 * k.width / k.fx)), 58.0, 1e-9);
  EXPECT_NEAR(2.0 * rad_to_deg(std::atan(0.5 * k.height / k.fy)), 45.0, 1e-9);
  // Back-projecting the leftmost and rightmost pixel centres of one row lands on the wall
  // plane at the lateral offsets the field of view predicts.
  const Transform T_world_camera = sim.robot().T_world_body() * sim.camera().T_body_camera();
  const int v = k.height / 4;
  for (int u : {0, k.width - 1}) {
    const double z = frame.depth.at(u, v);
    const Eigen::Vector3d p = T_world_camera * k.back_project(u, v, z);
    EXPECT_NEAR(p.x(), wall_x - 0.05, 0.005);
    const double expected_y = -(u + 0.5 - k.cx) / k.fx * z;  // optical x is world -y here
    EXPECT_NEAR(p.y() - T_world_camera.translation().y(), expected_y, 0.005);
  }
}

double noise_sigma_at(double wall_x, double& expected_depth, double& mean_depth) {
  SimulationOptions options;
  Simulation sim(test::wall_arena(wall_x), camera_params(true), options);
  const CameraFrame frame = capture(sim);
  expected_depth = expected_wall_depth(sim, wall_x);
  double sum = 0, sum_sq = 0;
  int n = 0;
  // A central patch whose true depth is the same everywhere (a plane facing the camera).
  for (int v = 60; v < 180; ++v) {
    for (int u = 200; u < 440; ++u) {
      const double z = frame.depth.at(u, v);
      if (z <= 0) continue;
      sum += z - expected_depth;
      sum_sq += (z - expected_depth) * (z - expected_depth);
      ++n;
    }
  }
  mean_depth = expected_depth + sum / n;
  return std::sqrt(sum_sq / n - (sum / n) * (sum / n));
}

TEST(RgbdCamera, DepthNoiseGrowsWithRangeAsModelled) {
  const DepthNoiseParams model = test::p3at_params().camera.noise;
  double previous_sigma = 0.0;
  for (double wall_x : {2.2, 3.2, 4.5}) {  // 1.0, 2.0 and 3.3 m from the camera
    double expected = 0, mean = 0;
    const double sigma = noise_sigma_at(wall_x, expected, mean);
    // 28 800 samples: the estimate of sigma is within ~1 %; 5 % leaves room for the table.
    EXPECT_NEAR(sigma, model.sigma_m(expected), 0.05 * model.sigma_m(expected))
        << "at " << expected << " m";
    EXPECT_NEAR(mean, expected, 0.001) << "noise must be unbiased";
    EXPECT_GT(sigma, previous_sigma);
    previous_sigma = sigma;
  }
}

TEST(RgbdCamera, PixelsOutsideTheRangeAreInvalid) {
  SimulationOptions options;
  Simulation sim(test::wall_arena(6.0), camera_params(false), options);  // wall beyond 3.5 m
  const CameraFrame frame = capture(sim);
  const CameraIntrinsics& k = sim.camera().intrinsics();
  EXPECT_EQ(frame.depth.at(k.width / 2, k.height / 4), 0.0f);
  EXPECT_EQ(label_class(frame.labels.at(k.width / 2, k.height / 4)), SemanticClass::wall);
}

TEST(RgbdCamera, PixelsNearerThanTheMinimumRangeAreInvalid) {
  SimulationOptions options;
  Simulation sim(test::wall_arena(1.4), camera_params(false), options);  // face at 0.2 m
  const CameraFrame frame = capture(sim);
  const CameraIntrinsics& k = sim.camera().intrinsics();
  ASSERT_LT(expected_wall_depth(sim, 1.4), 0.8);
  EXPECT_EQ(frame.depth.at(k.width / 2, k.height / 2), 0.0f);
  EXPECT_EQ(label_class(frame.labels.at(k.width / 2, k.height / 2)), SemanticClass::wall);
}

}  // namespace
}  // namespace rescue
