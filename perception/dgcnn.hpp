#pragma once
// DGCNN semantic segmentation (Wang et al. 2019) for point-cloud blocks: configuration,
// weights files with their manifest, inference and training. libtorch stays behind this
// header (one source file includes it: it is heavy to compile).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "perception/model_files.hpp"
#include "perception/seg_dataset.hpp"

namespace rescue {

struct DgcnnConfig {
  std::string name = "published";
  int in_features = kSegFeatures;
  int classes = kSegClassCount;
  int k = 20;  // neighbours, recomputed in feature space per EdgeConv
  std::vector<int> edge = {64, 64, 64, 64, 64};  // EdgeConv 1 (two layers), 2 (two), 3 (one)
  int embedding = 1024;                          // the global feature
  std::vector<int> head = {512, 256};            // per-point layers before the classifier
  double dropout = 0.5;
  int points = 4096;  // points per block the network runs on
  bool operator==(const DgcnnConfig&) const = default;
};

// As published for semantic segmentation (S3DIS): k 20, 64-64 / 64-64 / 64, 1024, 512-256.
DgcnnConfig dgcnn_published();
// The mission's default: the same architecture, slimmer (see README, "Semantic map").
DgcnnConfig dgcnn_slim();
nlohmann::json config_to_json(const DgcnnConfig& config);
// Throws ModelError naming `source` and the field for a missing or out-of-range field.
DgcnnConfig config_from_json(const nlohmann::json& json, const std::string& source);

// The network's building blocks on plain arrays, for tests against hand-computed cases.
namespace dgcnn_detail {
// x: C x N (channel-major, one block). Returns N x k neighbour indices, nearest first (a point
// is its own nearest neighbour).
std::vector<std::int64_t> knn(const std::vector<float>& x, int channels, int points, int k);
// EdgeConv's input: for each point i and neighbour j, concat(x_j - x_i, x_i); returned as
// 2C x N x k (channel-major), neighbours found on x itself.
std::vector<float> edge_features(const std::vector<float>& x, int channels, int points, int k);
// The published form of knn: libtorch's N x N matrix product and topk (the reference the
// faster knn is checked against).
std::vector<std::int64_t> knn_by_topk(const std::vector<float>& x, int channels, int points, int k);
// The largest difference between an EdgeConv block's first layer (conv, batch norm with
// random statistics, leaky ReLU) computed per edge, as published and trained, and per point,
// as inference computes it, on random weights and input (seeded).
float edge_layer_forms_difference(int channels, int out_channels, int points, int k,
                                  std::uint64_t seed);
}  // namespace dgcnn_detail

// Threads libtorch uses (it defaults to one on this machine kind).
void set_torch_threads(int threads);

// A trained network, ready for inference. Thread-compatible, not thread-safe.
class Segmenter {
 public:
  // Loads `weights` (torch archive) and `weights`.json (its manifest: config, data, scores,
  // checksum). Throws ModelError for a missing, truncated or damaged file, or weights that do
  // not match the manifest's configuration, before anything runs.
  static Segmenter load(const std::filesystem::path& weights);
  // A network with fresh random weights (tests, benchmarks).
  static Segmenter untrained(const DgcnnConfig& config, std::uint64_t seed);
  Segmenter(Segmenter&&) noexcept;
  Segmenter& operator=(Segmenter&&) noexcept;
  ~Segmenter();

  const DgcnnConfig& config() const;
  const nlohmann::json& manifest() const;
  // Per-point class scores (logits) for blocks of config().points points each:
  // features is blocks x points x in_features; returns blocks x points x classes.
  std::vector<float> logits(const std::vector<float>& features, int blocks) const;
  // The most likely class of each point of one block (features points x in_features).
  std::vector<std::uint8_t> predict(const std::vector<float>& features) const;
  size_t parameter_count() const;

 private:
  struct Impl;
  explicit Segmenter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Labels any number of points of one block (features n x in_features) with a network that runs
// on config().points at a time: the points are shuffled (fixed seed) into disjoint chunks, the
// last one padded with repeats, so that every point is labelled exactly once.
std::vector<std::uint8_t> segment_points(const Segmenter& segmenter,
                                         const std::vector<float>& features);

struct TrainOptions {
  DgcnnConfig config = dgcnn_slim();
  std::filesystem::path train_path, val_path;  // block files
  std::filesystem::path out;                   // weights; manifest beside it; checkpoint .ckpt
  int epochs = 36;
  int batch = 8;
  double learning_rate = 1e-3;
  int lr_drop_epoch = 27;  // from this epoch on the learning rate is a tenth (0: never)
  std::uint64_t seed = 1;
  bool resume = false;  // continue from out.ckpt
  int threads = 2;
  int max_steps_per_epoch = 0;  // 0: the whole training set each epoch (tests use a few)
  // Called after each epoch with its line (loss, accuracy, validation scores).
  std::function<void(const std::string&)> on_epoch;
  bool progress_bar = false;  // a progress line on stderr while an epoch runs
};

struct EpochResult {
  int epoch = 0;
  double loss = 0, train_accuracy = 0, val_mean_iou = 0, val_accuracy = 0, seconds = 0;
};

struct TrainResult {
  std::vector<EpochResult> epochs;
  int best_epoch = 0;
  double best_val_mean_iou = 0;
  double seconds = 0;
};

// Trains with Adam and cross-entropy (points labelled kSegIgnore left out, classes weighted by
// the inverse square root of their frequency), keeps the epoch with the best validation mean
// IoU in `out` with its manifest, and a checkpoint after every epoch for resume.
TrainResult train_segmenter(const TrainOptions& options);

}  // namespace rescue
