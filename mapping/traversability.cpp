#include "mapping/traversability.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <stdexcept>

#include "engine/pose.hpp"
#include "perception/seg_dataset.hpp"

namespace rescue {

std::vector<Eigen::Vector2i> cell_disc(double radius_cells) {
  std::vector<Eigen::Vector2i> offsets;
  const int r = int(std::ceil(radius_cells));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy <= radius_cells * radius_cells + 1e-9) offsets.emplace_back(dx, dy);
    }
  }
  return offsets;
}

CellSpec cells_of(const GridSpec& grid) {
  CellSpec spec;
  spec.origin_m = grid.origin_m.head<2>();
  spec.resolution_m = grid.resolution_m;
  spec.dims = grid.dims.head<2>();
  return spec;
}

TraversabilityMap::TraversabilityMap(const CellSpec& spec, std::vector<CellKind> kind,
                                     std::vector<float> surface_z_m,
                                     const TraversabilityParams& params)
    : spec_(spec), params_(params), kind_(std::move(kind)), surface_z_(std::move(surface_z_m)) {
  if (kind_.size() != spec_.cell_count() || surface_z_.size() != spec_.cell_count()) {
    throw std::invalid_argument("TraversabilityMap: per-cell arrays differ from the cell count");
  }
  smooth_noise();
  if (params_.level_ramps_are_floor) relabel_level_ramps();
  update_margins();
}

int TraversabilityMap::level_neighbours(int x, int y, float z) const {
  int level = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const Eigen::Vector2i c(x + dx, y + dy);
      if ((dx || dy) && contains(c) && walkable(kind_[index(c)]) &&
          std::abs(surface_z_[index(c)] - z) <= params_.max_step_m) {
        ++level;
      }
    }
  }
  return level;
}

std::vector<float> TraversabilityMap::median_surface() const {
  std::vector<float> median(surface_z_);
  std::vector<float> around;
  for (int y = 0; y < spec_.dims.y(); ++y) {
    for (int x = 0; x < spec_.dims.x(); ++x) {
      if (!walkable(kind_[index({x, y})])) continue;
      around.clear();
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector2i c(x + dx, y + dy);
          if (contains(c) && walkable(kind_[index(c)])) around.push_back(surface_z_[index(c)]);
        }
      }
      if (around.size() < 5) continue;
      std::nth_element(around.begin(), around.begin() + long(around.size() / 2), around.end());
      median[index({x, y})] = around[around.size() / 2];
    }
  }
  return median;
}

void TraversabilityMap::smooth_noise() {
  const std::vector<float> median = median_surface();
  for (size_t i = 0; i < surface_z_.size(); ++i) {
    if (walkable(kind_[i]) && std::abs(surface_z_[i] - median[i]) > params_.max_step_m) {
      surface_z_[i] = median[i];
    }
  }
}

void TraversabilityMap::relabel_level_ramps() {
  constexpr int kSpan = 3;     // the 7 x 7 block
  constexpr int kPerSide = 3;  // at least, 2 or 3 cells off each way: filled on every side
  const double half_layer = 0.5 * spec_.resolution_m;
  std::vector<CellKind> kind = kind_;
  for (size_t i = 0; i < kind_.size(); ++i) {
    if (kind_[i] != CellKind::inclined_ramp || surface_z_[i] > params_.max_step_m) continue;
    const Eigen::Vector2i cell = cell_at(i);
    int walkable_cells = 0, off_layer = 0, east = 0, west = 0, north = 0, south = 0;
    for (int dy = -kSpan; dy <= kSpan; ++dy) {
      for (int dx = -kSpan; dx <= kSpan; ++dx) {
        const Eigen::Vector2i c(cell.x() + dx, cell.y() + dy);
        if (!contains(c) || !walkable(kind_[index(c)])) continue;
        ++walkable_cells;
        off_layer += std::abs(surface_z_[index(c)] - surface_z_[i]) > half_layer;
        east += dx >= 2, west += dx <= -2, north += dy >= 2, south += dy <= -2;
      }
    }
    if (std::min({east, west, north, south}) < kPerSide ||
        off_layer > params_.level_ramp_outliers * walkable_cells) {
      continue;
    }
    kind[i] = CellKind::floor;
  }
  kind_ = std::move(kind);
}

int TraversabilityMap::ramp_cells_round(size_t i) const {
  const Eigen::Vector2i c = cell_at(i);
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const Eigen::Vector2i q(c.x() + dx, c.y() + dy);
      n += contains(q) && kind_[index(q)] == CellKind::inclined_ramp;
    }
  }
  return n;
}

