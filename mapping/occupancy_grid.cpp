#include "mapping/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "engine/atomic_file.hpp"
#include "engine/hash.hpp"
#include "mapping/depth_row.hpp"

namespace rescue {

namespace {

float logodds(double p) {
  return float(std::log(p / (1.0 - p)));
}

constexpr char kMagic[12] = {'R', 'E', 'S', 'C', 'U', 'E', 'G', 'R', 'I', 'D', '1', '\n'};
constexpr size_t kBytesPerVoxel =
    sizeof(float) + sizeof(std::uint32_t) + sizeof(float) + sizeof(std::uint16_t);
constexpr std::uint32_t kGridVersion = 2;  // 1: no hit heights

std::string megabytes(size_t bytes) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << double(bytes) / (1024.0 * 1024.0) << " MB";
  return s.str();
}

// True if the eight codes from `codes` all equal `code` (a loop the compiler vectorises).
bool same_code(const std::int32_t* codes, std::int32_t code) {
  int same = 0;
  for (int i = 0; i < 8; ++i) same += codes[i] == code;
  return same == 8;
}

}  // namespace

InsertStats& InsertStats::operator+=(const InsertStats& o) {
  points += o.points;
  skipped_invalid += o.skipped_invalid;
  skipped_beyond_range += o.skipped_beyond_range;
  skipped_outside_grid += o.skipped_outside_grid;
  endpoint_voxels += o.endpoint_voxels;
  free_voxels += o.free_voxels;
  return *this;
}

OccupancyGrid::OccupancyGrid(const GridSpec& spec, const OccupancyParams& params,
                             size_t memory_budget_bytes)
    : spec_(spec), params_(params) {
  if (!(spec.resolution_m > 0) || !std::isfinite(spec.resolution_m) ||
      !(spec.dims.array() > 0).all() || !spec.origin_m.allFinite()) {
    throw GridError("occupancy grid: expected a positive resolution and positive dimensions");
  }
  const double voxels = double(spec.dims.x()) * spec.dims.y() * spec.dims.z();
  if (voxels > double(kMaxCodedVoxels)) {
    std::ostringstream s;
    s << "occupancy grid: " << spec.dims.x() << " x " << spec.dims.y() << " x " << spec.dims.z()
      << " voxels is more than the " << kMaxCodedVoxels
      << " a grid can index (coarser resolution or a smaller box)";
    throw GridError(s.str());
  }
  const double bytes = voxels * kBytesPerVoxel;
  if (bytes > double(memory_budget_bytes)) {
    std::ostringstream s;
    s << "occupancy grid: " << spec.dims.x() << " x " << spec.dims.y() << " x " << spec.dims.z()
      << " voxels at " << spec.resolution_m << " m need "
      << megabytes(size_t(std::min(bytes, 1e18))) << ", over the memory budget of "
      << megabytes(memory_budget_bytes) << " (coarser resolution or a larger budget)";
    throw GridError(s.str());
  }
  hit_lo_ = logodds(params.hit);
  miss_lo_ = logodds(params.miss);
  min_lo_ = logodds(params.clamp_min);
  max_lo_ = logodds(params.clamp_max);
  threshold_lo_ = logodds(params.threshold);
  log_odds_.assign(spec.voxel_count(), std::numeric_limits<float>::quiet_NaN());
  stamps_.assign(spec.voxel_count(), 0);
  hit_z_.assign(spec.voxel_count(), std::numeric_limits<float>::quiet_NaN());
  hit_count_.assign(spec.voxel_count(), 0);
}

GridSpec OccupancyGrid::spec_for_box(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m,
                                     double resolution_m, double margin_m) {
  GridSpec spec;
  spec.resolution_m = resolution_m;
  const Eigen::Vector3d lo = min_m.array() - margin_m;
  // x, y boundaries at multiples of the resolution; z boundaries half a voxel off, so that
  // the floor plane z = 0 lies in the middle of a voxel layer.
  spec.origin_m.x() = std::floor(lo.x() / resolution_m) * resolution_m;
  spec.origin_m.y() = std::floor(lo.y() / resolution_m) * resolution_m;
  spec.origin_m.z() = (std::floor(lo.z() / resolution_m + 0.5) - 0.5) * resolution_m;
  const Eigen::Vector3d extent = (max_m.array() + margin_m) - spec.origin_m.array();
  for (int a = 0; a < 3; ++a) spec.dims[a] = std::max(1, int(std::ceil(extent[a] / resolution_m)));
  return spec;
}

