// Detections' scores (IoU, NMS, average precision), the detector's weights files, and the
// shipped detector on a held-out arena.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/det_dataset_cmd.hpp"
#include "perception/detection.hpp"
#include "perception/victim_detector.hpp"
#include "test_scenes.hpp"
#include "world/arena_gen.hpp"

namespace rescue {
namespace {

TEST(Detection, IouOfHandPlacedBoxes) {
  EXPECT_FLOAT_EQ(iou({0, 0, 2, 2}, {0, 0, 2, 2}), 1.0f);
  EXPECT_FLOAT_EQ(iou({0, 0, 2, 2}, {1, 0, 3, 2}), 2.0f / 6.0f);
  EXPECT_FLOAT_EQ(iou({0, 0, 1, 1}, {2, 2, 3, 3}), 0.0f);
  EXPECT_FLOAT_EQ(covered_share({0, 0, 2, 2}, {1, 0, 5, 5}), 0.5f);
}

TEST(Detection, SuppressionKeepsTheBestOfOverlappingBoxes) {
  const auto kept = non_maximum_suppression(
      {{{0, 0, 10, 10}, 0.6f}, {{1, 0, 11, 10}, 0.9f}, {{30, 30, 40, 40}, 0.5f}}, 0.45f);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_FLOAT_EQ(kept[0].score, 0.9f);
  EXPECT_FLOAT_EQ(kept[1].score, 0.5f);
}

TEST(Detection, AveragePrecisionOfARankingByHand) {
  // Two images, three true boxes. Ranked: right (0.9), wrong (0.8), right (0.7), the third box
  // never found. Precision 1, 1/2, 2/3 at recall 1/3, 1/3, 2/3: AP = 1/3 * 1 + 1/3 * 2/3.
  std::vector<ImageTruth> truths(2);
  truths[0].boxes = {{0, 0, 10, 10}, {50, 50, 60, 60}};
  truths[1].boxes = {{0, 0, 10, 10}};
  std::vector<std::vector<Detection>> found(2);
  found[0] = {{{0, 0, 10, 10}, 0.9f}, {{20, 20, 30, 30}, 0.8f}};
  found[1] = {{{1, 0, 10, 10}, 0.7f}};
  const DetectionScores s = score_detections(found, truths, 0.5f, 0.75f);
  EXPECT_NEAR(s.average_precision, 1.0 / 3 + 2.0 / 9, 1e-9);
  EXPECT_EQ(s.true_positives, 1);  // at score >= 0.75: one right, one wrong
  EXPECT_EQ(s.false_positives, 1);
  EXPECT_NEAR(s.recall, 1.0 / 3, 1e-9);
  EXPECT_NEAR(s.precision, 0.5, 1e-9);
}

TEST(Detection, DetectionsOnIgnoredBoxesAreNeitherRightNorWrong) {
  std::vector<ImageTruth> truths(1);
  truths[0].boxes = {{0, 0, 10, 10}};
  truths[0].ignored = {{50, 50, 54, 54}};
  const std::vector<std::vector<Detection>> found = {
      {{{49, 49, 55, 55}, 0.95f}, {{0, 0, 10, 10}, 0.9f}}};
  const DetectionScores s = score_detections(found, truths, 0.5f, 0.5f);
  EXPECT_DOUBLE_EQ(s.average_precision, 1.0);
  EXPECT_EQ(s.false_positives, 0);
}

TEST(Detection, DownscaleAveragesSquares) {
  ColorImage image(4, 2, Rgb8{0, 0, 0});
  image.at(0, 0) = Rgb8{100, 4, 0};
  image.at(1, 1) = Rgb8{100, 0, 0};
  const ColorImage half = downscale_half(image);
  ASSERT_EQ(half.width, 2);
  ASSERT_EQ(half.height, 1);
  EXPECT_EQ(half.at(0, 0), (Rgb8{50, 1, 0}));
  EXPECT_EQ(half.at(1, 0), (Rgb8{0, 0, 0}));
}

TEST(Detector, AnchorsFitTwoClustersOfShapes) {
  std::vector<ImageTruth> truths(1);
  for (int i = 0; i < 20; ++i) {
    truths[0].boxes.push_back({0, 0, 60.0f + float(i % 3), 20});  // wide: lying
    truths[0].boxes.push_back({0, 0, 20, 50.0f + float(i % 3)});  // tall: sitting
  }
  const auto anchors = fit_anchor_boxes(truths, 2);
  ASSERT_EQ(anchors.size(), 2u);
  EXPECT_NEAR(anchors[0][0] * anchors[0][1], 20 * 51, 40);
  EXPECT_NEAR(anchors[1][0], 61, 1);
  EXPECT_NEAR(anchors[1][1], 20, 1);
}

TEST(Detector, FindsBoxesInImagesOfTheInputSizeOrTwiceIt) {
  const VictimDetector detector = VictimDetector::untrained(DetectorConfig{}, 1);
  ColorImage small(320, 240, Rgb8{90, 90, 90}), big(640, 480, Rgb8{90, 90, 90});
  // Untrained: scores near the 1 % prior; at a threshold of 0 every cell gives a box.
  const auto a = detector.detect(small, 0.0f), b = detector.detect(big, 0.0f);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_NEAR(b[0].box.x1, 2 * a[0].box.x1, 1e-3);  // boxes in the given image's pixels
  EXPECT_THROW(detector.detect(ColorImage(300, 240)), std::invalid_argument);
}

class DetectorFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rescue_det_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(DetectorFiles, MissingOrMismatchedWeightsAreClearErrors) {
  EXPECT_THROW(VictimDetector::load(dir_ / "none.pt"), ModelError);
  // The shipped weights with a manifest describing another network.
  const std::filesystem::path shipped = test::asset("models/victim_detector.pt");
  std::filesystem::copy_file(shipped, dir_ / "w.pt");
  std::ifstream in(shipped.string() + ".json");
  nlohmann::json manifest = nlohmann::json::parse(in);
  manifest["config"]["head_width"] = 17;
  std::ofstream(dir_ / "w.pt.json") << manifest.dump();
  try {
    VictimDetector::load(dir_ / "w.pt");
    FAIL() << "mismatched weights loaded";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("shape"), std::string::npos) << e.what();
  }
  // A truncated weights file.
  std::filesystem::resize_file(dir_ / "w.pt", 1000);
  std::ofstream(dir_ / "w.pt.json")
      << nlohmann::json::parse(std::ifstream(shipped.string() + ".json")).dump();
  EXPECT_THROW(VictimDetector::load(dir_ / "w.pt"), ModelError);
}

TEST_F(DetectorFiles, TrainingSavesLoadableWeightsAndResumes) {
  DetectorTrainOptions o;
  ArenaGenOptions gen;
  gen.seed = 1001;
  VictimViewOptions views;
  views.views = 12;
  render_victim_views(generate_arena(gen), test::p3at_params(), views, [&](const VictimView& v) {
    ImageTruth half;
    for (const Box2& b : v.truth.boxes)
      half.boxes.push_back({b.x0 / 2, b.y0 / 2, b.x1 / 2, b.y1 / 2});
    o.train_images.push_back(downscale_half(v.frame.color));
    o.train_truths.push_back(half);
  });
  o.val_images = o.train_images;
  o.val_truths = o.train_truths;
  o.out = dir_ / "det.pt";
  o.epochs = 1;
  o.batch = 4;
  o.max_steps_per_epoch = 2;
  const DetectorTrainResult first = train_detector(o);
  EXPECT_EQ(first.best_epoch, 1);
  const VictimDetector loaded = VictimDetector::load(o.out);
  EXPECT_EQ(loaded.manifest()["epoch"], 1);
  // Resume continues from the checkpoint: epoch 2 runs, epoch 1 is not repeated.
  o.epochs = 2;
  o.resume = true;
  std::vector<std::string> lines;
  o.on_epoch = [&](const std::string& line) { lines.push_back(line); };
  const DetectorTrainResult second = train_detector(o);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].rfind("epoch 2/2", 0), 0u) << lines[0];
  EXPECT_GE(second.best_epoch, 1);
  EXPECT_EQ(VictimDetector::load(o.out).config().anchors, loaded.config().anchors);
}

