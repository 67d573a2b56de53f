#pragma once
// `rescue dataset`: drives arenas' routes and writes labelled point-cloud blocks for the
// segmentation network (README.md, "Segmentation dataset").

#include <cstdint>
#include <filesystem>
#include <vector>

#include "perception/seg_dataset.hpp"
#include "robot/rgbd_camera.hpp"

namespace rescue {

struct DatasetOptions {
  std::vector<std::filesystem::path> arenas;
  std::filesystem::path robot_path;
  std::filesystem::path out_dir;
  std::uint64_t seed = 1;
  int every_n_frames = 10;  // camera frames between two that are sampled (30 Hz camera)
  int pixel_stride = 4;     // every 4th pixel of every 4th row
  double spacing_m = 0.02;  // one point kept per 2 cm cell
  BlockOptions blocks;
};

struct DatasetSummary {
  size_t arenas = 0, frames = 0, points = 0, blocks = 0, skipped_columns = 0, non_finite = 0;
  size_t points_per_class[kSegClassCount + 1] = {};  // the last: ignored (victims, robot)
  size_t blocks_with_class[kSegClassCount] = {};
};

// Writes out_dir/blocks.bin and out_dir/summary.json (atomically). Throws ConfigError for a
// bad arena or robot file before anything is written.
DatasetSummary write_dataset(const DatasetOptions& options);

// One arena's labelled cloud: the route driven (steering and points by the true pose), with
// depth noise as the robot file says.
// Adds every `stride`-th pixel of every `stride`-th row (from stride / 2) with depth, seen from
// T_world_camera, to the cloud with its true class from the label image. The data set and the
// mission's semantic map sample frames alike through this one function.
void add_frame_points(const CameraFrame& frame, const CameraIntrinsics& intrinsics,
                      const Transform& T_world_camera, int stride, LabelledCloud& cloud);

// frames_used and route_completed, when given, receive the frames sampled and whether the
// route was driven to its end (a robot stuck on the way still gives labelled points).
LabelledCloud record_labelled_cloud(const std::filesystem::path& arena_path,
                                    const std::filesystem::path& robot_path,
                                    const DatasetOptions& options, size_t* frames_used,
                                    bool* route_completed = nullptr);

}  // namespace rescue