Eigen::Vector3i OccupancyGrid::key_of(const Eigen::Vector3d& point_m) const {
  const Eigen::Vector3d v = (point_m - spec_.origin_m) / spec_.resolution_m;
  return {int(std::floor(v.x())), int(std::floor(v.y())), int(std::floor(v.z()))};
}

Eigen::Vector3d OccupancyGrid::centre_of(const Eigen::Vector3i& key) const {
  return spec_.origin_m + spec_.resolution_m * (key.cast<double>().array() + 0.5).matrix();
}

VoxelState OccupancyGrid::state(size_t index) const {
  const float lo = log_odds_[index];
  if (std::isnan(lo)) return VoxelState::unknown;
  return lo >= threshold_lo_ ? VoxelState::occupied : VoxelState::free;
}

VoxelCounts OccupancyGrid::counts() const {
  VoxelCounts c;
  for (size_t i = 0; i < log_odds_.size(); ++i) {
    switch (state(i)) {
      case VoxelState::occupied:
        ++c.occupied;
        break;
      case VoxelState::free:
        ++c.free;
        break;
      case VoxelState::unknown:
        ++c.unknown;
        break;
    }
  }
  return c;
}

void OccupancyGrid::begin_frame() {
  frame_stamp_ += kStampStep;
  endpoints_.clear();
  endpoint_keys_.clear();
  endpoint_points_.clear();
  cut_keys_.clear();
  cut_points_.clear();
  free_.clear();
}

std::uint32_t OccupancyGrid::flags_of(size_t index) const {
  const std::uint32_t stamp = stamps_[index];
  return (stamp & ~kFlagMask) == frame_stamp_ ? stamp & kFlagMask : 0u;
}

bool OccupancyGrid::mark(size_t index, std::uint32_t flag) {
  const std::uint32_t flags = flags_of(index);
  if (flags & flag) return false;
  stamps_[index] = frame_stamp_ | flags | flag;
  return true;
}

bool OccupancyGrid::mark_endpoint(size_t index) {
  if (!mark(index, kEndpoint)) return false;
  endpoints_.push_back(std::uint32_t(index));
  return true;
}

void OccupancyGrid::trace_free(const Eigen::Vector3d& origin_m, const Eigen::Vector3i& target,
                               const Eigen::Vector3d& aim, double free_range_m, double margin_m,
                               const ClearRadii& radii, bool exclude_end_voxel) {
  const double res = spec_.resolution_m;
  const Eigen::Vector3d from = (origin_m - spec_.origin_m) / res;
  const double length_m = (aim - from).norm() * res;
  double end_m = length_m - margin_m;
  if (free_range_m > 0) end_m = std::min(end_m, free_range_m);
  if (end_m <= 0) return;
  const Eigen::Vector3d to = from + (aim - from) * (end_m / length_m);
  const Eigen::Vector3i end_key(int(std::floor(to.x())), int(std::floor(to.y())),
                                int(std::floor(to.z())));
  const Eigen::Vector3d dir = (aim - from).normalized();
  const Eigen::Vector3i from_key(int(std::floor(from.x())), int(std::floor(from.y())),
                                 int(std::floor(from.z())));
  if (contains(from_key) && contains(end_key)) {
    // The grid is a box: a segment between two voxels inside it stays inside, so the walk
    // steps a linear index and needs no bounds test.
    trace_inside(from, to, from_key, end_key, target, dir, radii, exclude_end_voxel);
    return;
  }
  traverse_voxels(from, to, [&](const Eigen::Vector3i& key) {
    if (key == target || (exclude_end_voxel && key == end_key)) return false;
    if (!contains(key)) return true;
    const size_t i = index(key);
    if (flags_of(i) & (kEndpoint | kFree)) return true;
    if (radii.test) {
      const Eigen::Vector3d offset = key.cast<double>().array() + 0.5 - from.array();
      if (offset.cross(dir).squaredNorm() > radii.limit_sq(log_odds_[i], threshold_lo_)) {
        return true;
      }
    }
    mark(i, kFree);
    free_.push_back(std::uint32_t(i));
    return true;
  });
}

