#include "mapping/frontiers.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace rescue {

namespace {

// A known surface this far above the line of sight hides what lies behind it (the surfaces'
// noise is a centimetre or two).
constexpr double kSightToleranceM = 0.03;

// True when the camera standing on cell a would see cell b's surface: no obstacle cell on the
// straight line between their centres and, with `heights`, no known surface above the line
// from the camera (camera_forward_m towards b, camera_height_m over a's surface) to b's
// surface: a platform's edge hides the floor beside it.
bool in_sight(const TraversabilityMap& map, size_t a, size_t b, const FrontierParams& params,
              bool heights) {
  const Eigen::Vector2d b_m = map.centre_of(map.cell_at(b));
  Eigen::Vector2d a_m = map.centre_of(map.cell_at(a));
  if (heights && (b_m - a_m).norm() > params.camera_forward_m) {
    a_m += params.camera_forward_m * (b_m - a_m).normalized();
  }
  const double za = map.surface_z_m(a) + params.camera_height_m, zb = map.surface_z_m(b);
  // Quarter-cell steps; a surface is held against the line's height a step on (the line
  // falls towards a lower target, and a cell's surface spans the whole cell).
  const double step = (heights ? 0.25 : 0.5) * map.spec().resolution_m;
  const int n = std::max(1, int(std::ceil((b_m - a_m).norm() / step)));
  for (int s = 1; s < n; ++s) {
    const double t = double(s) / n;
    const Eigen::Vector2i c = map.cell_of(a_m + (b_m - a_m) * t);
    if (!map.contains(c)) continue;
    const size_t i = map.index(c);
    if (map.kind(i) == CellKind::obstacle) return false;
    const double line_z = za + (zb - za) * std::min(1.0, t + 1.0 / n);
    if (heights && i != b && walkable(map.kind(i)) &&
        map.surface_z_m(i) > line_z + kSightToleranceM) {
      return false;
    }
  }
  return true;
}

// The nearest ground the camera on cell g sees at cell c's height (m from g's centre).
double near_limit_m(const TraversabilityMap& map, size_t g, size_t c,
                    const FrontierParams& params) {
  const double below = double(map.surface_z_m(g)) - double(map.surface_z_m(c));
  return params.view_min_m + std::max(0.0, below) * params.view_drop_ratio;
}

// The unknown cells a camera at camera_m would see over headings heading +- half_rad, from
// near_m out to far_m: rays no farther apart than a cell at far_m, each ending at the first
// obstacle cell.
size_t unknown_seen(const TraversabilityMap& map, const Eigen::Vector2d& camera_m, double heading,
                    double half_rad, double near_m, double far_m) {
  const double res = map.spec().resolution_m;
  const int rays = 1 + int(std::ceil(2.0 * half_rad * far_m / res));
  std::vector<size_t> unknown;
  for (int k = 0; k < rays; ++k) {
    const double a = heading - half_rad + 2.0 * half_rad * k / std::max(1, rays - 1);
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    for (double s = near_m; s <= far_m; s += 0.5 * res) {
      const Eigen::Vector2i c = map.cell_of(camera_m + s * dir);
      if (!map.contains(c)) break;
      const size_t i = map.index(c);
      if (map.kind(i) == CellKind::obstacle) break;
      if (map.kind(i) == CellKind::unknown) unknown.push_back(i);
    }
  }
  std::sort(unknown.begin(), unknown.end());
  return size_t(std::unique(unknown.begin(), unknown.end()) - unknown.begin());
}

// The unknown cells the camera on cell g facing cell f would see (unknown_gain).
size_t unknown_in_view(const TraversabilityMap& map, size_t g, size_t f,
                       const FrontierParams& params) {
  const Eigen::Vector2d g_m = map.centre_of(map.cell_at(g));
  const Eigen::Vector2d to = map.centre_of(map.cell_at(f)) - g_m;
  if (to.norm() < 1e-9) return 0;
  return unknown_seen(map, g_m + params.camera_forward_m * to.normalized(),
                      std::atan2(to.y(), to.x()), params.view_half_angle_deg * M_PI / 180.0,
                      params.view_min_m, params.unknown_range_m);
}

// A cluster's gain: its cells, capped (near_gain_cap_cells for one near the robot), and with
// unknown_gain the unknown its look sees.
double cluster_gain(const FrontierCluster& cluster, const FrontierParams& params) {
  const int cap = cluster.path_m <= params.near_gain_m
                      ? std::max(params.gain_cap_cells, params.near_gain_cap_cells)
                      : params.gain_cap_cells;
  return double(std::min<size_t>(cluster.cells.size(), size_t(cap))) +
         params.unknown_gain * double(cluster.unknown_in_view);
}

// Goals whose views are counted per cluster, nearest first (bounds the scoring's time: a
// view counts up to 150 cells, each with a line of sight).
constexpr int kMaxViewsCounted = 200;

// One goal considered for a cluster: the goal cell, the frontier cell it faces, its path.
struct GoalCandidate {
  size_t goal, look_at;
  double path_m;
};

// The first rule that keeps cell gi, at `ring_m` from frontier cell f, from being its goal.
enum class Refusal {
  none,
  blocked,
  unreached,
  on_ramp,
  not_level,
  near_ramp,
  from_unseen,
  too_near
};
// A goal faces up a ramp when the frontier cell lies within kUpAngleDeg of its cell's fitted
// slope (TraversabilityMap::slope_of; the voxel layers' steps leave the surface's own
// heights too coarse to tell 8 deg from 18: a rule on them gave large seed 2 goals 18-20 deg
// across the corridor bridge's ramp, and two 12 deg roll reflexes there, session 32), and the
// ramp goes on kUpSideM to either side of it (the chassis' half width, 0.25 m, the goal
// tolerance, 0.15 m, and half a cell of the labels' spread past the ramp's edge): not beside
// the ramp's side, where the ground beside it is a drop.
constexpr double kUpAngleDeg = 10.0, kUpSideM = 0.45;

// True when a goal on rising ramp cell gi, facing cell f, looks straight up its slope
// (FrontierParams::uphill_goals).
bool faces_up_slope(const TraversabilityMap& map, size_t gi, size_t f) {
  if (!map.ramp_rises(gi)) return false;
  const Eigen::Vector2d g_m = map.centre_of(map.cell_at(gi));
  const Eigen::Vector2d to = map.centre_of(map.cell_at(f)) - g_m, slope = map.slope_of(gi);
  if (to.norm() < 1e-9 || slope.norm() < 1e-9) return false;
  if (to.dot(slope) < std::cos(kUpAngleDeg * M_PI / 180.0) * to.norm() * slope.norm()) return false;
  const Eigen::Vector2d side = Eigen::Vector2d(-to.y(), to.x()).normalized() * kUpSideM;
  for (const Eigen::Vector2d& at : {Eigen::Vector2d(g_m + side), Eigen::Vector2d(g_m - side)}) {
    const Eigen::Vector2i c = map.cell_of(at);
    if (!map.contains(c) || map.kind(map.index(c)) != CellKind::inclined_ramp) return false;
  }
  return true;
}

Refusal goal_refusal(const TraversabilityMap& map, const std::vector<double>& distance_m,
                     const std::vector<std::uint8_t>& near_ramp, const FrontierParams& params,
                     size_t f, size_t gi, double ring_m) {
  if (!map.free(gi)) return Refusal::blocked;
  if (!std::isfinite(distance_m[gi])) return Refusal::unreached;
  // Not on or beside an inclined ramp: the robot turns in place at its goal, and on a slope
  // it slides (goal_ramp_clearance_m); with uphill_goals, unless it faces straight up it.
  if (!(params.uphill_goals && faces_up_slope(map, gi, f))) {
    if (map.kind(gi) == CellKind::inclined_ramp && (!params.level_ramp_goals || map.ramp_rises(gi)))
      return Refusal::on_ramp;
    if (!map.level_round(gi)) return Refusal::not_level;
    if (near_ramp[gi]) return Refusal::near_ramp;
  }
  // Unseen ground is looked at from seen ground: from within it the camera looks out, and
  // the cells nearer than its blind range stay unseen.
  if (params.assumed_is_frontier && map.assumed(f) && map.unseen(gi)) return Refusal::from_unseen;
  if (params.goals_by_view && ring_m < near_limit_m(map, gi, f, params)) return Refusal::too_near;
  return Refusal::none;
}

// The view ring's cell offsets: between view_min_m and view_max_m of a cell.
std::vector<Eigen::Vector2i> view_ring(const CellSpec& spec, const FrontierParams& params) {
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
  return ring;
}

}  // namespace