bool TraversabilityMap::at_drop(int x, int y, const std::vector<float>& median) const {
  const size_t i = index({x, y});
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2i c(x + dx[k], y + dy[k]);
    if (!contains(c)) continue;
    const size_t j = index(c);
    if (walkable(kind_[j])) {
      const double step = std::abs(median[i] - median[j]);
      if (step > params_.max_step_m) return true;
      const bool ramp_i = kind_[i] == CellKind::inclined_ramp,
                 ramp_j = kind_[j] == CellKind::inclined_ramp;
      const size_t ramp = ramp_i ? i : j, beside = ramp_i ? j : i;
      // With fitted_ramp_slopes, the ramp above the ground beside it, not a platform's top:
      // where a ramp's top row meets the platform the labels of the two interleave, and the
      // platform's surface (0.339 m, just under a voxel layer's edge) lies in either of two
      // layers, so a ramp cell there has platform cells a layer above or below it across the
      // slope. Taken for a side, one such pair's margins closed the large arena's corridor
      // bridge. Not without fitted slopes: there these margins kept goals off the small arena's
      // east ramp's top corner (measured, seeds 1-12: 2 runs of 12 met both targets with the
      // rule, 5 tipped over off the ramp's west side near its top; 7 of 12 without).
      const bool platform_top =
          params_.fitted_ramp_slopes &&
          (median[ramp] <= median[beside] ||
           (kind_[beside] == CellKind::flat_ramp && median[beside] > params_.max_step_m));
      if (params_.ramp_sides_are_drops && ramp_i != ramp_j && step > 0.5 * spec_.resolution_m &&
          !platform_top && ramp_cells_round(ramp) >= 6 && ramp_rises(ramp) &&
          !along_slope(ramp, Eigen::Vector2d(dx[k], dy[k]))) {
        return true;
      }
    } else if (kind_[j] == CellKind::unknown && median[i] > params_.max_step_m &&
               level_neighbours(c.x(), c.y(), median[i]) <= 4) {
      return true;  // the unseen ground below a raised surface's edge (not a hole in it)
    }
  }
  return false;
}

std::vector<std::uint8_t> TraversabilityMap::drops() const {
  std::vector<std::uint8_t> out(spec_.cell_count(), 0);
  const std::vector<float> median = median_surface();
  for (int y = 0; y < spec_.dims.y(); ++y) {
    for (int x = 0; x < spec_.dims.x(); ++x) {
      const size_t i = index({x, y});
      out[i] = walkable(kind_[i]) && at_drop(x, y, median);
    }
  }
  return out;
}

void TraversabilityMap::update_margins() {
  blocked_.assign(spec_.cell_count(), 0);
  const std::vector<std::uint8_t> drop = drops();
  const auto obstacle_disc = cell_disc(params_.robot_radius_m / spec_.resolution_m);
  const auto unknown_disc = cell_disc(params_.unknown_radius_m / spec_.resolution_m);
  const bool clearance = params_.clearance_cost_m > 0.0;
  const auto clearance_disc = cell_disc(params_.clearance_cost_m / spec_.resolution_m);
  clearance_.assign(clearance ? spec_.cell_count() : 0, float(params_.clearance_cost_m));
  for (int y = 0; y < spec_.dims.y(); ++y) {
    for (int x = 0; x < spec_.dims.x(); ++x) {
      const size_t i = index({x, y});
      // Obstacles and drops (a platform's or a ramp's side, from above or below) keep the
      // robot's body clear by its radius; unknown cells by unknown_radius_m.
      const std::vector<Eigen::Vector2i>* offsets = nullptr;
      if (!walkable(kind_[i])) {
        offsets = kind_[i] == CellKind::obstacle ? &obstacle_disc : &unknown_disc;
      } else if (drop[i]) {
        offsets = &obstacle_disc;
      } else {
        continue;
      }
      blocked_[i] = 1;
      for (const Eigen::Vector2i& d : *offsets) {
        const Eigen::Vector2i c(x + d.x(), y + d.y());
        if (contains(c)) blocked_[index(c)] = 1;
      }
      if (!clearance || offsets != &obstacle_disc) continue;
      for (const Eigen::Vector2i& d : clearance_disc) {
        const Eigen::Vector2i c(x + d.x(), y + d.y());
        if (!contains(c)) continue;
        float& near = clearance_[index(c)];
        near = std::min(near, float(spec_.resolution_m * d.cast<double>().norm()));
      }
    }
  }
  margins_stale_ = false;
}

double TraversabilityMap::clearance_at(const Eigen::Vector2d& p_m) const {
  const Eigen::Vector2i c = cell_of(p_m);
  return contains(c) ? double(clearance_m(index(c))) : 0.0;
}

