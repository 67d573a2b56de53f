#pragma once
// Labelled point clouds for the segmentation network, cut into blocks as the source study does:
// 1 m x 1 m columns in xy, a fixed number of points per block by random down- or up-sampling,
// six features per point. The block file format is documented in README.md ("Segmentation
// dataset").

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include "engine/labels.hpp"
#include "engine/random.hpp"

namespace rescue {

// The network's classes, in the order of the source study's code.
enum class SegClass : std::uint8_t { inclined_ramp = 0, wall = 1, flat_ramp = 2, floor = 3 };
inline constexpr int kSegClassCount = 4;
// Points of victims and of the robot: kept in blocks (the network sees them at run time) but
// outside the four classes; training and scoring ignore them.
inline constexpr std::uint8_t kSegIgnore = 255;
const char* seg_class_name(int seg_class);
// The segmentation label of a rendered class; kSegIgnore for victims, the robot and nothing.
std::uint8_t seg_label_of(SemanticClass cls);

struct LabelledPoint {
  Eigen::Vector3f xyz;  // world frame, m
  std::uint8_t label;   // SegClass or kSegIgnore
};

// A cloud accumulated over many frames, one point kept per cell of `spacing_m` (the first one
// seen), so that density does not depend on how long the robot looked at a surface.
class LabelledCloud {
 public:
  explicit LabelledCloud(double spacing_m = 0.02);
  // Adds a point; returns false (and counts it) if it is not finite.
  bool add(const Eigen::Vector3f& xyz, std::uint8_t label);
  const std::vector<LabelledPoint>& points() const { return points_; }
  size_t non_finite() const { return non_finite_; }

 private:
  double spacing_m_;
  std::vector<LabelledPoint> points_;
  std::unordered_set<std::uint64_t> cells_;  // occupied cells, 21 bits per axis
  size_t non_finite_ = 0;
};

struct BlockOptions {
  double block_size_m = 1.0;
  int points_per_block = 4096;
  // Columns with fewer points are skipped (and counted), not padded from almost nothing.
  int min_points = 64;
};

inline constexpr int kSegFeatures = 6;

// One block: points_per_block points, each with its six features, label and its index in the
// cloud it came from (so results can be written back to the cloud's points).
struct Block {
  Eigen::Vector2f centre_m;            // the column's centre in xy
  std::vector<float> features;         // points x 6: x - cx, y - cy, z, then xyz in [0, 1]
  std::vector<std::uint8_t> labels;    // points
  std::vector<std::uint32_t> sources;  // points: index into the cloud
};

struct BlockSet {
  std::vector<Block> blocks;
  size_t skipped_columns = 0;  // columns with points but fewer than min_points
};

// Cuts the cloud into columns and samples each to points_per_block: a random subset without
// repetition when the column has more, every point plus random repeats when it has fewer.
// The normalised features use the cloud's bounding box (the scene's extent).
BlockSet make_blocks(const std::vector<LabelledPoint>& cloud, const BlockOptions& options,
                     Rng& rng);

// The block file (one per data set split): little-endian, see README.md.
struct BlockFile {
  int points_per_block = 0;
  std::vector<std::string> arenas;      // the arenas the blocks came from
  std::vector<std::uint32_t> arena_of;  // per block: index into arenas
  std::vector<Block> blocks;            // `sources` are not stored
};
void save_block_file(const std::filesystem::path& path, const BlockFile& file);
// Throws std::runtime_error naming the file and what is wrong for a missing, truncated,
// damaged or foreign file.
BlockFile load_block_file(const std::filesystem::path& path);

// Scores of predicted against true labels over points whose true label is a class.
struct SegScores {
  std::int64_t confusion[kSegClassCount][kSegClassCount] = {};  // [truth][predicted]
  std::int64_t points = 0;
  double iou[kSegClassCount] = {};
  double mean_iou = 0, overall_accuracy = 0;
  void add(const std::vector<std::uint8_t>& truth, const std::vector<std::uint8_t>& predicted);
  void finish();  // computes iou, mean_iou (over classes present in truth or prediction), accuracy
};

}  // namespace rescue
