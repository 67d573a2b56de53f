#pragma once
// The victim detector: a single-stage, YOLO-style network (a grid of cells, each with anchor
// boxes predicting objectness and a box; non-maximum suppression) sized for a CPU, with its
// weights files, inference and training. libtorch stays behind this header.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/image.hpp"
#include "perception/detection.hpp"
#include "perception/model_files.hpp"

namespace rescue {

struct DetectorConfig {
  std::string name = "victim-yolo";
  int input_width = 320, input_height = 240;  // the network's input (pixels)
  // Convolution widths at strides 2, 4, 8, 16 and 32; the head predicts at stride 8 from the
  // stride-8 features and the deeper ones upsampled onto them.
  std::vector<int> widths = {16, 32, 64, 96, 128};
  int head_width = 64;
  // Anchor boxes (width, height) in input pixels; train-det fits them to the training boxes.
  std::vector<std::array<float, 2>> anchors = {{{22, 14}}, {{60, 28}}, {{36, 56}}};
  float score_threshold = 0.5f;  // the mission's operating point
  float nms_iou = 0.45f;
  bool operator==(const DetectorConfig&) const = default;
};

nlohmann::json detector_config_to_json(const DetectorConfig& config);
// Throws ModelError naming `source` and the field for a missing or out-of-range field.
DetectorConfig detector_config_from_json(const nlohmann::json& json, const std::string& source);

// A trained detector, ready for inference. Thread-compatible, not thread-safe.
class VictimDetector {
 public:
  // Loads `weights` and `weights`.json (format rescue-detector/1); ModelError for a missing,
  // damaged or mismatched file, before anything runs.
  static VictimDetector load(const std::filesystem::path& weights);
  static VictimDetector untrained(const DetectorConfig& config, std::uint64_t seed);
  VictimDetector(VictimDetector&&) noexcept;
  VictimDetector& operator=(VictimDetector&&) noexcept;
  ~VictimDetector();

  const DetectorConfig& config() const;
  const nlohmann::json& manifest() const;
  size_t parameter_count() const;

  // Victims in an image of the network's input size, or of a whole multiple of it (averaged
  // down first: the camera's 640 x 480 for a 320 x 240 network). Boxes in the given image's
  // pixels, after non-maximum suppression, scoring at least `min_score` (default: the
  // configuration's operating threshold).
  std::vector<Detection> detect(const ColorImage& image, float min_score = -1.0f) const;

 private:
  struct Impl;
  explicit VictimDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct DetectorTrainOptions {
  DetectorConfig config;
  // Images of the input size with their truth (pixels of those images).
  std::vector<ColorImage> train_images, val_images;
  std::vector<ImageTruth> train_truths, val_truths;
  std::string train_name, val_name;  // for the manifest
  std::filesystem::path out;         // weights; manifest beside it; checkpoint out.ckpt
  int epochs = 40;
  int batch = 16;
  double learning_rate = 2e-3;
  int lr_drop_epoch = 30;  // from this epoch on the learning rate is a tenth (0: never)
  std::uint64_t seed = 1;
  bool resume = false;
  int threads = 2;
  int max_steps_per_epoch = 0;  // 0: the whole training set each epoch (tests use a few)
  bool fit_anchors = true;      // k-means (IoU) of the training boxes replaces config.anchors
  std::function<void(const std::string&)> on_epoch;
  bool progress_bar = false;
};

struct DetectorTrainResult {
  int best_epoch = 0;
  double best_val_ap = 0;
  double seconds = 0;
};

// Trains with Adam (objectness: binary cross-entropy, predictions overlapping a true or an
// ignored box by IoU 0.5 left out of the negatives; boxes: squared error of the cell offsets
// and log sizes), augmenting with zoomed-in and mirror images and brightness, contrast and
// colour jitter.
// Keeps the epoch with the best validation AP at IoU 0.5 in `out` with its manifest, and a
// checkpoint after every epoch for resume.
DetectorTrainResult train_detector(DetectorTrainOptions options);

// Anchor boxes fitted to boxes' sizes by k-means with 1 - IoU as the distance (YOLOv2), sorted
// by area; deterministic.
std::vector<std::array<float, 2>> fit_anchor_boxes(const std::vector<ImageTruth>& truths, int k);

}  // namespace rescue