// The shipped weights on a held-out generated arena (the test split's seeds): the views'
// victims are found at IoU 0.5.
TEST(ShippedDetector, FindsTheVictimsOfAHeldOutArena) {
  const VictimDetector detector = VictimDetector::load(test::asset("models/victim_detector.pt"));
  ArenaGenOptions gen;
  gen.seed = 3004;
  gen.width_m = 7.2;
  gen.height_m = 6.0;
  VictimViewOptions views;
  views.views = 40;
  views.seed = 77;
  std::vector<std::vector<Detection>> found;
  std::vector<ImageTruth> truths;
  render_victim_views(generate_arena(gen), test::p3at_params(), views, [&](const VictimView& v) {
    found.push_back(detector.detect(v.frame.color, 0.01f));
    truths.push_back(v.truth);
  });
  const DetectionScores s =
      score_detections(found, truths, 0.5f, detector.config().score_threshold);
  ASSERT_GT(s.true_boxes, 10);
  std::printf("held-out arena: %d victims in %d views, AP50 %.3f, recall %.3f, precision %.3f\n",
              s.true_boxes, s.images, s.average_precision, s.recall, s.precision);
  EXPECT_GE(s.recall, 0.9);  // the target
  EXPECT_GE(s.average_precision, 0.9);
}

}  // namespace
}  // namespace rescue
