#pragma once
// A dense 3D occupancy grid with OctoMap's probabilistic log-odds update, filled from depth
// frames the way the source study does it: the frame's endpoints are binned to voxels first
// (each touched once), then every endpoint voxel gets an exact voxel-by-voxel ray (3D DDA)
// from the camera; the voxels passed become free, the endpoints occupied, and within one
// frame occupied wins over free. The cost of a frame depends on the frame, not on the grid's
// size: per-voxel frame stamps replace any clearing of whole-grid buffers.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "engine/camera_intrinsics.hpp"
#include "engine/image.hpp"
#include "engine/pose.hpp"

namespace rescue {

// Thrown for a grid that does not fit its memory budget or a grid file that cannot be read.
class GridError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Voxel (i, j, k) covers origin + resolution * [i, i+1) x [j, j+1) x [k, k+1), world frame.
struct GridSpec {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  double resolution_m = 0.1;
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();  // voxels per axis
  size_t voxel_count() const { return size_t(dims.x()) * dims.y() * dims.z(); }
  bool operator==(const GridSpec&) const = default;
};

// OctoMap's defaults (probabilities; stored as log-odds).
struct OccupancyParams {
  double hit = 0.7;
  double miss = 0.4;
  double clamp_min = 0.1192;
  double clamp_max = 0.971;
  double threshold = 0.5;  // occupied when the probability is above it
};

struct InsertParams {
  double max_range_m = 3.5;  // endpoints farther than this are cut: no hit, free up to the cut
  // Rays clear free space only up to this distance from the camera. From a camera 0.4 m above
  // the floor a ray to a floor point 3 m away meets the floor at ~7 deg and grazes the floor's
  // voxels before its endpoint, marking them free; capping the cleared length removes most of
  // that artefact (README, "Metric map"). <= 0: clear up to the endpoint.
  double free_range_m = 2.5;
  // Rays stop clearing this far short of their endpoint. The floor just in front of the robot
  // is nearer than the sensor's minimum range, so it gets no hits, while rays to the floor a
  // little farther pass through its voxels' upper halves: without a margin the robot's own
  // path is carved free frame after frame (measured: two thirds of the floor voxels in view).
  // 0: clear up to the endpoint voxel (OctoMap's behaviour).
  double surface_margin_m = 0.15;
  // A ray clears a voxel only if it passes within this distance of the voxel's centre, in
  // voxels. A surface a centimetre below a voxel's top (the 0.339 m platform in a 0.25-0.35 m
  // voxel) leaves a thin slice of air that grazing rays cross; they would carve away a voxel
  // that is mostly solid. sqrt(3)/2 (0.87) or more clears every voxel passed (OctoMap's).
  double clear_radius_voxels = 0.45;
  // The same for a voxel the map calls occupied before the frame. Smaller, a surface seen in a
  // voxel is not erased by rays through its air part (a ray grazing a ramp's toe, passing
  // between a sitting victim's legs) while a ray through its core still clears it; but voxels
  // made occupied by depth noise stay too. Measured on the small arena's route (README, "Metric
  // map"): 0.2 takes the occupied voxels called free from 5 to 0 with exact depth, and costs
  // 6 points of precision with the Xtion's noise, so the default leaves it equal to the above.
  double occupied_clear_radius_voxels = 0.45;
  // Each endpoint voxel's ray is traced towards the first point seen in it (true) or towards
  // the voxel's centre (false: OctoMap's discretize mode), and so is each ray beyond the range.
  // A ray to a centre is off the real ray by up to 0.87 voxels and can cut through the solid
  // just before a sloped surface or past a ramp's side.
  bool trace_to_points = true;
};

enum class VoxelState : std::uint8_t { unknown = 0, free = 1, occupied = 2 };

struct InsertStats {
  size_t points = 0;                // pixels (or points) offered
  size_t skipped_invalid = 0;       // zero or non-finite depth
  size_t skipped_beyond_range = 0;  // cut at max range (they still cleared space)
  size_t skipped_outside_grid = 0;  // endpoint outside the grid's bounds
  size_t endpoint_voxels = 0;       // unique occupied voxels this frame
  size_t free_voxels = 0;           // unique free voxels this frame
  InsertStats& operator+=(const InsertStats& o);
};

struct VoxelCounts {
  size_t occupied = 0, free = 0, unknown = 0;
};

class OccupancyGrid {
 public:
  // Allocates the grid; throws GridError naming the sizes if it needs more than
  // memory_budget_bytes (the log-odds, stamp, hit height and hit count arrays: 14 bytes per
  // voxel).
  OccupancyGrid(const GridSpec& spec, const OccupancyParams& params,
                size_t memory_budget_bytes = size_t(1) << 30);