double TraversabilityMap::segment_clearance_m(const Eigen::Vector2d& a_m,
                                              const Eigen::Vector2d& b_m) const {
  const double step = 0.25 * spec_.resolution_m;
  const int n = std::max(1, int(std::ceil((b_m - a_m).norm() / step)));
  double least = std::numeric_limits<double>::infinity();
  for (int s = 1; s <= n; ++s)
    least = std::min(least, clearance_at(a_m + (b_m - a_m) * (double(s) / n)));
  return least;
}

size_t farthest_leg_point(const TraversabilityMap& map, const Eigen::Vector2d& p_m,
                          const std::vector<Eigen::Vector2d>& path_m, size_t next,
                          double lookahead_m) {
  size_t best = path_m.size();
  double along = 0.0;
  double path_clearance = std::numeric_limits<double>::infinity();
  const bool keeps_clearance = map.params().clearance_cost_m > 0.0;  // else 0 everywhere
  for (size_t j = next; j < path_m.size(); ++j) {
    if (j > next) along += (path_m[j] - path_m[j - 1]).norm();
    if (along > lookahead_m) break;
    path_clearance = std::min(path_clearance, map.clearance_at(path_m[j]));
    if (!map.segment_drivable(p_m, path_m[j]) ||
        (keeps_clearance && j > next &&
         map.segment_clearance_m(p_m, path_m[j]) + 0.05 < path_clearance)) {
      if (best == path_m.size()) best = j;
      break;
    }
    best = j;
  }
  return best;
}

void TraversabilityMap::mark_driven(const std::vector<Eigen::Vector3d>& track_m, double radius_m) {
  const auto offsets = cell_disc(radius_m / spec_.resolution_m);
  for (const Eigen::Vector3d& p : track_m) {
    const Eigen::Vector2i c = cell_of(p.head<2>());
    for (const Eigen::Vector2i& d : offsets) {
      const Eigen::Vector2i q = c + d;
      if (!contains(q) || kind_[index(q)] != CellKind::unknown) continue;
      kind_[index(q)] = CellKind::floor;
      surface_z_[index(q)] = float(p.z());
      mark_unseen(index(q), kDriven);
    }
  }
  margins_stale_ = true;
}

std::vector<size_t> TraversabilityMap::floor_round(const Eigen::Vector3d& p_m,
                                                   double radius_m) const {
  const double step = 0.25 * spec_.resolution_m;
  const double reach = radius_m + 0.5;  // how far past the blind range a known cell may be
  std::vector<size_t> ray;
  std::vector<std::uint8_t> marked(spec_.cell_count(), 0);
  constexpr int kRays = 720;
  for (int k = 0; k < kRays; ++k) {
    const double a = 2.0 * M_PI * k / kRays;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    ray.clear();
    for (double r = 0.0; r <= reach; r += step) {
      const Eigen::Vector2i c = cell_of(p_m.head<2>() + r * dir);
      if (!contains(c)) break;
      const size_t i = index(c);
      if (kind_[i] == CellKind::unknown) {
        if (r <= radius_m && (ray.empty() || ray.back() != i)) ray.push_back(i);
        continue;
      }
      if (walkable(kind_[i]) && std::abs(surface_z_[i] - p_m.z()) <= params_.max_step_m) {
        for (const size_t j : ray) marked[j] = 1;
      }
      if (!(walkable(kind_[i]) && r <= radius_m)) break;  // the driven track: look past it
    }
  }
  std::vector<size_t> cells;
  for (size_t i = 0; i < marked.size(); ++i) {
    if (marked[i]) cells.push_back(i);
  }
  return cells;
}

void TraversabilityMap::assume_floor(const std::vector<size_t>& cells, double z_m) {
  for (const size_t i : cells) {
    if (i >= kind_.size() || kind_[i] != CellKind::unknown) continue;
    kind_[i] = CellKind::floor;
    surface_z_[i] = float(z_m);
    mark_unseen(i, kAssumed);
  }
  margins_stale_ = true;
}

void TraversabilityMap::mark_obstacle(const Eigen::Vector2d& p_m, double radius_m) {
  const Eigen::Vector2i c = cell_of(p_m);
  for (const Eigen::Vector2i& d : cell_disc(radius_m / spec_.resolution_m)) {
    if (!contains(c + d)) continue;
    kind_[index(c + d)] = CellKind::obstacle;
    if (!unseen_.empty()) unseen_[index(c + d)] = 0;
  }
  margins_stale_ = true;
}