void OccupancyGrid::trace_inside(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                 const Eigen::Vector3i& from_key, const Eigen::Vector3i& end_key,
                                 const Eigen::Vector3i& target, const Eigen::Vector3d& dir,
                                 const ClearRadii& radii, bool exclude_end_voxel) {
  // traverse_voxels' walk (same steps and ties), with each axis also bounded by its own
  // count of boundaries, so rounding can never step past the end voxel's layer.
  const std::int64_t strides[3] = {1, spec_.dims.x(),
                                   std::int64_t(spec_.dims.x()) * spec_.dims.y()};
  const std::int64_t stop_a = contains(target) ? std::int64_t(index(target)) : -1;
  const std::int64_t stop_b = exclude_end_voxel ? std::int64_t(index(end_key)) : -1;
  const Eigen::Vector3d d = to - from;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t_max[3], t_delta[3], centre[3];
  std::int64_t step[3];
  int left[3];
  for (int a = 0; a < 3; ++a) {
    left[a] = std::abs(end_key[a] - from_key[a]);
    centre[a] = from_key[a] + 0.5 - from[a];  // the voxel centre relative to `from`
    if (d[a] > 0) {
      step[a] = 1;
      t_delta[a] = 1.0 / d[a];
      t_max[a] = (std::floor(from[a]) + 1.0 - from[a]) / d[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      t_delta[a] = -1.0 / d[a];
      t_max[a] = (from[a] - std::floor(from[a])) / -d[a];
    } else {
      step[a] = 0;
      t_delta[a] = kInf;
      t_max[a] = kInf;
    }
  }
  std::int64_t i = std::int64_t(index(from_key));
  int remaining = left[0] + left[1] + left[2];
  for (;;) {
    if (i == stop_a || i == stop_b) return;
    const std::uint32_t stamp = stamps_[size_t(i)];
    const std::uint32_t flags = (stamp & ~kFlagMask) == frame_stamp_ ? stamp & kFlagMask : 0u;
    if (!(flags & (kEndpoint | kFree))) {
      bool clear = true;
      if (radii.test) {
        const double cx = centre[1] * dir.z() - centre[2] * dir.y();
        const double cy = centre[2] * dir.x() - centre[0] * dir.z();
        const double cz = centre[0] * dir.y() - centre[1] * dir.x();
        clear = cx * cx + cy * cy + cz * cz <= radii.limit_sq(log_odds_[size_t(i)], threshold_lo_);
      }
      if (clear) {
        stamps_[size_t(i)] = frame_stamp_ | flags | kFree;
        free_.push_back(std::uint32_t(i));
      }
    }
    if (remaining == 0) return;
    const double t = std::min(t_max[0], std::min(t_max[1], t_max[2]));
    if (t > 1.0) return;  // rounding: the segment ends in the current voxel
    for (int a = 0; a < 3; ++a) {
      if (t_max[a] == t && left[a] > 0) {
        centre[a] += double(step[a]);
        i += step[a] * strides[a];
        t_max[a] += t_delta[a];
        --left[a];
        --remaining;
      }
    }
  }
}

void OccupancyGrid::add_cut_target(const Eigen::Vector3d& far_vox,
                                   const Eigen::Vector3d& origin_vox, double max_range_vox) {
  // The ray aims at the far point when it lies in the grid, else at the point where it is cut
  // (a far point may be anywhere, up to 1e30 m). Points in one voxel give one ray (as OctoMap's
  // discretize mode), aimed at the first of them; points outside the grid are few (it holds the
  // arena) and kept as they come.
  const Eigen::Vector3d dims = spec_.dims.cast<double>();
  const bool inside = (far_vox.array() >= 0.0).all() && (far_vox.array() < dims.array()).all();
  const Eigen::Vector3d p =
      inside
          ? far_vox
          : origin_vox + (far_vox - origin_vox) * (max_range_vox / (far_vox - origin_vox).norm());
  const Eigen::Vector3i key(int(std::floor(p.x())), int(std::floor(p.y())), int(std::floor(p.z())));
  if (contains(key) && !mark(index(key), kCut)) return;
  cut_keys_.push_back(key);
  cut_points_.push_back(p.cast<float>());
}

void OccupancyGrid::trace_all(const Eigen::Vector3d& origin_m, const InsertParams& params) {
  const auto aim = [&](const Eigen::Vector3i& key, const Eigen::Vector3f& point) {
    return params.trace_to_points ? Eigen::Vector3d(point.cast<double>())
                                  : Eigen::Vector3d(key.cast<double>().array() + 0.5);
  };
  ClearRadii radii;
  radii.test = std::min(params.clear_radius_voxels, params.occupied_clear_radius_voxels) < 0.8661;
  radii.free_sq = params.clear_radius_voxels * params.clear_radius_voxels;
  radii.occupied_sq = params.occupied_clear_radius_voxels * params.occupied_clear_radius_voxels;
  for (size_t e = 0; e < endpoint_keys_.size(); ++e) {
    trace_free(origin_m, endpoint_keys_[e], aim(endpoint_keys_[e], endpoint_points_[e]),
               params.free_range_m, params.surface_margin_m, radii, false);
  }
  // A ray beyond the maximum range holds no hit: it clears towards its point up to the cut, the
  // voxel holding the cut excluded (as OctoMap does), within the free-range cap.
  const bool capped = params.free_range_m > 0 && params.free_range_m < params.max_range_m;
  const double cut_range = capped ? params.free_range_m : params.max_range_m;
  for (size_t c = 0; c < cut_keys_.size(); ++c) {
    trace_free(origin_m, cut_keys_[c], aim(cut_keys_[c], cut_points_[c]), cut_range, 0.0, radii,
               !capped);
  }
}

InsertStats OccupancyGrid::finish_frame(InsertStats stats) {
  for (std::uint32_t i : free_) {
    const float lo = std::isnan(log_odds_[i]) ? 0.0f : log_odds_[i];
    log_odds_[i] = std::max(lo + miss_lo_, min_lo_);
  }
  for (size_t e = 0; e < endpoints_.size(); ++e) {
    const std::uint32_t i = endpoints_[e];
    const float lo = std::isnan(log_odds_[i]) ? 0.0f : log_odds_[i];
    log_odds_[i] = std::min(lo + hit_lo_, max_lo_);
    // The running mean of the frames' first points' heights in the voxel (voxel units).
    const float z = std::clamp(endpoint_points_[e].z() - float(endpoint_keys_[e].z()), 0.0f, 1.0f);
    if (hit_count_[i] < kMaxHitCount) ++hit_count_[i];
    hit_z_[i] = hit_count_[i] == 1 ? z : hit_z_[i] + (z - hit_z_[i]) / float(hit_count_[i]);
  }
  stats.endpoint_voxels = endpoints_.size();
  stats.free_voxels = free_.size();
  ++frames_;
  return stats;
}

InsertStats OccupancyGrid::insert_points(const std::vector<Eigen::Vector3f>& points_world_m,
                                         const Eigen::Vector3d& origin_m,
                                         const InsertParams& params) {
  begin_frame();
  InsertStats stats;
  for (const Eigen::Vector3f& pf : points_world_m) {
    ++stats.points;
    const Eigen::Vector3d p = pf.cast<double>();
    if (!p.allFinite()) {
      ++stats.skipped_invalid;
      continue;
    }
    const double range = (p - origin_m).norm();
    if (range > params.max_range_m) {
      ++stats.skipped_beyond_range;
      const double inv_res = 1.0 / spec_.resolution_m;
      add_cut_target((p - spec_.origin_m) * inv_res, (origin_m - spec_.origin_m) * inv_res,
                     params.max_range_m * inv_res);
      continue;
    }
    const Eigen::Vector3i key = key_of(p);
    if (!contains(key)) {
      ++stats.skipped_outside_grid;
      continue;
    }
    if (mark_endpoint(index(key))) {
      endpoint_keys_.push_back(key);
      endpoint_points_.push_back(((p - spec_.origin_m) / spec_.resolution_m).cast<float>());
    }
  }
  trace_all(origin_m, params);
  return finish_frame(stats);
}

InsertStats OccupancyGrid::insert_depth(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                        const Transform& T_world_camera,
                                        const InsertParams& params) {
  if (depth.width != intrinsics.width || depth.height != intrinsics.height) {
    throw std::invalid_argument("insert_depth: image size differs from the intrinsics");
  }
  if (depth.width > kMaxRowWidth) {
    throw std::invalid_argument("insert_depth: images wider than " + std::to_string(kMaxRowWidth) +
                                " pixels are not supported");
  }
  begin_frame();
  InsertStats stats;
  stats.points = depth.pixels.size();
  const Eigen::Vector3d origin = T_world_camera.translation();
  // Voxel coordinates of a pixel's point: p = t + z * (B_v + u * A), with A and B_v the
  // camera's ray through pixel (u, v) at unit depth, rotated into the grid and scaled to voxels.
  const double inv_res = 1.0 / spec_.resolution_m;
  const Eigen::Matrix3d R_vox = T_world_camera.linear() * inv_res;
  const Eigen::Vector3f t = ((origin - spec_.origin_m) * inv_res).cast<float>();
  const Eigen::Vector3f A = (R_vox.col(0) / intrinsics.fx).cast<float>();
  RowRays rays;
  rays.inv_fx = float(1.0 / intrinsics.fx);
  rays.ax = A.x(), rays.ay = A.y(), rays.az = A.z();
  rays.tx = t.x(), rays.ty = t.y(), rays.tz = t.z();
  rays.dims_x = float(spec_.dims.x()), rays.dims_y = float(spec_.dims.y());
  rays.dims_z = float(spec_.dims.z());
  rays.stride_y = spec_.dims.x(), rays.stride_z = spec_.dims.x() * spec_.dims.y();
  rays.voxel_count = std::int32_t(spec_.voxel_count());
  rays.max_range_sq = float(params.max_range_m * params.max_range_m);
  const int width = depth.width;
  row_codes_.resize(size_t(width));
  row_changes_.resize(size_t(width));
  for (int v = 0; v < depth.height; ++v) {
    const double ry = (v + 0.5 - intrinsics.cy) / intrinsics.fy;
    const double rx0 = (0.5 - intrinsics.cx) / intrinsics.fx;
    const Eigen::Vector3f B = (R_vox * Eigen::Vector3d(rx0, ry, 1.0)).cast<float>();
    rays.bx = B.x(), rays.by = B.y(), rays.bz = B.z();
    rays.rx0 = float(rx0);
    rays.ry_sq_plus_1 = float(ry * ry + 1.0);
    const float* row = depth.pixels.data() + size_t(v) * width;
    // Stage 1a: every pixel's voxel index or skip code, vectorised, with the skip counts.
    const std::int32_t* codes = row_codes_.data();
    const RowCounts counts = row_voxel_codes(rays, row, width, row_codes_.data());
    stats.skipped_invalid += size_t(counts.invalid);
    stats.skipped_outside_grid += size_t(counts.outside);
    stats.skipped_beyond_range += size_t(counts.beyond);
    // Stage 1b: only pixels whose code differs from the pixel before need work (neighbouring
    // pixels share voxels). Blocks of eight that continue the run are skipped; the others are
    // compacted without branches (the changes come too irregularly to predict).
    std::int32_t* changes = row_changes_.data();
    int n_changes = 0;
    std::int32_t previous = std::numeric_limits<std::int32_t>::min();  // no code equals it
    int u = 0;
    for (; u + 8 <= width; u += 8) {
      if (same_code(codes + u, previous)) continue;
      for (int i = u; i < u + 8; ++i) {
        changes[n_changes] = i;
        n_changes += codes[i] != previous;
        previous = codes[i];
      }
    }
    for (; u < width; ++u) {
      changes[n_changes] = u;
      n_changes += codes[u] != previous;
      previous = codes[u];
    }
    for (int k = 0; k < n_changes; ++k) {
      const int pixel = changes[k];
      const std::int32_t code = codes[pixel];
      if (code >= 0) {
        if (mark_endpoint(size_t(code))) {
          const std::int32_t x = code % rays.stride_y, y = (code / rays.stride_y) % spec_.dims.y();
          endpoint_keys_.emplace_back(x, y, code / rays.stride_z);
          const float z = row[pixel], fu = float(pixel);  // the voxel's first point
          endpoint_points_.emplace_back(rays.tx + z * (rays.bx + fu * rays.ax),
                                        rays.ty + z * (rays.by + fu * rays.ay),
                                        rays.tz + z * (rays.bz + fu * rays.az));
        }
      } else if (code <= kCodeBeyond) {
        const float z = row[pixel], fu = float(pixel);
        const Eigen::Vector3d far(rays.tx + z * (rays.bx + fu * rays.ax),
                                  rays.ty + z * (rays.by + fu * rays.ay),
                                  rays.tz + z * (rays.bz + fu * rays.az));
        add_cut_target(far, t.cast<double>(), params.max_range_m * inv_res);
      }
    }
  }
  trace_all(origin, params);
  return finish_frame(stats);
}

void OccupancyGrid::save(const std::filesystem::path& path) const {
  std::vector<std::byte> bytes;
  auto put = [&](const void* data, size_t size) {
    const auto* p = static_cast<const std::byte*>(data);
    bytes.insert(bytes.end(), p, p + size);
  };
  const std::uint32_t version = kGridVersion;
  put(kMagic, sizeof kMagic);
  put(&version, sizeof version);
  put(spec_.origin_m.data(), 3 * sizeof(double));
  put(&spec_.resolution_m, sizeof(double));
  put(spec_.dims.data(), 3 * sizeof(std::int32_t));
  const double probabilities[5] = {params_.hit, params_.miss, params_.clamp_min, params_.clamp_max,
                                   params_.threshold};
  put(probabilities, sizeof probabilities);
  put(&frames_, sizeof frames_);
  put(log_odds_.data(), log_odds_.size() * sizeof(float));
  put(hit_z_.data(), hit_z_.size() * sizeof(float));
  put(hit_count_.data(), hit_count_.size() * sizeof(std::uint16_t));
  std::uint64_t checksum = fnv1a(kFnvOffset, log_odds_.data(), log_odds_.size() * sizeof(float));
  checksum = fnv1a(checksum, hit_z_.data(), hit_z_.size() * sizeof(float));
  checksum = fnv1a(checksum, hit_count_.data(), hit_count_.size() * sizeof(std::uint16_t));
  put(&checksum, sizeof checksum);
  write_file_atomic(path, bytes);
}

OccupancyGrid OccupancyGrid::load(const std::filesystem::path& path, size_t memory_budget_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw GridError(path.string() + ": cannot read the file");
  const auto fail = [&](const std::string& what) -> GridError {
    return GridError(path.string() + ": " + what);
  };
  char magic[sizeof kMagic];
  std::uint32_t version = 0;
  GridSpec spec;
  double probabilities[5];
  std::int64_t frames = 0;
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    throw fail("not a rescue occupancy grid (bad magic bytes)");
  }
  in.read(reinterpret_cast<char*>(&version), sizeof version);
  if (!in || (version != 1 && version != kGridVersion)) {
    throw fail("unsupported grid version " + std::to_string(version) + " (expected 1 or " +
               std::to_string(kGridVersion) + ")");
  }
  in.read(reinterpret_cast<char*>(spec.origin_m.data()), 3 * sizeof(double));
  in.read(reinterpret_cast<char*>(&spec.resolution_m), sizeof(double));
  in.read(reinterpret_cast<char*>(spec.dims.data()), 3 * sizeof(std::int32_t));
  in.read(reinterpret_cast<char*>(probabilities), sizeof probabilities);
  in.read(reinterpret_cast<char*>(&frames), sizeof frames);
  if (!in) throw fail("truncated grid header");
  OccupancyParams params{probabilities[0], probabilities[1], probabilities[2], probabilities[3],
                         probabilities[4]};
  OccupancyGrid grid = [&] {
    try {
      return OccupancyGrid(spec, params, memory_budget_bytes);
    } catch (const GridError& e) {
      throw fail(e.what());
    }
  }();
  in.read(reinterpret_cast<char*>(grid.log_odds_.data()),
          std::streamsize(grid.log_odds_.size() * sizeof(float)));
  std::uint64_t expected =
      fnv1a(kFnvOffset, grid.log_odds_.data(), grid.log_odds_.size() * sizeof(float));
  if (version >= 2) {  // version 1 files have no hit heights: every voxel reads as never hit
    in.read(reinterpret_cast<char*>(grid.hit_z_.data()),
            std::streamsize(grid.hit_z_.size() * sizeof(float)));
    in.read(reinterpret_cast<char*>(grid.hit_count_.data()),
            std::streamsize(grid.hit_count_.size() * sizeof(std::uint16_t)));
    expected = fnv1a(expected, grid.hit_z_.data(), grid.hit_z_.size() * sizeof(float));
    expected =
        fnv1a(expected, grid.hit_count_.data(), grid.hit_count_.size() * sizeof(std::uint16_t));
  }
  std::uint64_t checksum = 0;
  in.read(reinterpret_cast<char*>(&checksum), sizeof checksum);
  if (!in) throw fail("truncated grid data (the file ends before its voxels do)");
  if (in.peek() != std::char_traits<char>::eof()) throw fail("trailing bytes after the grid");
  if (checksum != expected) throw fail("checksum mismatch (the file is damaged)");
  for (size_t i = 0; i < grid.hit_z_.size(); ++i) {
    // A height outside its voxel, or one with no hit counted, cannot come from save().
    const float z = grid.hit_z_[i];
    if ((grid.hit_count_[i] == 0) != std::isnan(z) || (!std::isnan(z) && !(z >= 0 && z <= 1))) {
      throw fail("voxel " + std::to_string(i) + ": hit height " + std::to_string(z) + " with " +
                 std::to_string(grid.hit_count_[i]) +
                 " hits (expected a height in [0, 1] voxels with hits, NaN without)");
    }
  }
  grid.frames_ = frames;
  return grid;
}

}  // namespace rescue
