#pragma once
// The mission's semantic map: the camera's points accumulated in the map frame, segmented by
// the DGCNN one 1 m column at a time as new surface comes into view, and fused into the
// metric map's occupied voxels by majority vote; scored against the simulator's labels.

#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/worker_thread.hpp"
#include "mapping/occupancy_grid.hpp"
#include "perception/dgcnn.hpp"
#include "robot/rgbd_camera.hpp"

namespace rescue {

struct SemanticMapOptions {
  std::filesystem::path model;   // weights (the manifest beside them)
  int every_n_frames = 6;        // camera frames between two whose points are added (5 Hz)
  int pixel_stride = 4;          // every 4th pixel of every 4th row (as the training data)
  double spacing_m = 0.02;       // one point per 2 cm cell (as the training data)
  double segment_every_s = 0.5;  // simulated seconds between two segmentation passes
  // A column is (re)segmented when it has gained this many points and this share since its
  // last segmentation.
  int min_new_points = 400;
  double min_growth = 0.5;
  // libtorch threads. One: with two, the second contends with the renderer's threads on this
  // 2-core machine and the detector took 13 ms per run instead of 6 (the mission as a whole
  // 4.2x instead of 4.9x real time, small arena).
  int threads = 1;
  // Segment on a second thread: a pass's blocks are cut from the cloud at once and their
  // labels land at the next pass (or wait()), so the drive goes on while the network runs.
  // The labels after finish() are the same either way.
  bool background = false;
};

class SemanticMapper {
 public:
  // Loads the network (ModelError before the mission starts if the file is bad).
  SemanticMapper(const SemanticMapOptions& options, const GridSpec& grid);

  // add_points() on the frames it is due (every_n_frames), then segment_grown() when a
  // segmentation pass is due (segment_every_s).
  void observe(const CameraFrame& frame, const CameraIntrinsics& intrinsics,
               const Transform& T_world_camera);
  // Whether the frame's points are due (frame.index a multiple of every_n_frames).
  bool points_due(const CameraFrame& frame) const;
  // Adds the frame's points seen from T_world_camera (the estimated pose), with their true
  // classes from the label image (for scoring only).
  void add_points(const CameraFrame& frame, const CameraIntrinsics& intrinsics,
                  const Transform& T_world_camera);
  // Whether a segmentation pass is due at simulated time time_s.
  bool segmentation_due(double time_s) const { return time_s >= next_segment_s_; }
  // Applies the labels of the pass in flight, then segments the columns that have grown
  // enough since their last segmentation (a pass at time_s); returns how many blocks it cut.
  int segment_grown(double time_s);
  // Applies the labels of the pass in flight, if any (voxel_classes(), report() and the
  // exports see only labels that have landed).
  void wait();
  // Milliseconds the network has run so far (on the second thread when background).
  double network_ms() const { return segment_ms_; }
  // Blocks the network has labelled so far.
  size_t segmentations() const { return segmentations_; }
  // Segments every column with points not segmented yet (at the end of the mission); returns
  // how many it segmented.
  int finish();

  // The report section `semantic`: voxel labels (majority of their points' predicted classes)
  // over the metric map's occupied voxels, against the majority of the points' true classes.
  nlohmann::json report(const OccupancyGrid& grid) const;
  // The predicted class per voxel of `grid` (SegClass; kSegIgnore where the voxel is not
  // occupied or none of its points has been segmented).
  std::vector<std::uint8_t> voxel_classes(const OccupancyGrid& grid) const;
  // Writes semantic_map.ply (occupied voxel centres coloured by class) and semantic_map_top.png.
  void write_exports(const OccupancyGrid& grid, const std::filesystem::path& dir) const;

 private:
  struct Column {
    std::vector<std::uint32_t> points;
    size_t segmented_at = 0;  // point count at the last segmentation
  };
  // A block cut from a column: the sampled points and the network's input for them.
  struct Block {
    std::vector<std::uint32_t> points;  // cloud indices, `real` of them distinct
    size_t real = 0;
    std::vector<float> features;
  };
  Block cut_block(Column& column, const std::pair<int, int>& key);
  void apply(const Block& block, const std::vector<std::uint8_t>& labels);
  // Runs the network on `blocks`, on the second thread when `background` (their labels land
  // at wait()), else here.
  void segment(std::vector<Block> blocks, bool background);
  // Per occupied voxel (grid index): the predicted and the true majority class.
  void voxel_labels(const OccupancyGrid& grid, std::vector<std::uint8_t>& predicted,
                    std::vector<std::uint8_t>& truth) const;

  SemanticMapOptions options_;
  GridSpec grid_;
  Segmenter net_;
  LabelledCloud cloud_;                  // the points with their true classes (scoring only)
  std::vector<std::uint8_t> predicted_;  // per point: SegClass, kSegIgnore before segmentation
  std::map<std::pair<int, int>, Column> columns_;
  Eigen::Vector3f lo_ = Eigen::Vector3f::Constant(1e30f), hi_ = Eigen::Vector3f::Constant(-1e30f);
  double next_segment_s_ = 0.0;
  struct Pass {
    std::vector<Block> blocks;
    std::vector<std::vector<std::uint8_t>> labels;
    double ms = 0.0;
  };
  Pass in_flight_;                        // the blocks the second thread is labelling
  std::future<void> in_flight_done_;      // valid while a pass is in flight
  std::unique_ptr<WorkerThread> worker_;  // the second thread (background only)
  size_t segmentations_ = 0;
  double segment_ms_ = 0;
};

// The source study's colours: inclined ramp blue, wall red, flat ramp pink, floor (terrain)
// yellow.
Rgb8 seg_class_colour(int seg_class);

}  // namespace rescue