TraversabilityMap TraversabilityMap::from_maps(const OccupancyGrid& grid,
                                               const std::vector<std::uint8_t>& voxel_classes,
                                               const TraversabilityParams& params) {
  const GridSpec& g = grid.spec();
  if (voxel_classes.size() != g.voxel_count()) {
    throw std::invalid_argument("TraversabilityMap::from_maps: one class per voxel expected");
  }
  const CellSpec spec = cells_of(g);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  std::vector<float> surface(spec.cell_count(), 0.0f);
  std::vector<CellKind> walk(spec.cell_count(), CellKind::unknown);  // the surface's own kind
  std::vector<std::uint8_t> band(spec.cell_count(), 0), wall(spec.cell_count(), 0);
  std::vector<int> layer_of(spec.cell_count(), -1);  // the surface's voxel layer
  const auto z_of = [&](int k) { return g.origin_m.z() + g.resolution_m * (k + 0.5); };
  // A surface's height in voxel (x, y, k): where its points lie, or the voxel's centre.
  const auto surface_in = [&](int x, int y, int k) {
    const size_t i = grid.index({x, y, k});
    return params.hit_height_surfaces && grid.hit_count(i) > 0 ? grid.hit_height_m(i) : z_of(k);
  };
  for (int y = 0; y < g.dims.y(); ++y) {
    for (int x = 0; x < g.dims.x(); ++x) {
      const size_t cell = size_t(y) * g.dims.x() + x;
      int top = -1;
      bool any_occupied = false;
      for (int k = 0; k < g.dims.z() && z_of(k) <= params.max_surface_m; ++k) {
        const size_t i = grid.index({x, y, k});
        if (grid.state(i) != VoxelState::occupied) continue;
        any_occupied = true;
        const std::uint8_t c = voxel_classes[i];
        if (c == std::uint8_t(SegClass::floor) || c == std::uint8_t(SegClass::inclined_ramp) ||
            c == std::uint8_t(SegClass::flat_ramp)) {
          top = k;
        }
      }
      if (top < 0) {
        // Occupied voxels with no walkable one below max_surface_m: a wall, a victim, or
        // something unclassified. Higher up (a wall top) only counts when something is low.
        for (int k = 0; k < g.dims.z() && !any_occupied; ++k) {
          any_occupied = z_of(k) <= params.clearance_m &&
                         grid.state(grid.index({x, y, k})) == VoxelState::occupied;
        }
        kind[cell] = any_occupied ? CellKind::obstacle : CellKind::unknown;
        continue;
      }
      surface[cell] = float(surface_in(x, y, top));
      layer_of[cell] = top;
      const std::uint8_t c = voxel_classes[grid.index({x, y, top})];
      kind[cell] = c == std::uint8_t(SegClass::floor)           ? CellKind::floor
                   : c == std::uint8_t(SegClass::inclined_ramp) ? CellKind::inclined_ramp
                                                                : CellKind::flat_ramp;
      walk[cell] = kind[cell];
      // Anything occupied above the surface within the robot's height is an obstacle.
      for (int k = top + 1; k < g.dims.z() && z_of(k) <= z_of(top) + params.clearance_m; ++k) {
        const size_t i = grid.index({x, y, k});
        band[cell] += grid.state(i) == VoxelState::occupied;
        wall[cell] |= grid.state(i) == VoxelState::occupied &&
                      voxel_classes[i] == std::uint8_t(SegClass::wall);
      }
      if (band[cell] > 0) kind[cell] = CellKind::obstacle;
    }
  }
  // Depth noise leaves single occupied voxels above the floor: an obstacle cell resting on a
  // surface with one such voxel, no wall voxel and no obstacle beside it is taken for noise.
  // And the network mislabels single voxels of a surface (a wall voxel on a platform's top):
  // a column whose only occupied voxel lies in the layer of the surfaces of at least 6 of its
  // 8 neighbours is taken for that surface.
  std::vector<CellKind> filtered = kind;
  const double reach = params.max_surface_m + params.clearance_m;
  for (int y = 1; y + 1 < g.dims.y(); ++y) {
    for (int x = 1; x + 1 < g.dims.x(); ++x) {
      const size_t cell = size_t(y) * g.dims.x() + x;
      if (kind[cell] != CellKind::obstacle || walk[cell] != CellKind::unknown) continue;
      int layer = -1, count = 0;
      for (int k = 0; k < g.dims.z() && z_of(k) <= reach && count < 2; ++k) {
        if (grid.state(grid.index({x, y, k})) == VoxelState::occupied) layer = k, ++count;
      }
      if (count != 1) continue;
      int flush = 0, votes[3] = {};  // floor, inclined_ramp, flat_ramp
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const size_t n = size_t(y + dy) * g.dims.x() + size_t(x + dx);
          if ((dx || dy) && walk[n] != CellKind::unknown && layer_of[n] == layer) {
            ++flush;
            ++votes[int(walk[n]) - int(CellKind::floor)];
          }
        }
      }
      if (flush < 6) continue;
      const int best = int(std::max_element(votes, votes + 3) - votes);
      filtered[cell] = CellKind(int(CellKind::floor) + best);
      surface[cell] = float(surface_in(x, y, layer));
    }
  }
  for (int y = 0; y < g.dims.y(); ++y) {
    for (int x = 0; x < g.dims.x(); ++x) {
      const size_t cell = size_t(y) * g.dims.x() + x;
      if (kind[cell] != CellKind::obstacle || band[cell] != 1 || wall[cell] ||
          walk[cell] == CellKind::unknown) {
        continue;
      }
      bool alone = true;
      for (int dy = -1; dy <= 1 && alone; ++dy) {
        for (int dx = -1; dx <= 1 && alone; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if ((dx || dy) && nx >= 0 && ny >= 0 && nx < g.dims.x() && ny < g.dims.y()) {
            alone = kind[size_t(ny) * g.dims.x() + nx] != CellKind::obstacle;
          }
        }
      }
      if (alone) filtered[cell] = walk[cell];
    }
  }
  // A column with nothing occupied between two walkable cells, west and east or south and
  // north, within a step of each other is a crack in the view, not a gap in the ground: rays
  // grazing a surface that falls away (a ramp's top seen from the platform past it) clear its
  // voxels without a hit. Unfilled, the one-cell strip at the top of the large arena's
  // corridor bridge's down ramp closed the way off its platform; a 0.1 m crack is nothing to
  // the P3-AT's 0.22 m wheels. It takes their mean height, and the inclined ramp's kind when
  // either is one (its rules are the stricter), else the lower one's.
  const std::vector<CellKind> before = filtered;
  for (int y = 1; y + 1 < g.dims.y(); ++y) {
    for (int x = 1; x + 1 < g.dims.x(); ++x) {
      const size_t cell = size_t(y) * g.dims.x() + x;
      if (before[cell] != CellKind::unknown) continue;
      for (const size_t apart : {size_t(1), size_t(g.dims.x())}) {
        const size_t a = cell - apart, b = cell + apart;
        if (!walkable(before[a]) || !walkable(before[b]) ||
            std::abs(surface[a] - surface[b]) > params.max_step_m) {
          continue;
        }
        const size_t low = surface[a] <= surface[b] ? a : b;
        filtered[cell] =
            before[a] == CellKind::inclined_ramp || before[b] == CellKind::inclined_ramp
                ? CellKind::inclined_ramp
                : before[low];
        surface[cell] = 0.5f * (surface[a] + surface[b]);
        break;
      }
    }
  }
  return TraversabilityMap(spec, std::move(filtered), std::move(surface), params);
}

