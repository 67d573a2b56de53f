#include "app/metric_mapper.hpp"

#include <chrono>

#include "app/image_files.hpp"
#include "app/octomap_export.hpp"
#include "mapping/point_cloud.hpp"

namespace rescue {

namespace {

GridSpec arena_grid(const ArenaModel& model, const MetricMapOptions& options) {
  const Eigen::Vector2d size = model.arena.size_m;
  // A margin of half a wall around the arena keeps the perimeter walls' outer faces inside.
  const double margin = 0.5 * model.arena.wall_thickness_m;
  return OccupancyGrid::spec_for_box(
      Eigen::Vector3d(-margin, -margin, 0.0),
      Eigen::Vector3d(size.x() + margin, size.y() + margin, options.max_height_m),
      options.resolution_m, 0.0);
}

// Axis-aligned bounds of points (world frame).
template <typename Points>
std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds_of(const Points& points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

std::vector<Eigen::Vector3d> box_corners(const Transform& T, const Eigen::Vector3d& half) {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.push_back(T * Eigen::Vector3d((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                                          (i & 4 ? 1 : -1) * half.z()));
  }
  return corners;
}

std::vector<TruthSolid> truth_solids(const ArenaModel& model) {
  std::vector<TruthSolid> solids;
  for (const ArenaSolid& solid : model.solids) {
    std::vector<Eigen::Vector3d> points = solid.bottom_m;
    points.insert(points.end(), solid.top_m.begin(), solid.top_m.end());
    if (solid.shape == ArenaSolid::Shape::box) {
      points = box_corners(solid.T_world_box, solid.half_extents_m);
    }
    const auto [lo, hi] = bounds_of(points);
    solids.push_back(
        {lo, hi, [&solid](const Eigen::Vector3d& p) { return solid_contains(solid, p); }});
  }
  for (const VictimTruth& victim : model.victims) {
    Transform T = victim.figure.T_world_figure;
    T.translation() = T * victim.figure.box_centre_m;
    const auto [lo, hi] = bounds_of(box_corners(T, victim.figure.box_half_extents_m));
    solids.push_back({lo, hi, [&victim](const Eigen::Vector3d& p) {
                        return figure_contains(victim.figure, p);
                      }});
  }
  return solids;
}

}  // namespace

MetricMapper::MetricMapper(const ArenaModel& model, const CameraParams& camera,
                           const MetricMapOptions& options)
    : options_(options),
      grid_(arena_grid(model, options), OccupancyParams{}, options.memory_budget_bytes) {
  options_.insert.max_range_m = camera.max_range_m;
  truth_ = voxelise_truth(build_arena_mesh(model), grid_.spec(), truth_solids(model));
}

void MetricMapper::insert(const CameraFrame& frame, const CameraIntrinsics& intrinsics,
                          const Transform& T_world_camera) {
  const auto start = std::chrono::steady_clock::now();
  totals_ += grid_.insert_depth(frame.depth, intrinsics, T_world_camera, options_.insert);
  insert_ms_ +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

nlohmann::json MetricMapper::report() const {
  const MapScore s = score();
  const std::int64_t frames = grid_.frames_inserted();
  return {
      {"resolution_m", grid_.spec().resolution_m},
      {"dims", {grid_.spec().dims.x(), grid_.spec().dims.y(), grid_.spec().dims.z()}},
      {"voxels",
       {{"occupied", s.voxels.occupied}, {"free", s.voxels.free}, {"unknown", s.voxels.unknown}}},
      {"occupied_precision", s.occupied_precision},
      {"occupied_recall", s.occupied_recall},
      {"occupied_called_free", s.occupied_called_free},
      {"surface_called_free", s.surface_called_free},
      {"surface_coverage", s.surface_coverage},
      {"skipped_points",
       {{"invalid_depth", totals_.skipped_invalid},
        {"beyond_range", totals_.skipped_beyond_range},
        {"outside_grid", totals_.skipped_outside_grid}}},
      {"frames", frames},
      {"max_range_m", options_.insert.max_range_m},
      {"free_range_m", options_.insert.free_range_m},
      {"surface_margin_m", options_.insert.surface_margin_m},
      {"clear_radius_voxels", options_.insert.clear_radius_voxels},
      {"occupied_clear_radius_voxels", options_.insert.occupied_clear_radius_voxels},
      {"ms_per_frame", frames ? insert_ms_ / double(frames) : 0.0}};
}

void MetricMapper::write_exports(const std::filesystem::path& dir) const {
  grid_.save(dir / "metric_map.grid");
  write_octomap_bt(grid_, dir / "metric_map.bt");
  PointCloud occupied;
  const Eigen::Vector3i dims = grid_.spec().dims;
  for (int z = 0; z < dims.z(); ++z) {
    for (int y = 0; y < dims.y(); ++y) {
      for (int x = 0; x < dims.x(); ++x) {
        const Eigen::Vector3i key(x, y, z);
        if (grid_.state(key) != VoxelState::occupied) continue;
        const Eigen::Vector3d c = grid_.centre_of(key);
        occupied.x_m.push_back(float(c.x()));
        occupied.y_m.push_back(float(c.y()));
        occupied.z_m.push_back(float(c.z()));
      }
    }
  }
  write_ply(dir / "metric_map_occupied.ply", occupied);
  const int scale = std::max(1, 1200 / std::max(dims.x(), dims.y()));
  write_color_png(dir / "metric_map_top.png", top_down_view(grid_, scale));
}

}  // namespace rescue