size_t unknown_round(const TraversabilityMap& map, const Eigen::Vector2d& at_m,
                     const FrontierParams& params) {
  // The camera circles the centre camera_forward_m out as the robot turns.
  return unknown_seen(map, at_m, 0.0, M_PI, params.view_min_m + params.camera_forward_m,
                      params.unknown_range_m + params.camera_forward_m);
}

std::vector<std::uint8_t> near_rising_ramp(const TraversabilityMap& map, double clearance_m) {
  const CellSpec& spec = map.spec();
  std::vector<std::uint8_t> near(spec.cell_count(), 0);
  const int reach = int(std::floor(clearance_m / spec.resolution_m + 1e-9));
  const std::vector<Eigen::Vector2i> round = cell_disc(reach);
  for (size_t i = 0; reach > 0 && i < near.size(); ++i) {
    if (!map.ramp_rises(i)) continue;
    for (const Eigen::Vector2i& d : round) {
      const Eigen::Vector2i q = map.cell_at(i) + d;
      if (map.contains(q)) near[map.index(q)] = 1;
    }
  }
  return near;
}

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
  const std::vector<Eigen::Vector2i> ring = view_ring(spec, params);
  const std::vector<std::uint8_t> near_ramp = near_rising_ramp(map, params.goal_ramp_clearance_m);
  const bool by_view = params.goals_by_view;
  const double cos_half = std::cos(params.view_half_angle_deg * M_PI / 180.0);
  std::vector<GoalCandidate> candidates;
  for (FrontierCluster& cluster : clusters) {
    cluster.goal_cell = SIZE_MAX;
    cluster.unknown_in_view = 0;
    cluster.gain = 0.0;
    cluster.score = 0.0;
    // At most about 60 of a long cluster's cells are tried: neighbouring cells share goals.
    const size_t stride = std::max<size_t>(1, cluster.cells.size() / 60);
    candidates.clear();
    for (size_t k = 0; k < cluster.cells.size(); k += stride) {
      const size_t f = cluster.cells[k];
      const Eigen::Vector2i fc = map.cell_at(f);
      for (const Eigen::Vector2i& d : ring) {
        const Eigen::Vector2i g = fc + d;
        if (!map.contains(g)) continue;
        const size_t gi = map.index(g);
        const double ring_m = d.cast<double>().norm() * spec.resolution_m;
        if (goal_refusal(map, distance_m, near_ramp, params, f, gi, ring_m) != Refusal::none)
          continue;
        candidates.push_back({gi, f, distance_m[gi]});
      }
    }
    std::stable_sort(
        candidates.begin(), candidates.end(),
        [](const GoalCandidate& a, const GoalCandidate& b) { return a.path_m < b.path_m; });
    // Of the cluster's cells, at most about 150 are counted, each for the cells it stands for.
    const size_t count_stride = std::max<size_t>(1, cluster.cells.size() / 150);
    double best_value = -1.0, nearest_m = std::numeric_limits<double>::infinity();
    int counted = 0;
    for (const GoalCandidate& c : candidates) {
      if (c.path_m > nearest_m + params.view_detour_m || counted == kMaxViewsCounted) break;
      if (!in_sight(map, c.goal, c.look_at, params, by_view)) continue;
      ++counted;
      double value = 0.0;
      if (by_view) {
        nearest_m = std::min(nearest_m, c.path_m);
        const Eigen::Vector2d g_m = map.centre_of(map.cell_at(c.goal));
        const Eigen::Vector2d facing = (map.centre_of(map.cell_at(c.look_at)) - g_m).normalized();
        double seen = 0.0;
        for (size_t k = 0; k < cluster.cells.size(); k += count_stride) {
          const size_t q = cluster.cells[k];
          const Eigen::Vector2d to = map.centre_of(map.cell_at(q)) - g_m;
          const double dist = to.norm();
          if (q != c.look_at && (dist > params.view_far_m || to.dot(facing) < cos_half * dist ||
                                 dist < near_limit_m(map, c.goal, q, params) ||
                                 !in_sight(map, c.goal, q, params, true))) {
            continue;
          }
          seen += double(count_stride);
        }
        value = seen / (c.path_m + params.cost_offset_m);
      }
      if (value > best_value) {
        best_value = value;
        cluster.goal_cell = c.goal;
        cluster.look_at_m = map.centre_of(map.cell_at(c.look_at));
        cluster.path_m = c.path_m;
      }
      if (!by_view) break;  // the nearest goal in sight
    }
    if (cluster.goal_cell == SIZE_MAX) continue;
    if (params.unknown_gain > 0.0) {
      cluster.unknown_in_view = unknown_in_view(map, cluster.goal_cell,
                                                map.index(map.cell_of(cluster.look_at_m)), params);
    }
    cluster.gain = cluster_gain(cluster, params);
    cluster.score =
        cluster.gain / std::pow(cluster.path_m + params.cost_offset_m, params.path_cost_power);
  }
  std::stable_sort(
      clusters.begin(), clusters.end(),
      [](const FrontierCluster& a, const FrontierCluster& b) { return a.score > b.score; });
}