Eigen::Vector2i TraversabilityMap::cell_of(const Eigen::Vector2d& p_m) const {
  const Eigen::Vector2d v = (p_m - spec_.origin_m) / spec_.resolution_m;
  return {int(std::floor(v.x())), int(std::floor(v.y()))};
}

Eigen::Vector2d TraversabilityMap::centre_of(const Eigen::Vector2i& cell) const {
  return spec_.origin_m + spec_.resolution_m * (cell.cast<double>().array() + 0.5).matrix();
}

bool TraversabilityMap::free_at(const Eigen::Vector2d& p_m) const {
  const Eigen::Vector2i c = cell_of(p_m);
  return contains(c) && free(index(c));
}

CellKind TraversabilityMap::kind_at(const Eigen::Vector2d& p_m) const {
  const Eigen::Vector2i c = cell_of(p_m);
  return contains(c) ? kind_[index(c)] : CellKind::unknown;
}

bool TraversabilityMap::step_ok(size_t a, size_t b) const {
  return std::abs(surface_z_[a] - surface_z_[b]) <= params_.max_step_m;
}

bool TraversabilityMap::level_across(size_t i, const Eigen::Vector2d& offset_m) const {
  const Eigen::Vector2d c = centre_of(i);
  for (const double side : {1.0, -1.0}) {
    const Eigen::Vector2i q = cell_of(c + side * offset_m);
    if (!contains(q)) continue;
    const size_t j = index(q);
    if (kind_[j] == CellKind::obstacle) return false;
    if (walkable(kind_[j]) && !step_ok(i, j)) return false;
  }
  return true;
}

