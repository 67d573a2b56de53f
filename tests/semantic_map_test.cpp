// The shipped segmentation weights: they load, reach the accuracy target on a held-out
// generated arena, give the same labels for the same input, and the mission's semantic voxel
// map is scored and exported.

#include <filesystem>

#include <gtest/gtest.h>

#include "app/mission.hpp"
#include "app/seg_dataset_cmd.hpp"
#include "perception/dgcnn.hpp"
#include "test_scenes.hpp"
#include "world/arena_file.hpp"
#include "world/arena_gen.hpp"

namespace rescue {
namespace {

std::filesystem::path shipped_weights() {
  return test::asset("models/dgcnn_slim.pt");
}

TEST(SemanticMap, ShippedWeightsReachTheTargetOnAHeldOutArena) {
  const Segmenter net = Segmenter::load(shipped_weights());
  EXPECT_EQ(net.config().name, "slim");
  // A test-split arena (seeds 3000+: never trained or validated on).
  ArenaGenOptions gen;
  gen.seed = 3001;
  gen.width_m = 7.2;
  gen.height_m = 6.0;
  const auto dir =
      std::filesystem::temp_directory_path() / ("semantic_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  save_arena_file(dir / "held_out.yaml", generate_arena(gen));
  DatasetOptions options;
  options.every_n_frames = 30;  // fewer frames than the data set: a quicker drive
  const LabelledCloud cloud = record_labelled_cloud(
      dir / "held_out.yaml", test::asset("robots/p3at.yaml"), options, nullptr);
  Rng rng(1);
  const BlockSet blocks = make_blocks(cloud.points(), options.blocks, rng);
  ASSERT_GT(blocks.blocks.size(), 20u);
  SegScores scores;
  std::vector<std::uint8_t> first;
  for (const Block& b : blocks.blocks) {
    const std::vector<std::uint8_t> labels = segment_points(net, b.features);
    if (first.empty()) first = labels;
    scores.add(b.labels, labels);
  }
  scores.finish();
  EXPECT_GE(scores.mean_iou, 0.90);          // issue 4's target
  EXPECT_GE(scores.overall_accuracy, 0.95);  // issue 4's target
  // Same input, same labels.
  EXPECT_EQ(segment_points(net, blocks.blocks.front().features), first);
  std::filesystem::remove_all(dir);
}

TEST(SemanticMap, TheMissionFusesLabelsIntoTheVoxelMapAndExportsThem) {
  MissionOptions options;
  options.arena_path = test::asset("arenas/small_6x4.yaml");
  options.robot_path = test::asset("robots/p3at.yaml");
  options.out_dir =
      std::filesystem::temp_directory_path() / ("semantic_mission_" + std::to_string(::getpid()));
  const MissionResult result = run_mission(options);
  ASSERT_EQ(result.stop_reason, StopReason::route_completed);
  const nlohmann::json& s = result.report["semantic"];
  for (const char* c : {"floor", "wall", "inclined_ramp", "flat_ramp"}) {
    EXPECT_TRUE(s["iou"].contains(c)) << c;
  }
  EXPECT_GT(s["voxels_scored"].get<size_t>(), 1000u);
  // Measured 0.78 with the default rates (points at 5 Hz, the metric map at 10 Hz); it moves
  // by about 0.03 with the rates and the segmentation passes' timing, so 0.75. The network's
  // own target (0.90 on blocks) is the test above.
  EXPECT_GE(s["mean_iou"].get<double>(), 0.75);
  EXPECT_GE(s["overall_accuracy"].get<double>(), 0.90);
  EXPECT_GT(s["segmentations"].get<size_t>(), 24u);  // every column, some more than once
  const auto dir = result.report_path.parent_path();
  EXPECT_GT(std::filesystem::file_size(dir / "semantic_map.ply"), 1000u);
  EXPECT_GT(std::filesystem::file_size(dir / "semantic_map_top.png"), 100u);
  // The pictures (README "Pictures"): the metric map at four steps of the route, the semantic
  // map, the graph over it with the path and the victims, and the view from above.
  for (const char* name :
       {"metric_map_3d_25.png", "metric_map_3d_50.png", "metric_map_3d_75.png",
        "metric_map_3d_100.png", "semantic_map_3d.png", "topology_3d.png", "overview_top.png"}) {
    EXPECT_GT(std::filesystem::file_size(dir / "pictures" / name), 10000u) << name;
  }
  std::filesystem::remove_all(options.out_dir);
}

TEST(SemanticMap, SegmentingOnTheSecondThreadGivesTheSameMap) {
  // The labels land one pass later on the second thread, but every one lands before the map
  // is read: the same semantic map and scores either way.
  auto semantic_of = [](bool background) {
    MissionOptions options;
    options.arena_path = test::asset("arenas/small_6x4.yaml");
    options.robot_path = test::asset("robots/p3at.yaml");
    options.write_files = false;
    options.navigate = false;
    options.victim_search = false;
    options.max_sim_time_s = 40.0;
    options.semantic.background = background;
    nlohmann::json s = run_mission(options).report["semantic"];
    s.erase("ms_per_segmentation");
    return s;
  };
  const nlohmann::json here = semantic_of(false), beside = semantic_of(true);
  EXPECT_GT(here["segmentations"].get<int>(), 10);
  EXPECT_EQ(here, beside);
}

TEST(SemanticMap, AMissingWeightsFileStopsTheMissionBeforeItStarts) {
  MissionOptions options;
  options.arena_path = test::asset("arenas/small_6x4.yaml");
  options.robot_path = test::asset("robots/p3at.yaml");
  options.write_files = false;
  options.semantic.model = "/nonexistent/weights.pt";
  EXPECT_THROW(run_mission(options), ModelError);
}

}  // namespace
}  // namespace rescue
