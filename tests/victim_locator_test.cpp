// Victims placed in the world from rendered frames, merged across frames and scored.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "app/det_dataset_cmd.hpp"
#include "app/simulation.hpp"
#include "app/victim_mapper.hpp"
#include "perception/instance_boxes.hpp"
#include "perception/victim_locator.hpp"
#include "test_scenes.hpp"
#include "world/arena_file.hpp"
#include "world/arena_gen.hpp"

namespace rescue {
namespace {

// The truth box of instance `instance` in a label image, as a detector would give it.
Box2 truth_box(const LabelImage& labels, int instance) {
  for (const InstanceBox& b : instance_boxes(labels, SemanticClass::victim, 1)) {
    if (b.instance == instance)
      return {float(b.u_min), float(b.v_min), float(b.u_max + 1), float(b.v_max + 1)};
  }
  ADD_FAILURE() << "instance " << instance << " not in view";
  return {};
}

double horizontal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a.head<2>() - b.head<2>()).norm();
}

// The robot's first camera view (exact depth) of an arena file's text, with its first victim's
// truth and box.
struct FirstView {
  CameraFrame frame;
  CameraIntrinsics intrinsics;
  VictimTruth victim;
  Box2 box;
};

// `moved` moves the robot's body before the view (a start the arena file cannot give: on a
// platform).
FirstView first_view(const std::string& arena_text,
                     const Transform& moved = Transform::Identity()) {
  const Arena arena = parse_arena(arena_text, "v");
  RobotParams params = test::p3at_params();
  params.camera.noise.enabled = false;
  Simulation sim(arena, params, SimulationOptions{});
  RgbdCamera camera(params.camera, Rng(1));
  FirstView view;
  camera.capture(*sim.renderer(), moved * sim.robot().T_world_body(), 0.0,
                 RenderMode::color_depth_label, view.frame);
  view.intrinsics = camera.intrinsics();
  view.victim = sim.model().victims[0];
  view.box = truth_box(view.frame.labels, view.victim.instance);
  return view;
}

class VictimAhead : public ::testing::TestWithParam<const char*> {};

TEST_P(VictimAhead, IsPlacedWithinATenthOfAMetre) {
  const FirstView v =
      first_view(std::string("format: rescue-arena/1\nname: v\nsize: [8, 6]\n"
                             "victims:\n  - {at: [3.2, 3.0], heading: 60, pose: ") +
                 GetParam() + "}\nrobot: {at: [1.0, 3.0], heading: 0}\ngoal: [7, 3]\n");
  const auto at = locate_detection(v.box, v.frame.depth, v.intrinsics, v.frame.T_world_camera);
  ASSERT_TRUE(at.has_value());
  // 0.1 m: the bound for a victim in plain view from 2.2 m.
  EXPECT_LT(horizontal(at->position_m, victim_centre(v.victim)), 0.1) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Poses, VictimAhead, ::testing::Values("lying", "sitting", "curled"));

// A figure sitting along a wall, seen from its side: the wall 0.3 m behind it shows between its
// back and its knees within the range band, and only the strip above the box tells it apart.
TEST(LocateDetection, AVictimAlongAWallIsPlacedInFrontOfIt) {
  const FirstView v = first_view(
      "format: rescue-arena/1\nname: v\nsize: [6, 4]\n"
      "victims:\n  - {at: [3.0, 3.6], heading: 0, pose: sitting}\n"
      "robot: {at: [3.0, 1.2], heading: 90}\ngoal: [5, 1]\n");
  LocateOptions without;
  without.background_margin_m = -1e3;  // nothing is as far as the background
  const auto at = locate_detection(v.box, v.frame.depth, v.intrinsics, v.frame.T_world_camera);
  const auto at_without =
      locate_detection(v.box, v.frame.depth, v.intrinsics, v.frame.T_world_camera, without);
  ASSERT_TRUE(at.has_value() && at_without.has_value());
  const double error = horizontal(at->position_m, victim_centre(v.victim));
  const double error_without = horizontal(at_without->position_m, victim_centre(v.victim));
  std::printf("along a wall: %.3f m (%.3f m without the background strip)\n", error, error_without);
  EXPECT_LT(error, 0.15);
  EXPECT_LT(error, error_without);
}