bool TraversabilityMap::along_slope(size_t i, const Eigen::Vector2d& move) const {
  if (kind_[i] != CellKind::inclined_ramp) return true;
  // Level ground the network took for a ramp (a platform's top often is): any direction.
  if (params_.fitted_ramp_slopes && !ramp_rises(i)) return true;
  const Eigen::Vector2d g = slope_of(i);
  // Fitted, a slope under half a layer over 0.6 m is level too (a 15.8 deg ramp rises 0.17 m,
  // a half ramp 0.09 m): past a ramp's top, where the platform's edge is labelled ramp, the
  // fitted plane tilts a few centimetres whichever way the layers' ragged edges tilt it, and
  // taking only the move nearest that closed the way onto the platform.
  if (params_.fitted_ramp_slopes && g.norm() < 0.5 * spec_.resolution_m) return true;
  if (g.norm() < 1e-6) return false;  // a ramp cell whose slope cannot be told: not driven
  const double cos_angle = std::abs(g.dot(move)) / (g.norm() * move.norm());
  // Fitted, only the move nearest the slope: a diagonal step on a ramp turns the robot there, and
  // a skid-steer robot turning on a slope slides down it (the small arena, seed 3: it fell over
  // the platform's edge 0.54 m from where its odometry put it).
  return cos_angle >= std::cos(deg_to_rad(params_.fitted_ramp_slopes ? 22.5 : 30.0));
}

bool TraversabilityMap::ramp_rises(size_t i) const {
  if (kind_[i] != CellKind::inclined_ramp) return false;
  const double half_layer = 0.5 * spec_.resolution_m;
  if (!params_.fitted_ramp_slopes) return slope_of(i).norm() > half_layer;
  const Eigen::Vector2i cell = cell_at(i);
  float low = surface_z_[i], high = surface_z_[i];
  for (int dy = -3; dy <= 3; ++dy) {
    for (int dx = -3; dx <= 3; ++dx) {
      const Eigen::Vector2i c(cell.x() + dx, cell.y() + dy);
      if (!contains(c) || kind_[index(c)] != kind_[i]) continue;
      low = std::min(low, surface_z_[index(c)]);
      high = std::max(high, surface_z_[index(c)]);
    }
  }
  return high - low > half_layer;
}

Eigen::Vector2d TraversabilityMap::slope_of(size_t i) const {
  const Eigen::Vector2i cell = cell_at(i);
  constexpr int kSpan = 3;
  if (!params_.fitted_ramp_slopes) {
    // The difference of the walkable cells 3 either way (0.6 m: the voxel layers of a 15.8
    // deg ramp step every 0.36 m).
    const int x = cell.x(), y = cell.y();
    const auto height = [&](int u, int v, float& z) {
      const Eigen::Vector2i c(u, v);
      if (!contains(c) || !walkable(kind_[index(c)])) return false;
      z = surface_z_[index(c)];
      return true;
    };
    float a = 0, b = 0, c = 0, d = 0;
    const double gx = height(x + kSpan, y, a) && height(x - kSpan, y, b) ? double(a - b) : 0.0;
    const double gy = height(x, y + kSpan, c) && height(x, y - kSpan, d) ? double(c - d) : 0.0;
    return {gx, gy};
  }
  // The plane fitted (least squares) to the cells of i's kind within 3 cells either way
  // (7 x 7): the layers' edges run a cell or two ragged, and the difference above turns 45 deg
  // wherever one of its two cells sits across an edge. Cells of i's kind only: the floor beside
  // a ramp's side would tilt the plane across the ramp.
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
  for (int dy = -kSpan; dy <= kSpan; ++dy) {
    for (int dx = -kSpan; dx <= kSpan; ++dx) {
      const Eigen::Vector2i c(cell.x() + dx, cell.y() + dy);
      if (!contains(c) || kind_[index(c)] != kind_[i]) continue;
      const double z = surface_z_[index(c)];
      n += 1, sx += dx, sy += dy, sz += z;
      sxx += dx * dx, sxy += dx * dy, syy += dy * dy, sxz += dx * z, syz += dy * z;
    }
  }
  if (n < 3) return Eigen::Vector2d::Zero();
  // Centred sums: the plane's gradient solves [cxx cxy; cxy cyy] g = [cxz; cyz].
  const double cxx = sxx - sx * sx / n, cxy = sxy - sx * sy / n, cyy = syy - sy * sy / n;
  const double cxz = sxz - sx * sz / n, cyz = syz - sy * sz / n;
  const double det = cxx * cyy - cxy * cxy;
  if (det < 1e-9 * std::max(1.0, cxx * cyy)) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d per_cell((cyy * cxz - cxy * cyz) / det, (cxx * cyz - cxy * cxz) / det);
  return 2.0 * kSpan * per_cell;  // the rise over 3 cells either way, as above
}

bool TraversabilityMap::level_round(size_t i) const {
  const double h = params_.half_track_m, d = h / std::sqrt(2.0);
  return level_across(i, {h, 0.0}) && level_across(i, {0.0, h}) && level_across(i, {d, d}) &&
         level_across(i, {d, -d});
}

