// Exact victim boxes from the label image of a rendered, hand-placed victim.

#include <gtest/gtest.h>

#include "app/simulation.hpp"
#include "perception/instance_boxes.hpp"
#include "test_scenes.hpp"
#include "world/arena_file.hpp"

namespace rescue {
namespace {

TEST(InstanceBoxes, BoxesCoverEachInstanceExactly) {
  LabelImage labels(10, 8, pack_label(SemanticClass::floor, 1));
  for (int v = 2; v <= 4; ++v)
    for (int u = 3; u <= 6; ++u) labels.at(u, v) = pack_label(SemanticClass::victim, 9);
  labels.at(0, 7) = pack_label(SemanticClass::victim, 4);
  const auto boxes = instance_boxes(labels, SemanticClass::victim, 1);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].instance, 4);
  EXPECT_EQ(boxes[0].pixels, 1);
  EXPECT_EQ(boxes[1].instance, 9);
  EXPECT_EQ(boxes[1].u_min, 3);
  EXPECT_EQ(boxes[1].v_min, 2);
  EXPECT_EQ(boxes[1].u_max, 6);
  EXPECT_EQ(boxes[1].v_max, 4);
  EXPECT_EQ(boxes[1].pixels, 12);
  EXPECT_EQ(instance_boxes(labels, SemanticClass::victim, 2).size(), 1u);
}

TEST(InstanceBoxes, AHandPlacedVictimAppearsWhereTheCameraLooks) {
  const Arena arena = parse_arena(
      "format: rescue-arena/1\nname: v\nsize: [8, 6]\n"
      "victims:\n  - {at: [3.0, 3.0], heading: 90, pose: sitting}\n"
      "robot: {at: [1.0, 3.0], heading: 0}\ngoal: [7, 3]\n",
      "v");
  RobotParams params = test::p3at_params();
  params.camera.noise.enabled = false;
  SimulationOptions options;
  Simulation sim(arena, params, options);
  CameraFrame frame;
  RgbdCamera camera(params.camera, Rng(1));
  camera.capture(*sim.renderer(), sim.robot().T_world_body(), 0.0, RenderMode::color_depth_label,
                 frame);
  const auto boxes = instance_boxes(frame.labels, SemanticClass::victim, 50);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].instance, sim.model().victims[0].instance);
  // The victim stands straight ahead: its box straddles the image's centre column.
  const int centre_u = frame.labels.width / 2;
  EXPECT_LT(boxes[0].u_min, centre_u);
  EXPECT_GT(boxes[0].u_max, centre_u);
  // Its torso centre projects inside the box.
  const Transform T_camera_world = frame.T_world_camera.inverse();
  const Eigen::Vector3d p = T_camera_world * sim.model().victims[0].position_m;
  const CameraIntrinsics& k = camera.intrinsics();
  const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
  EXPECT_GE(u, boxes[0].u_min);
  EXPECT_LE(u, boxes[0].u_max + 1);
  EXPECT_GE(v, boxes[0].v_min);
  EXPECT_LE(v, boxes[0].v_max + 1);
}

}  // namespace
}  // namespace rescue
