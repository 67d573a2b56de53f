#include "mapping/frontiers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rescue {

namespace {

// True when no obstacle cell lies on the straight line between two cell centres (the camera
// at a would see b, walls being the only thing the map knows to hide the ground).
bool in_sight(const TraversabilityMap& map, const Eigen::Vector2d& a_m,
              const Eigen::Vector2d& b_m) {
  const double step = 0.5 * map.spec().resolution_m;
  const int n = std::max(1, int(std::ceil((b_m - a_m).norm() / step)));
  for (int s = 1; s < n; ++s) {
    const Eigen::Vector2i c = map.cell_of(a_m + (b_m - a_m) * (double(s) / n));
    if (map.contains(c) && map.kind(map.index(c)) == CellKind::obstacle) return false;
  }
  return true;
}

}  // namespace

// What find_frontiers marks a cell: not a frontier, one at the unknown's edge, one of the map's
// assumed ground (FrontierParams::assumed_is_frontier), or already clustered.
constexpr std::uint8_t kNotFrontier = 0, kEdgeFrontier = 1, kAssumedFrontier = 2, kClustered = 3;

std::vector<FrontierCluster> find_frontiers(const TraversabilityMap& map,
                                            const FrontierParams& params,
                                            const std::vector<std::uint8_t>* ignore) {
  const CellSpec& spec = map.spec();
  const int nx = spec.dims.x(), ny = spec.dims.y();
  std::vector<std::uint8_t> frontier(spec.cell_count(), kNotFrontier);
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const size_t i = map.index({x, y});
      if (!walkable(map.kind(i)) || (ignore && (*ignore)[i])) continue;
      if (params.assumed_is_frontier && map.assumed(i)) {
        frontier[i] = kAssumedFrontier;
        continue;
      }
      static const int kSides[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      for (const auto& d : kSides) {
        const Eigen::Vector2i c(x + d[0], y + d[1]);
        if (map.contains(c) && map.kind(map.index(c)) == CellKind::unknown) {
          frontier[i] = kEdgeFrontier;
          break;
        }
      }
    }
  }
  std::vector<FrontierCluster> clusters;
  std::vector<size_t> stack;
  for (size_t start = 0; start < frontier.size(); ++start) {
    // Assumed ground and the edge of the unknown make clusters of their own: one cluster of
    // both, looked at from the assumed side and given up, took the unknown's edge with it. The
    // generated arena 3004 (session 24, seeds 1-4, on the plane floor with the wall matcher,
    // the height anchor and the level-ramp rule): all four explorations ended `explored` with
    // 0.70-0.73 of the floor and 2-3 of its 4 victims, its south half unseen; apart, 0.75-0.90
    // and 4 of 4 each.
    const std::uint8_t type = frontier[start];
    if (type != kEdgeFrontier && type != kAssumedFrontier) continue;
    FrontierCluster cluster;
    frontier[start] = kClustered;
    stack.assign(1, start);
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      cluster.cells.push_back(i);
      const Eigen::Vector2i c = map.cell_at(i);
      sum += map.centre_of(c);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector2i q(c.x() + dx, c.y() + dy);
          if (!map.contains(q) || frontier[map.index(q)] != type) continue;
          frontier[map.index(q)] = kClustered;
          stack.push_back(map.index(q));
        }
      }
    }
    if (int(cluster.cells.size()) < params.min_cluster_cells) continue;
    std::sort(cluster.cells.begin(), cluster.cells.end());
    cluster.centroid_m = sum / double(cluster.cells.size());
    cluster.look_at_m = cluster.centroid_m;
    clusters.push_back(std::move(cluster));
  }
  return clusters;
}

void score_frontiers(const TraversabilityMap& map, const std::vector<double>& distance_m,
                     const FrontierParams& params, std::vector<FrontierCluster>& clusters) {
  const CellSpec& spec = map.spec();
  const double r_min = params.view_min_m / spec.resolution_m;
  const double r_max = params.view_max_m / spec.resolution_m;
  std::vector<Eigen::Vector2i> ring;
  const int r = int(std::ceil(r_max));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const double d2 = dx * dx + dy * dy;
      if (d2 >= r_min * r_min && d2 <= r_max * r_max) ring.emplace_back(dx, dy);
    }
  }
  // Cells within goal_ramp_clearance_m of a rising inclined-ramp cell, in whole cells (0.45 m:
  // 4 cells, so 0.4 m centre to centre).
  std::vector<std::uint8_t> near_ramp(spec.cell_count(), 0);
  const int reach = int(std::floor(params.goal_ramp_clearance_m / spec.resolution_m + 1e-9));
  const std::vector<Eigen::Vector2i> round = cell_disc(reach);
  for (size_t i = 0; reach > 0 && i < near_ramp.size(); ++i) {
    if (!map.ramp_rises(i)) continue;
    for (const Eigen::Vector2i& d : round) {
      const Eigen::Vector2i q = map.cell_at(i) + d;
      if (map.contains(q)) near_ramp[map.index(q)] = 1;
    }
  }
  for (FrontierCluster& cluster : clusters) {
    cluster.goal_cell = SIZE_MAX;
    cluster.score = 0.0;
    double best = std::numeric_limits<double>::infinity();
    // At most about 60 of a long cluster's cells are tried: neighbouring cells share goals.
    const size_t stride = std::max<size_t>(1, cluster.cells.size() / 60);
    for (size_t k = 0; k < cluster.cells.size(); k += stride) {
      const size_t f = cluster.cells[k];
      const Eigen::Vector2i fc = map.cell_at(f);
      const Eigen::Vector2d f_m = map.centre_of(fc);
      for (const Eigen::Vector2i& d : ring) {
        const Eigen::Vector2i g = fc + d;
        if (!map.contains(g)) continue;
        const size_t gi = map.index(g);
        // Not on or beside an inclined ramp: the robot turns in place at its goal, and on a
        // slope it slides (goal_ramp_clearance_m).
        if (!(distance_m[gi] < best) || !map.free(gi) || map.kind(gi) == CellKind::inclined_ramp ||
            !map.level_round(gi) || near_ramp[gi]) {
          continue;
        }
        // Unseen ground is looked at from seen ground: from within it the camera looks out,
        // and the cells nearer than its blind range stay unseen.
        if (params.assumed_is_frontier && map.assumed(f) && map.unseen(gi)) continue;
        if (!in_sight(map, map.centre_of(g), f_m)) continue;
        best = distance_m[gi];
        cluster.goal_cell = gi;
        cluster.look_at_m = f_m;
      }
    }
    if (cluster.goal_cell == SIZE_MAX) continue;
    cluster.path_m = best;
    const double gain =
        double(std::min<size_t>(cluster.cells.size(), size_t(params.gain_cap_cells)));
    cluster.score = gain / std::pow(best + params.cost_offset_m, params.path_cost_power);
  }
  std::stable_sort(
      clusters.begin(), clusters.end(),
      [](const FrontierCluster& a, const FrontierCluster& b) { return a.score > b.score; });
}

}  // namespace rescue
