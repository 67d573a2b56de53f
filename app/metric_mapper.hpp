#pragma once
// The mission's metric map: an occupancy grid over the arena, fed every camera frame from the
// odometry's camera pose, scored against the arena's ground truth, and exported.

#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "mapping/map_truth.hpp"
#include "mapping/occupancy_grid.hpp"
#include "robot/rgbd_camera.hpp"
#include "world/arena_model.hpp"

namespace rescue {

struct MetricMapOptions {
  double resolution_m = 0.1;
  double max_height_m = 2.4;  // the grid spans z from the floor to this height
  InsertParams insert;        // max_range_m is taken from the camera
  size_t memory_budget_bytes = size_t(1) << 30;
  int every_n_frames = 3;  // camera frames between two inserted (10 Hz of the 30 Hz camera)
};

class MetricMapper {
 public:
  // Throws GridError if the arena's grid does not fit the memory budget.
  MetricMapper(const ArenaModel& model, const CameraParams& camera,
               const MetricMapOptions& options);

  // Inserts the frame's depth seen from T_world_camera (the estimated camera pose).
  void insert(const CameraFrame& frame, const CameraIntrinsics& intrinsics,
              const Transform& T_world_camera);

  const OccupancyGrid& grid() const { return grid_; }
  MapScore score() const { return score_map(grid_, truth_); }
  // The report section `metric_map`.
  nlohmann::json report() const;
  // Writes metric_map.grid, metric_map.bt, metric_map_occupied.ply and metric_map_top.png.
  void write_exports(const std::filesystem::path& dir) const;

 private:
  MetricMapOptions options_;
  OccupancyGrid grid_;
  TruthVoxels truth_;
  InsertStats totals_;
  double insert_ms_ = 0.0;
};

}  // namespace rescue