// A figure lying on the floor beyond a platform's edge, seen from the platform: the edge hides
// its lower part, and a detector's box (here the truth box grown downwards, as the detector's
// boxes are in such views) takes in the platform's surface up to the edge. That surface is
// nearer and fills more of the box than the figure; followed up from below the box it is known
// for the surface the view passes over.
TEST(LocateDetection, AVictimSeenOverAPlatformsEdgeIsPlacedBeyondIt) {
  const FirstView v = first_view(
      "format: rescue-arena/1\nname: v\nsize: [6, 4]\n"
      "elements:\n  - flat_ramp: {at: [1.8, 2.0], size: [2.8, 2.4], height: 0.339, heading: 0}\n"
      "victims:\n  - {at: [3.9, 2.0], heading: 90, pose: lying}\n"
      "robot: {at: [2.2, 0.4], heading: 0}\ngoal: [5, 1]\n",
      Transform(Eigen::Translation3d(-0.1, 1.6, 0.339)));
  Box2 grown = v.box;
  grown.y1 = std::min(float(v.frame.depth.height - 1), grown.y1 + 0.5f * v.box.height());
  LocateOptions with, without;
  with.follow_support = true;
  for (const Box2& box : {v.box, grown}) {
    const auto at =
        locate_detection(box, v.frame.depth, v.intrinsics, v.frame.T_world_camera, with);
    const auto at_without =
        locate_detection(box, v.frame.depth, v.intrinsics, v.frame.T_world_camera, without);
    ASSERT_TRUE(at.has_value());
    const double error = horizontal(at->position_m, victim_centre(v.victim));
    const double error_without =
        at_without ? horizontal(at_without->position_m, victim_centre(v.victim)) : -1;
    std::printf("box %.0f-%.0f x %.0f-%.0f: %.3f m (%.3f m without following the surface)\n",
                box.x0, box.x1, box.y0, box.y1, error, error_without);
    EXPECT_LT(error, 0.2);
  }
}

TEST(LocateDetection, ABoxWithoutDepthIsNotPlaced) {
  DepthImage depth(64, 48, 0.0f);  // nothing in range
  const CameraIntrinsics k = CameraIntrinsics::from_fov(64, 48, 58, 45);
  EXPECT_FALSE(locate_detection({10, 10, 40, 30}, depth, k, Transform::Identity()).has_value());
}

// Over many random views of generated arenas (truth boxes, noisy depth as the robot's), the
// placement error stays small; the figures are printed for tuning LocateOptions.
TEST(LocateDetection, ViewsOfGeneratedArenasArePlacedClosely) {
  std::vector<double> errors, with_support;  // the latter: LocateOptions::follow_support
  std::map<std::string, std::vector<double>> by_pose;
  int unlocated = 0;
  // The same views fused per victim by the tracker.
  std::vector<double> fused;
  for (std::uint64_t seed = 3000; seed < 3012; ++seed) {
    ArenaGenOptions gen;
    gen.seed = seed;
    const Arena arena = generate_arena(gen);
    const ArenaModel model = compile_arena(arena);
    TrackerOptions tracking;
    tracking.min_observations = 2;
    VictimTracker tracker(tracking);
    std::int64_t frame = 0;
    VictimViewOptions views;
    views.views = 40;
    views.seed = seed;
    render_victim_views(arena, test::p3at_params(), views, [&](const VictimView& view) {
      const CameraIntrinsics k = CameraIntrinsics::from_fov(
          view.frame.depth.width, view.frame.depth.height, test::p3at_params().camera.hfov_deg,
          test::p3at_params().camera.vfov_deg);
      for (size_t b = 0; b < view.truth.boxes.size(); ++b) {
        const VictimTruth& victim = model.victims[size_t(view.victim_index[b])];
        LocateOptions support;
        support.follow_support = true;
        if (const auto s = locate_detection(view.truth.boxes[b], view.frame.depth, k,
                                            view.frame.T_world_camera, support)) {
          with_support.push_back(horizontal(s->position_m, victim_centre(victim)));
        }
        const auto at =
            locate_detection(view.truth.boxes[b], view.frame.depth, k, view.frame.T_world_camera);
        if (!at) {
          ++unlocated;
          continue;
        }
        errors.push_back(horizontal(at->position_m, victim_centre(victim)));
        const VictimPose pose = arena.victims[size_t(victim.victim_index)].pose;
        by_pose[std::string(victim_pose_name(pose))].push_back(errors.back());
        Detection d;
        d.box = view.truth.boxes[b];
        d.score = 1.0f;
        tracker.add({d, frame, 0.0, *at,
                     observation_weight(d, *at, view.frame.depth.width, view.frame.depth.height)});
      }
      ++frame;
    });
    std::vector<Eigen::Vector3d> truth;
    for (const VictimTruth& v : model.victims) truth.push_back(victim_centre(v));
    std::vector<Eigen::Vector3d> found;
    for (const TrackedVictim& v : tracker.victims()) found.push_back(v.position_m);
    for (const VictimMatch& m : score_victims(found, truth, 0.5).matches)
      fused.push_back(m.error_m);
  }
  ASSERT_GT(errors.size(), 30u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], p90 = errors[errors.size() * 9 / 10];
  std::printf(
      "placement error over %zu boxes (%d unlocated): median %.3f m, 90th %.3f m, max %.3f m\n",
      errors.size(), unlocated, median, p90, errors.back());
  std::sort(with_support.begin(), with_support.end());
  ASSERT_FALSE(with_support.empty());
  std::printf("  following the surface below the box: %zu boxes, median %.3f m, 90th %.3f m\n",
              with_support.size(), with_support[with_support.size() / 2],
              with_support[with_support.size() * 9 / 10]);
  for (auto& [pose, e] : by_pose) {
    std::sort(e.begin(), e.end());
    std::printf("  %s: %zu boxes, median %.3f m, 90th %.3f m\n", pose.c_str(), e.size(),
                e[e.size() / 2], e[e.size() * 9 / 10]);
  }
  std::sort(fused.begin(), fused.end());
  ASSERT_FALSE(fused.empty());
  double fused_mean = 0;
  for (double e : fused) fused_mean += e / double(fused.size());
  std::printf("fused per victim by the tracker: %zu victims, mean %.3f m, max %.3f m\n",
              fused.size(), fused_mean, fused.back());
  // Single views, many of victims half hidden or cut by the image's edge (the mission averages
  // many views), 12 held-out arenas: measured 0.119 m median and 0.254 m for nine in ten, fused
  // per victim 0.098 m mean and 0.225 m at most (before the victims' boxes: 0.113 and 0.255, or
  // 0.120 and 0.263 with the band's centroid instead of its extent); bounds with a margin.
  EXPECT_LT(median, 0.2);
  EXPECT_LT(p90, 0.3);
  EXPECT_LT(fused_mean, 0.15);
  EXPECT_LT(fused.back(), 0.3);
}