bool TraversabilityMap::segment_free(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m) const {
  const double length = (b_m - a_m).norm();
  const int n = std::max(1, int(std::ceil(length / (0.25 * spec_.resolution_m))));
  size_t previous = std::numeric_limits<size_t>::max();
  for (int s = 0; s <= n; ++s) {
    const Eigen::Vector2i c = cell_of(a_m + (b_m - a_m) * (double(s) / n));
    if (!contains(c)) return false;
    const size_t i = index(c);
    if (!free(i)) return false;
    if (previous != std::numeric_limits<size_t>::max() && i != previous && !step_ok(previous, i)) {
      return false;
    }
    previous = i;
  }
  return true;
}

template <typename Visit>
void TraversabilityMap::for_each_move(size_t i, Visit&& visit) const {
  const Eigen::Vector2i cell = cell_at(i);
  const int x = cell.x(), y = cell.y();
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const Eigen::Vector2i c(x + dx, y + dy);
      if ((dx == 0 && dy == 0) || !contains(c)) continue;
      const size_t j = index(c);
      if (blocked_[j] || !step_ok(i, j)) continue;
      // No cutting corners: a diagonal move needs both cells beside it.
      const bool diagonal = dx != 0 && dy != 0;
      if (diagonal && (blocked_[index({x + dx, y})] || blocked_[index({x, y + dy})])) continue;
      if (params_.level_wheels_on_paths &&
          (!level_across(j, Eigen::Vector2d(-dy, dx).normalized() * params_.half_track_m) ||
           !along_slope(j, Eigen::Vector2d(dx, dy)) || !along_slope(i, Eigen::Vector2d(dx, dy)))) {
        continue;
      }
      double length = spec_.resolution_m * (diagonal ? std::sqrt(2.0) : 1.0);
      if (!clearance_.empty()) {
        length *= 1.0 + params_.clearance_cost_weight *
                            (1.0 - double(clearance_[j]) / params_.clearance_cost_m);
      }
      if (kind_[j] == CellKind::inclined_ramp) length *= params_.ramp_cost_factor;
      visit(j, length);
    }
  }
}

bool TraversabilityMap::segment_drivable(const Eigen::Vector2d& a_m,
                                         const Eigen::Vector2d& b_m) const {
  if (!segment_free(a_m, b_m)) return false;
  const Eigen::Vector2d d = b_m - a_m;
  const double length = d.norm();
  if (length < 1e-9) return true;
  const Eigen::Vector2d side = Eigen::Vector2d(-d.y(), d.x()) / length * params_.half_track_m;
  const int n = std::max(1, int(std::ceil(length / (0.25 * spec_.resolution_m))));
  constexpr size_t kNone = std::numeric_limits<size_t>::max();
  size_t previous[2] = {kNone, kNone};
  size_t previous_centre = kNone;
  for (int s = 0; s <= n; ++s) {
    const Eigen::Vector2d p = a_m + d * (double(s) / n);
    // With level wheels, a straight leg over an inclined ramp runs up or down it as a path's
    // moves do: a leg from the ramp's foot to a point past its top cut across it diagonally,
    // the robot rolled 12 deg, and its tilt reflex backed it off the ramp's side (the small
    // arena, 2 of 12 explorations).
    const size_t centre = index(cell_of(p));  // segment_free: inside the map
    if (params_.level_wheels_on_paths && centre != previous_centre && !along_slope(centre, d)) {
      return false;
    }
    previous_centre = centre;
    size_t wheel[2];
    for (int w = 0; w < 2; ++w) {
      const Eigen::Vector2i c =
          cell_of(w == 0 ? Eigen::Vector2d(p + side) : Eigen::Vector2d(p - side));
      // A wheel over an unknown cell (ground the camera has not seen beside a wall, or beyond
      // the map) carries no height to compare; one over an obstacle cannot be. (Refusing
      // unknown cells under the wheels too split the graphs of generated arenas: the ground
      // beside walls and raised surfaces is often unseen.)
      wheel[w] = contains(c) ? index(c) : kNone;
      if (wheel[w] != kNone && kind_[wheel[w]] == CellKind::obstacle) return false;
      if (wheel[w] == kNone || kind_[wheel[w]] == CellKind::unknown) {
        wheel[w] = kNone;
        continue;
      }
      if (previous[w] != kNone && previous[w] != wheel[w] && !step_ok(previous[w], wheel[w])) {
        return false;
      }
      previous[w] = wheel[w];
    }
    if (wheel[0] != kNone && wheel[1] != kNone && !step_ok(wheel[0], wheel[1])) return false;
  }
  return true;
}