  // A grid over an axis-aligned box (world frame, m) with `margin_m` around it, aligned so
  // that planes at multiples of the resolution plus half a voxel (the arena's wall faces and
  // floor at z = 0) fall inside voxels rather than on their boundaries.
  static GridSpec spec_for_box(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m,
                               double resolution_m, double margin_m);

  // Inserts one depth frame seen from T_world_camera (optical frame).
  InsertStats insert_depth(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                           const Transform& T_world_camera, const InsertParams& params);
  // Inserts world-frame points seen from `origin_m`.
  InsertStats insert_points(const std::vector<Eigen::Vector3f>& points_world_m,
                            const Eigen::Vector3d& origin_m, const InsertParams& params);

  const GridSpec& spec() const { return spec_; }
  const OccupancyParams& params() const { return params_; }
  bool contains(const Eigen::Vector3i& key) const {
    return (key.array() >= 0).all() && (key.array() < spec_.dims.array()).all();
  }
  size_t index(const Eigen::Vector3i& key) const {
    return (size_t(key.z()) * spec_.dims.y() + key.y()) * spec_.dims.x() + key.x();
  }
  Eigen::Vector3i key_of(const Eigen::Vector3d& point_m) const;
  Eigen::Vector3d centre_of(const Eigen::Vector3i& key) const;
  Eigen::Vector3i key_of_index(size_t index) const {
    const size_t nx = size_t(spec_.dims.x()), ny = size_t(spec_.dims.y());
    return {int(index % nx), int(index / nx % ny), int(index / (nx * ny))};
  }
  VoxelState state(size_t index) const;
  VoxelState state(const Eigen::Vector3i& key) const { return state(index(key)); }
  // Log-odds of a voxel; NaN while unknown.
  float log_odds(size_t index) const { return log_odds_[index]; }
  // The mean height (world frame, m) of the points that fell in a voxel, one per frame (the
  // frame's first point in it); NaN for a voxel no point fell in. Where in its layer a surface
  // lies: a platform 1 cm under a layer's top reads 1 cm under it, not at the voxel's centre.
  double hit_height_m(size_t index) const {
    return spec_.origin_m.z() +
           spec_.resolution_m * (double(key_of_index(index).z()) + double(hit_z_[index]));
  }
  // How many frames' points hit_height_m averages (saturates at kMaxHitCount).
  std::uint16_t hit_count(size_t index) const { return hit_count_[index]; }
  static constexpr std::uint16_t kMaxHitCount = 65535;
  VoxelCounts counts() const;
  std::int64_t frames_inserted() const { return frames_; }
  // The bytes of the per-voxel arrays (what the memory budget counts).
  size_t memory_bytes() const {
    return log_odds_.size() * sizeof(float) + stamps_.size() * sizeof(std::uint32_t) +
           hit_z_.size() * sizeof(float) + hit_count_.size() * sizeof(std::uint16_t);
  }

  // The raw grid file (README documents the layout); written atomically.
  void save(const std::filesystem::path& path) const;
  // Loads a grid file; throws GridError for a missing, truncated or foreign file.
  static OccupancyGrid load(const std::filesystem::path& path,
                            size_t memory_budget_bytes = size_t(1) << 30);