void add_turn_costs(const TraversabilityMap& map, const std::vector<double>& distance_m,
                    const std::vector<size_t>& previous, const Eigen::Vector2d& robot_m,
                    double yaw_rad, const FrontierParams& params,
                    std::vector<FrontierCluster>& clusters) {
  if (!(params.turn_cost_m_per_rad > 0.0)) return;
  constexpr double kLegM = 0.5;  // the path's first and last stretch the turns are taken to
  const auto turn = [](double from_rad, const Eigen::Vector2d& to) {
    return std::abs(std::remainder(std::atan2(to.y(), to.x()) - from_rad, 2.0 * M_PI));
  };
  for (FrontierCluster& cluster : clusters) {
    if (cluster.goal_cell == SIZE_MAX) continue;
    const Eigen::Vector2d goal_m = map.centre_of(map.cell_at(cluster.goal_cell));
    // Back along the path from the goal: the cell half a metre short of it and the one half
    // a metre out from the robot.
    Eigen::Vector2d before_goal_m = robot_m, first_m = goal_m;
    bool before_set = false;
    for (size_t i = cluster.goal_cell; i != SIZE_MAX; i = previous[i]) {
      if (!before_set && distance_m[i] <= cluster.path_m - kLegM) {
        before_goal_m = map.centre_of(map.cell_at(i));
        before_set = true;
      }
      if (distance_m[i] >= std::min(kLegM, cluster.path_m)) first_m = map.centre_of(map.cell_at(i));
    }
    const Eigen::Vector2d face = cluster.look_at_m - goal_m;
    double radians;
    if ((first_m - robot_m).norm() < 0.5 * map.spec().resolution_m) {
      radians = turn(yaw_rad, face);  // at the goal already: the turn to face the frontier
    } else {
      const Eigen::Vector2d arrive = goal_m - before_goal_m;
      radians = turn(yaw_rad, first_m - robot_m) +
                (arrive.norm() > 1e-9 ? turn(std::atan2(arrive.y(), arrive.x()), face) : 0.0);
    }
    cluster.turn_rad = radians;
    cluster.score = cluster.gain / std::pow(cluster.path_m + params.cost_offset_m +
                                                params.turn_cost_m_per_rad * radians,
                                            params.path_cost_power);
  }
  std::stable_sort(
      clusters.begin(), clusters.end(),
      [](const FrontierCluster& a, const FrontierCluster& b) { return a.score > b.score; });
}