template <typename Stop>
size_t TraversabilityMap::dijkstra(const std::vector<size_t>& sources, std::vector<double>& dist,
                                   std::vector<size_t>& previous, Stop&& stop) const {
  constexpr size_t kNone = std::numeric_limits<size_t>::max();
  blocked();  // throws when marked since the last update_margins()
  dist.assign(spec_.cell_count(), std::numeric_limits<double>::infinity());
  previous.assign(spec_.cell_count(), kNone);
  using Item = std::pair<double, size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (const size_t s : sources) {
    if (s < dist.size() && free(s) && dist[s] > 0.0) dist[s] = 0.0, queue.push({0.0, s});
  }
  while (!queue.empty()) {
    // Plain copies, not a structured binding: clang 14 (the fuzz build) cannot capture one.
    const double d = queue.top().first;
    const size_t i = queue.top().second;
    queue.pop();
    if (d > dist[i]) continue;
    if (stop(i)) return i;
    for_each_move(i, [&](size_t j, double step_m) {
      if (d + step_m < dist[j]) {
        dist[j] = d + step_m;
        previous[j] = i;
        queue.push({dist[j], j});
      }
    });
  }
  return kNone;
}

std::vector<size_t> TraversabilityMap::path_between(const std::vector<size_t>& sources,
                                                    const std::vector<std::uint8_t>& target,
                                                    double* length_m, double max_length_m) const {
  constexpr size_t kNone = std::numeric_limits<size_t>::max();
  std::vector<double> dist;
  std::vector<size_t> previous;
  const size_t end = dijkstra(sources, dist, previous,
                              [&](size_t i) { return target[i] != 0 || dist[i] > max_length_m; });
  if (end == kNone || !target[end] || dist[end] > max_length_m) return {};
  std::vector<size_t> path;
  for (size_t c = end; c != kNone; c = previous[c]) path.push_back(c);
  std::reverse(path.begin(), path.end());
  if (length_m) *length_m = dist[end];
  return path;
}

std::vector<double> TraversabilityMap::distances_from(const std::vector<size_t>& sources,
                                                      std::vector<size_t>* previous) const {
  std::vector<double> dist;
  std::vector<size_t> before;
  dijkstra(sources, dist, before, [](size_t) { return false; });
  if (previous) *previous = std::move(before);
  return dist;
}

std::vector<double> TraversabilityMap::costs_to(size_t source,
                                                const std::vector<size_t>& targets) const {
  std::vector<std::uint8_t> wanted(spec_.cell_count(), 0);
  size_t left = 0;
  for (const size_t t : targets) {
    if (t < wanted.size() && !wanted[t]) wanted[t] = 1, ++left;
  }
  std::vector<double> dist;
  std::vector<size_t> previous;
  dijkstra({source}, dist, previous, [&](size_t i) { return wanted[i] && --left == 0; });
  std::vector<double> costs;
  for (const size_t t : targets) {
    costs.push_back(t < dist.size() ? dist[t] : std::numeric_limits<double>::infinity());
  }
  return costs;
}

double TraversabilityMap::shortest_path_m(const Eigen::Vector2d& a_m,
                                          const Eigen::Vector2d& b_m) const {
  const Eigen::Vector2i a = cell_of(a_m), b = cell_of(b_m);
  if (!contains(a) || !contains(b) || !free(index(a)) || !free(index(b))) return -1.0;
  std::vector<std::uint8_t> target(spec_.cell_count(), 0);
  target[index(b)] = 1;
  double length = -1.0;
  return path_between({index(a)}, target, &length).empty() ? -1.0 : length;
}

std::vector<std::uint8_t> TraversabilityMap::reachable_from(const Eigen::Vector2d& p_m) const {
  std::vector<std::uint8_t> reached(spec_.cell_count(), 0);
  const Eigen::Vector2i a = cell_of(p_m);
  if (!contains(a) || !free(index(a))) return reached;
  std::deque<size_t> queue{index(a)};
  reached[index(a)] = 1;
  while (!queue.empty()) {
    const size_t i = queue.front();
    queue.pop_front();
    for_each_move(i, [&](size_t j, double) {
      if (!reached[j]) reached[j] = 1, queue.push_back(j);
    });
  }
  return reached;
}

bool TraversabilityMap::nearest_free(const Eigen::Vector2d& p_m, double max_distance_m,
                                     Eigen::Vector2d& out_m) const {
  const Eigen::Vector2i a = cell_of(p_m);
  const int r = int(std::ceil(max_distance_m / spec_.resolution_m));
  double best = std::numeric_limits<double>::infinity();
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const Eigen::Vector2i c(a.x() + dx, a.y() + dy);
      if (!contains(c) || !free(index(c))) continue;
      const double d = (centre_of(c) - p_m).norm();
      if (d <= max_distance_m && d < best) best = d, out_m = centre_of(c);
    }
  }
  return std::isfinite(best);
}

double TraversabilityMap::known_area_m2() const {
  size_t known = 0;
  for (size_t i = 0; i < kind_.size(); ++i) known += kind_[i] != CellKind::unknown && !unseen(i);
  return double(known) * spec_.resolution_m * spec_.resolution_m;
}

}  // namespace rescue