 private:
  // Per-voxel stamps: the frame number in the high bits, this frame's flags in the low three.
  static constexpr std::uint32_t kEndpoint = 1, kFree = 2, kCut = 4, kFlagMask = 7;
  static constexpr std::uint32_t kStampStep = 8;
  void begin_frame();
  std::uint32_t flags_of(size_t index) const;   // this frame's flags of a voxel
  bool mark(size_t index, std::uint32_t flag);  // false if the flag was already set
  // Marks the voxel as this frame's endpoint; returns false if it already was.
  bool mark_endpoint(size_t index);
  // Adds the ray of a point beyond the maximum range (voxel coordinates), one per voxel.
  void add_cut_target(const Eigen::Vector3d& far_vox, const Eigen::Vector3d& origin_vox,
                      double max_range_vox);
  // How near a ray must pass to a voxel's centre to clear it (squared, voxels), by the voxel's
  // state before the frame (InsertParams' clear radii); no test when both clear every voxel.
  struct ClearRadii {
    bool test = false;
    double free_sq = 0, occupied_sq = 0;
    double limit_sq(float log_odds, float threshold) const {
      return log_odds >= threshold ? occupied_sq : free_sq;  // unknown (NaN) compares false
    }
  };
  // Clears the voxels from the origin towards `aim` (voxel units; a point in or the centre of
  // the target voxel), stopping `free_range_m` from the origin (<= 0: no cap) and `margin_m`
  // short of the aim, clearing
  // only voxels whose centre is within the clear radius of the ray; never clears the
  // target voxel itself, nor, with exclude_end_voxel, the voxel where the ray stops.
  void trace_free(const Eigen::Vector3d& origin_m, const Eigen::Vector3i& target,
                  const Eigen::Vector3d& aim, double free_range_m, double margin_m,
                  const ClearRadii& radii, bool exclude_end_voxel);
  // trace_free's walk for a segment whose both ends lie in the grid.
  void trace_inside(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                    const Eigen::Vector3i& from_key, const Eigen::Vector3i& end_key,
                    const Eigen::Vector3i& target, const Eigen::Vector3d& dir,
                    const ClearRadii& radii, bool exclude_end_voxel);
  // Traces this frame's endpoint rays and the rays cut at the maximum range.
  void trace_all(const Eigen::Vector3d& origin_m, const InsertParams& params);
  InsertStats finish_frame(InsertStats stats);

  GridSpec spec_;
  OccupancyParams params_;
  float hit_lo_, miss_lo_, min_lo_, max_lo_, threshold_lo_;
  std::vector<float> log_odds_;        // NaN = unknown
  std::vector<std::uint32_t> stamps_;  // see kStampStep
  std::vector<float> hit_z_;           // the hits' mean height above the voxel's bottom, voxels
  std::vector<std::uint16_t> hit_count_;
  std::uint32_t frame_stamp_ = 0;
  std::int64_t frames_ = 0;
  std::vector<std::uint32_t> endpoints_, free_;  // this frame's unique voxels (indices)
  std::vector<Eigen::Vector3i> endpoint_keys_;
  std::vector<Eigen::Vector3f> endpoint_points_;       // each endpoint voxel's first point (voxels)
  std::vector<Eigen::Vector3i> cut_keys_;              // this frame's voxels of rays beyond range
  std::vector<Eigen::Vector3f> cut_points_;            // where each of them aims (voxels)
  std::vector<std::int32_t> row_codes_, row_changes_;  // insert_depth's per-row scratch
};

// Visits the voxels a segment passes through, from the one holding `from` to the one holding
// `to`, in order (3D DDA, Amanatides & Woo). Ties step every tied axis at once, so a segment
// through an edge or corner visits no voxel it only touches. Coordinates in voxel units
// (voxel (i, j, k) covers [i, i+1) x ...). `visit` returns false to stop early.
template <typename Visit>
void traverse_voxels(const Eigen::Vector3d& from, const Eigen::Vector3d& to, Visit&& visit);

}  // namespace rescue

#include "mapping/voxel_traversal.inl"