VictimObservation observation(double x, double y, float score, std::int64_t frame) {
  VictimObservation o;
  o.detection.score = score;
  o.frame = frame;
  o.location.position_m = Eigen::Vector3d(x, y, 0.2);
  return o;
}

TEST(VictimTracker, OneVictimSeenManyTimesIsOne) {
  VictimTracker tracker;
  Rng rng(5);
  for (int i = 0; i < 40; ++i)
    tracker.add(observation(2 + 0.12 * rng.normal(), 3 + 0.12 * rng.normal(), 0.9f, i));
  const auto victims = tracker.victims();
  ASSERT_EQ(victims.size(), 1u);
  EXPECT_EQ(victims[0].frames.size(), 40u);
  EXPECT_NEAR(victims[0].position_m.x(), 2.0, 0.06);  // mean of 40: sigma 0.12 / sqrt(40)
  EXPECT_NEAR(victims[0].position_m.y(), 3.0, 0.06);
}

TEST(VictimTracker, TwoNearbyVictimsStayApart) {
  VictimTracker tracker;
  Rng rng(6);
  for (int i = 0; i < 30; ++i) {
    tracker.add(observation(2 + 0.08 * rng.normal(), 3 + 0.08 * rng.normal(), 0.8f, i));
    tracker.add(observation(2.9 + 0.08 * rng.normal(), 3 + 0.08 * rng.normal(), 0.8f, i));
  }
  const auto victims = tracker.victims();
  ASSERT_EQ(victims.size(), 2u);
  EXPECT_NEAR(std::abs(victims[0].position_m.x() - victims[1].position_m.x()), 0.9, 0.1);
}

TEST(VictimTracker, AFewStrayDetectionsAreNoVictim) {
  VictimTracker tracker;
  for (int i = 0; i < 10; ++i) tracker.add(observation(1, 1, 0.9f, i));
  tracker.add(observation(5, 5, 0.9f, 3));
  tracker.add(observation(5, 5, 0.9f, 4));  // two frames: below min_observations (3)
  EXPECT_EQ(tracker.victims().size(), 1u);
  EXPECT_EQ(tracker.tracks().size(), 2u);
}

TEST(ScoreVictims, PairsNearestFirstAndCountsTheRest) {
  const std::vector<Eigen::Vector3d> truth = {{0, 0, 0}, {1, 0, 0}, {5, 5, 0}};
  const std::vector<Eigen::Vector3d> found = {{0.9, 0.1, 0}, {0.2, 0, 0}, {3, 3, 0}, {1.2, 0, 0}};
  const VictimScore s = score_victims(found, truth, 0.5);
  EXPECT_EQ(s.true_count, 3);
  EXPECT_EQ(s.found, 2);
  EXPECT_EQ(s.false_victims, 2);  // (3, 3) near nothing; (1.2, 0) second to (0.9, 0.1)
  EXPECT_NEAR(s.max_error_m, 0.2, 1e-9);
  EXPECT_NEAR(s.mean_error_m, (0.2 + std::hypot(0.1, 0.1)) / 2, 1e-9);
}

}  // namespace
}  // namespace rescue