std::vector<Eigen::Vector2d> unknown_blocks(const TraversabilityMap& map,
                                            const FrontierParams& params) {
  const CellSpec& spec = map.spec();
  const int k = std::max(1, int(std::lround(params.tour_block_m / spec.resolution_m)));
  std::vector<Eigen::Vector2d> stops;
  for (int y0 = 0; y0 < spec.dims.y(); y0 += k) {
    for (int x0 = 0; x0 < spec.dims.x(); x0 += k) {
      int cells = 0, unknown = 0;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (int y = y0; y < std::min(y0 + k, spec.dims.y()); ++y) {
        for (int x = x0; x < std::min(x0 + k, spec.dims.x()); ++x) {
          ++cells;
          if (map.kind(map.index({x, y})) != CellKind::unknown) continue;
          ++unknown;
          sum += map.centre_of(Eigen::Vector2i(x, y));
        }
      }
      if (unknown > 0 && unknown >= params.tour_block_unknown * cells) {
        stops.push_back(sum / double(unknown));
      }
    }
  }
  return stops;
}

std::vector<size_t> frontier_tour(const TraversabilityMap& map,
                                  const std::vector<FrontierCluster>& clusters,
                                  const std::vector<size_t>& candidates,
                                  const FrontierParams& params,
                                  const std::vector<Eigen::Vector2d>& unknown_stops) {
  std::vector<size_t> stops;
  for (const size_t k : candidates) {
    if (int(stops.size()) == params.tour_max_clusters) break;
    if (k < clusters.size() && clusters[k].goal_cell != SIZE_MAX) stops.push_back(k);
  }
  const size_t n = stops.size();
  if (n <= 1) return stops;
  // Stops 0..n-1 are the clusters' goals, n.. the unknown blocks. first[a]: the robot to stop
  // a; leg[a][b]: stop a to stop b.
  const size_t all = n + unknown_stops.size();
  std::vector<double> first(all, std::numeric_limits<double>::infinity());
  std::vector<size_t> goals(n);
  std::vector<Eigen::Vector2d> at(all);
  for (size_t a = 0; a < n; ++a) {
    const FrontierCluster& c = clusters[stops[a]];
    first[a] = c.path_m + params.turn_cost_m_per_rad * c.turn_rad;
    goals[a] = c.goal_cell;
    at[a] = map.centre_of(map.cell_at(c.goal_cell));
  }
  for (size_t v = 0; v < unknown_stops.size(); ++v) at[n + v] = unknown_stops[v];
  // A goal the map joins to the robot but not to another (a way one-directional over a ramp's
  // step) costs as a long detour, not infinity: tours stay comparable.
  constexpr double kNoWayM = 1e4;
  std::vector<std::vector<double>> leg(all, std::vector<double>(all, 0.0));
  for (size_t a = 0; a < all; ++a) {
    const std::vector<double> costs = a < n ? map.costs_to(goals[a], goals) : std::vector<double>{};
    for (size_t b = 0; b < all; ++b) {
      leg[a][b] =
          a < n && b < n ? (std::isfinite(costs[b]) ? costs[b] : kNoWayM) : (at[a] - at[b]).norm();
    }
  }
  const auto cost = [&](const std::vector<size_t>& order) {
    double total = first[order[0]];
    for (size_t s = 1; s < order.size(); ++s) total += leg[order[s - 1]][order[s]];
    return total;
  };
  std::vector<size_t> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t start = 0; start < n; ++start) {
    std::vector<size_t> order{start};
    std::vector<std::uint8_t> used(all, 0);
    used[start] = 1;
    while (order.size() < all) {
      size_t next = SIZE_MAX;
      for (size_t b = 0; b < all; ++b) {
        if (!used[b] && (next == SIZE_MAX || leg[order.back()][b] < leg[order.back()][next])) {
          next = b;
        }
      }
      used[next] = 1;
      order.push_back(next);
    }
    const double c = cost(order);
    if (c < best_cost) best_cost = c, best = order;
  }
  // Improve: move one stop elsewhere, or reverse a stretch, while the tour gets cheaper by
  // more than rounding (a tour that starts at an unknown block costs infinity).
  for (bool improved = true; improved;) {
    improved = false;
    for (size_t i = 0; i < all; ++i) {
      for (size_t j = 0; j < all; ++j) {
        if (i == j) continue;
        std::vector<size_t> tried = best;
        const size_t stop = tried[i];
        tried.erase(tried.begin() + long(i));
        tried.insert(tried.begin() + long(j), stop);
        double c = cost(tried);
        if (!(c < best_cost - 1e-6) && i < j) {
          tried = best;  // the stretch from i to j reversed
          std::reverse(tried.begin() + long(i), tried.begin() + long(j) + 1);
          c = cost(tried);
        }
        if (c < best_cost - 1e-6) {
          best_cost = c, best = std::move(tried);
          improved = true;
        }
      }
    }
  }
  std::vector<size_t> order;
  for (const size_t s : best) {
    if (s < n) order.push_back(stops[s]);
  }
  return order;
}

// explain_goals' count for each Refusal, in the enum's order (none: counted by sight).
constexpr size_t GoalRefusals::*kRefusalCount[] = {nullptr,
                                                   &GoalRefusals::blocked,
                                                   &GoalRefusals::unreached,
                                                   &GoalRefusals::on_ramp,
                                                   &GoalRefusals::not_level,
                                                   &GoalRefusals::near_ramp,
                                                   &GoalRefusals::from_unseen,
                                                   &GoalRefusals::too_near};
static_assert(std::size(kRefusalCount) == static_cast<size_t>(Refusal::too_near) + 1);

GoalRefusals explain_goals(const TraversabilityMap& map, const std::vector<double>& distance_m,
                           const FrontierParams& params, const FrontierCluster& cluster) {
  const std::vector<Eigen::Vector2i> ring = view_ring(map.spec(), params);
  const std::vector<std::uint8_t> near_ramp = near_rising_ramp(map, params.goal_ramp_clearance_m);
  GoalRefusals out;
  for (const size_t f : cluster.cells) {
    for (const Eigen::Vector2i& d : ring) {
      const Eigen::Vector2i g = map.cell_at(f) + d;
      if (!map.contains(g)) continue;
      const size_t gi = map.index(g);
      ++out.tried;
      const double ring_m = d.cast<double>().norm() * map.spec().resolution_m;
      const Refusal why = goal_refusal(map, distance_m, near_ramp, params, f, gi, ring_m);
      if (why != Refusal::none) {
        ++(out.*kRefusalCount[static_cast<size_t>(why)]);
      } else if (in_sight(map, gi, f, params, params.goals_by_view)) {
        ++out.usable;
      } else {
        ++(in_sight(map, gi, f, params, false) ? out.below_surface : out.behind_obstacle);
      }
    }
  }
  return out;
}

}  // namespace rescue
