#include "mapping/topology.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <numeric>
#include <queue>

#include <Eigen/Dense>

#include "engine/pose.hpp"
#include "perception/seg_dataset.hpp"

namespace rescue {

namespace {

// Union-find for Kruskal.
struct Forest {
  explicit Forest(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), size_t(0)); }
  size_t root(size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  size_t add() {
    parent.push_back(parent.size());
    return parent.size() - 1;
  }
  bool join(size_t a, size_t b) {
    a = root(a), b = root(b);
    if (a == b) return false;
    parent[b] = a;
    return true;
  }
  std::vector<size_t> parent;
};

Segment describe(const OccupancyGrid& grid, const std::vector<size_t>& voxels, int seg_class) {
  Segment s;
  s.seg_class = seg_class;
  s.voxels = voxels.size();
  s.min_m = Eigen::Vector3d::Constant(1e300);
  s.max_m = -s.min_m;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> centres;
  centres.reserve(voxels.size());
  for (const size_t i : voxels) {
    const Eigen::Vector3d c = grid.centre_of(grid.key_of_index(i));
    centres.push_back(c);
    s.min_m = s.min_m.cwiseMin(c);
    s.max_m = s.max_m.cwiseMax(c);
    sum += c;
  }
  s.centroid_m = sum / double(voxels.size());
  const Eigen::Vector2d c2 = s.centroid_m.head<2>();
  if (seg_class == int(SegClass::inclined_ramp)) {
    // z = a x + b y + c by least squares, about the centroid for conditioning, over the
    // surface: per column the segment's top voxel (a ramp's side face, seen from beside it, is
    // labelled ramp too, and its voxels below the top tilt the plane towards that side). Then
    // twice more over the surface voxels within kInlier_m of the plane: the network's ramp
    // labels spill onto the level floor and platform round a ramp. A ramp's own voxel centres
    // lie within about 0.07 m of its plane (0.1 m layers, two where the surface crosses one).
    // Measured on the small arena's route map (session 25): the ramps' slopes 15.4 and 15.3
    // deg (15.8 true; 14.2 and 13.8 over all voxels), the east one's direction 13 deg off (18).
    constexpr double kInlier_m = 0.08;
    std::map<std::pair<int, int>, size_t> top_of_column;
    for (size_t k = 0; k < voxels.size(); ++k) {
      const Eigen::Vector3i key = grid.key_of_index(voxels[k]);
      auto [it, fresh] = top_of_column.try_emplace({key.x(), key.y()}, k);
      if (!fresh && centres[k].z() > centres[it->second].z()) it->second = k;
    }
    std::vector<std::uint8_t> inlier(centres.size(), 0);
    for (const auto& [column, k] : top_of_column) inlier[k] = 1;
    const std::vector<std::uint8_t> surface = inlier;
    Eigen::Vector3d plane = Eigen::Vector3d::Zero();
    for (int pass = 0; pass < 3; ++pass) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
      size_t used = 0;
      for (size_t k = 0; k < centres.size(); ++k) {
        if (!inlier[k]) continue;
        const Eigen::Vector3d& p = centres[k];
        const Eigen::Vector3d row(p.x() - c2.x(), p.y() - c2.y(), 1.0);
        A += row * row.transpose();
        rhs += row * (p.z() - s.centroid_m.z());
        ++used;
      }
      if (used < 3) break;
      plane = A.ldlt().solve(rhs);
      for (size_t k = 0; k < centres.size(); ++k) {
        const Eigen::Vector3d& p = centres[k];
        const double fitted = s.centroid_m.z() + plane.x() * (p.x() - c2.x()) +
                              plane.y() * (p.y() - c2.y()) + plane.z();
        inlier[k] = surface[k] && std::abs(p.z() - fitted) <= kInlier_m;
      }
    }
    const Eigen::Vector2d gradient(plane.x(), plane.y());
    if (gradient.norm() > 1e-6) {
      s.downhill = -gradient.normalized();
      s.slope_deg = rad_to_deg(std::atan(gradient.norm()));
    }
    // The bottom edge's mid-point: of the voxels on the plane, the lowest along the slope, and
    // across it their middle.
    Eigen::Vector2d on_plane = Eigen::Vector2d::Zero();
    size_t on = 0;
    for (size_t k = 0; k < centres.size(); ++k) {
      if (inlier[k]) on_plane += centres[k].head<2>(), ++on;
    }
    const Eigen::Vector2d mid = on > 0 ? Eigen::Vector2d(on_plane / double(on)) : c2;
    double lowest = -1e300;
    for (size_t k = 0; k < centres.size(); ++k) {
      if (on == 0 || inlier[k]) {
        lowest = std::max(lowest, (centres[k].head<2>() - mid).dot(s.downhill));
      }
    }
    // The voxel centres stop half a voxel short of the edge.
    s.bottom_edge_m = mid + s.downhill * (lowest + 0.5 * grid.spec().resolution_m);
  }
  // The longer horizontal axis (principal component) and the extent along it.
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& p : centres)
    cov += (p.head<2>() - c2) * (p.head<2>() - c2).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  s.long_axis = eig.eigenvectors().col(1);
  double lo = 1e300, hi = -1e300;
  for (const Eigen::Vector3d& p : centres) {
    const double t = (p.head<2>() - c2).dot(s.long_axis);
    lo = std::min(lo, t), hi = std::max(hi, t);
  }
  s.length_m = hi - lo + grid.spec().resolution_m;
  return s;
}

// The free point nearest `p` (itself when free), within `radius_m`; false if none.
bool place(const TraversabilityMap& map, const Eigen::Vector2d& p, double radius_m,
           Eigen::Vector2d& out) {
  if (map.free_at(p)) {
    out = p;
    return true;
  }
  return map.nearest_free(p, radius_m, out);
}

TopoNode make_node(const TraversabilityMap& map, const Eigen::Vector2d& p, int seg_class,
                   int segment) {
  const Eigen::Vector2i c = map.cell_of(p);
  const double z = map.contains(c) ? map.surface_z_m(map.index(c)) : 0.0;
  return {Eigen::Vector3d(p.x(), p.y(), z), seg_class, segment};
}

}  // namespace

void fill_unclassified(const OccupancyGrid& grid, std::vector<std::uint8_t>& voxel_classes,
                       int passes) {
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<std::pair<size_t, std::uint8_t>> filled;
    for (size_t i = 0; i < voxel_classes.size(); ++i) {
      if (voxel_classes[i] < kSegClassCount || grid.state(i) != VoxelState::occupied) continue;
      const Eigen::Vector3i key = grid.key_of_index(i);
      int votes[kSegClassCount] = {};
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const Eigen::Vector3i k = key + Eigen::Vector3i(dx, dy, dz);
            if (!grid.contains(k)) continue;
            const std::uint8_t c = voxel_classes[grid.index(k)];
            if (c < kSegClassCount) ++votes[c];
          }
        }
      }
      const int best = int(std::max_element(votes, votes + kSegClassCount) - votes);
      if (votes[best] > 0) filled.push_back({i, std::uint8_t(best)});
    }
    if (filled.empty()) break;
    for (const auto& [i, c] : filled) voxel_classes[i] = c;
  }
}

std::vector<Segment> find_segments(const OccupancyGrid& grid,
                                   const std::vector<std::uint8_t>& voxel_classes,
                                   size_t min_voxels) {
  std::vector<std::uint8_t> seen(voxel_classes.size(), 0);
  std::vector<Segment> segments;
  std::vector<size_t> voxels;
  std::deque<size_t> queue;
  for (size_t start = 0; start < voxel_classes.size(); ++start) {
    const std::uint8_t cls = voxel_classes[start];
    if (seen[start] || cls >= kSegClassCount || grid.state(start) != VoxelState::occupied) continue;
    voxels.clear();
    queue.assign(1, start);
    seen[start] = 1;
    while (!queue.empty()) {
      const size_t i = queue.front();
      queue.pop_front();
      voxels.push_back(i);
      const Eigen::Vector3i key = grid.key_of_index(i);
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const Eigen::Vector3i k = key + Eigen::Vector3i(dx, dy, dz);
            if (!grid.contains(k)) continue;
            const size_t j = grid.index(k);
            if (seen[j] || voxel_classes[j] != cls || grid.state(j) != VoxelState::occupied)
              continue;
            seen[j] = 1;
            queue.push_back(j);
          }
        }
      }
    }
    if (voxels.size() >= min_voxels) segments.push_back(describe(grid, voxels, cls));
  }
  return segments;
}

std::vector<std::uint8_t> class_cells(const OccupancyGrid& grid,
                                      const std::vector<std::uint8_t>& voxel_classes,
                                      int seg_class) {
  const Eigen::Vector3i dims = grid.spec().dims;
  const size_t columns = size_t(dims.x()) * size_t(dims.y());
  std::vector<std::uint8_t> cells(columns, 0);
  for (size_t i = 0; i < voxel_classes.size(); ++i) {
    if (voxel_classes[i] == seg_class && grid.state(i) == VoxelState::occupied) {
      cells[i % columns] = 1;
    }
  }
  return cells;
}

bool segment_touches(const CellSpec& spec, const std::vector<std::uint8_t>& cells,
                     const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m, double radius_m) {
  // Every marked cell whose centre lies within radius + half a cell diagonal of the segment.
  const double reach = radius_m + 0.5 * std::sqrt(2.0) * spec.resolution_m;
  const Eigen::Vector2d lo = a_m.cwiseMin(b_m).array() - reach,
                        hi = a_m.cwiseMax(b_m).array() + reach;
  const auto cell = [&](double v, int axis) {
    return std::clamp(int(std::floor((v - spec.origin_m[axis]) / spec.resolution_m)), 0,
                      spec.dims[axis] - 1);
  };
  const Eigen::Vector2d d = b_m - a_m;
  const double len_sq = d.squaredNorm();
  for (int y = cell(lo.y(), 1); y <= cell(hi.y(), 1); ++y) {
    for (int x = cell(lo.x(), 0); x <= cell(hi.x(), 0); ++x) {
      if (!cells[size_t(y) * size_t(spec.dims.x()) + size_t(x)]) continue;
      const Eigen::Vector2d c =
          spec.origin_m + spec.resolution_m * Eigen::Vector2d(x + 0.5, y + 0.5);
      const double t = len_sq > 0 ? std::clamp((c - a_m).dot(d) / len_sq, 0.0, 1.0) : 0.0;
      if ((a_m + t * d - c).norm() <= radius_m + 0.5 * spec.resolution_m) return true;
    }
  }
  return false;
}

std::vector<size_t> minimum_spanning_forest(size_t node_count, const std::vector<TopoEdge>& edges) {
  std::vector<size_t> order(edges.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return edges[a].weight_m < edges[b].weight_m; });
  Forest forest(node_count);
  std::vector<size_t> chosen;
  for (const size_t e : order) {
    if (forest.join(size_t(edges[e].a), size_t(edges[e].b))) chosen.push_back(e);
  }
  return chosen;
}

std::vector<size_t> connected_part_sizes(size_t node_count, const std::vector<TopoEdge>& edges) {
  Forest forest(node_count);
  for (const TopoEdge& e : edges) forest.join(size_t(e.a), size_t(e.b));
  std::vector<size_t> sizes(node_count, 0);
  for (size_t i = 0; i < node_count; ++i) ++sizes[forest.root(i)];
  sizes.erase(std::remove(sizes.begin(), sizes.end(), size_t(0)), sizes.end());
  std::sort(sizes.rbegin(), sizes.rend());
  return sizes;
}

std::vector<int> shortest_path(size_t node_count, const std::vector<TopoEdge>& edges, int from,
                               int to, double* length_m) {
  if (from < 0 || to < 0 || size_t(from) >= node_count || size_t(to) >= node_count) return {};
  std::vector<std::vector<std::pair<int, double>>> adjacent(node_count);
  for (const TopoEdge& e : edges) {
    adjacent[size_t(e.a)].push_back({e.b, e.weight_m});
    adjacent[size_t(e.b)].push_back({e.a, e.weight_m});
  }
  std::vector<double> dist(node_count, std::numeric_limits<double>::infinity());
  std::vector<int> previous(node_count, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[size_t(from)] = 0.0;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[size_t(i)]) continue;
    if (i == to) break;
    for (const auto& [j, w] : adjacent[size_t(i)]) {
      if (d + w < dist[size_t(j)]) {
        dist[size_t(j)] = d + w;
        previous[size_t(j)] = i;
        queue.push({d + w, j});
      }
    }
  }
  if (!std::isfinite(dist[size_t(to)])) return {};
  std::vector<int> path;
  for (int i = to; i != -1; i = previous[size_t(i)]) path.push_back(i);
  std::reverse(path.begin(), path.end());
  if (length_m) *length_m = dist[size_t(to)];
  return path;
}

Topology build_topology(const std::vector<Segment>& segments, const TraversabilityMap& map,
                        const std::vector<std::uint8_t>& wall_cells, const Eigen::Vector2d& start_m,
                        const TopologyParams& params) {
  Topology topo;
  const double res = map.spec().resolution_m;
  // Ramp nodes: on the flat ground beyond each inclined ramp's bottom edge.
  for (size_t s = 0; s < segments.size(); ++s) {
    const Segment& seg = segments[s];
    if (seg.seg_class != int(SegClass::inclined_ramp) || seg.downhill.isZero()) continue;
    Eigen::Vector2d at;
    bool placed = false;
    for (double extra = 0.0; extra <= 0.4 + 1e-9 && !placed; extra += 0.05) {
      const Eigen::Vector2d p =
          seg.bottom_edge_m + seg.downhill * (params.ramp_node_offset_m + extra);
      if (map.free_at(p) && map.kind_at(p) == CellKind::floor) at = p, placed = true;
    }
    if (placed) topo.nodes.push_back(make_node(map, at, seg.seg_class, int(s)));
  }
  // Flat ramps: the middle, or the middle of each half when long.
  for (size_t s = 0; s < segments.size(); ++s) {
    const Segment& seg = segments[s];
    if (seg.seg_class != int(SegClass::flat_ramp)) continue;
    const Eigen::Vector2d c = seg.centroid_m.head<2>();
    std::vector<Eigen::Vector2d> points{c};
    if (seg.length_m > params.split_flat_ramp_above_m) {
      points = {c - seg.long_axis * (0.25 * seg.length_m),
                c + seg.long_axis * (0.25 * seg.length_m)};
    }
    for (const Eigen::Vector2d& p : points) {
      Eigen::Vector2d at;
      if (place(map, p, 0.3, at) && map.kind_at(at) == CellKind::flat_ramp) {
        topo.nodes.push_back(make_node(map, at, seg.seg_class, int(s)));
      }
    }
  }
  // Floor nodes: a greedy cover of the reachable floor, after what the ramp nodes cover.
  Eigen::Vector2d from = start_m;
  if (!map.free_at(from)) map.nearest_free(start_m, 0.5, from);
  const std::vector<std::uint8_t> reachable = map.reachable_from(from);
  const int nx = map.spec().dims.x(), ny = map.spec().dims.y();
  std::vector<size_t> universe;
  for (size_t i = 0; i < reachable.size(); ++i) {
    if (reachable[i] && map.kind(i) == CellKind::floor) universe.push_back(i);
  }
  topo.floor_cells = universe.size();
  std::vector<std::uint8_t> in_universe(reachable.size(), 0), covered(reachable.size(), 0);
  for (const size_t i : universe) in_universe[i] = 1;
  const double radius = params.floor_cover_radius_m;
  const int r_cells = int(std::ceil(radius / res));
  const auto cells_seen_from = [&](const Eigen::Vector2d& p) {
    std::vector<size_t> seen;
    const Eigen::Vector2i c = map.cell_of(p);
    for (int dy = -r_cells; dy <= r_cells; ++dy) {
      for (int dx = -r_cells; dx <= r_cells; ++dx) {
        const Eigen::Vector2i q(c.x() + dx, c.y() + dy);
        if (!map.contains(q)) continue;
        const size_t i = map.index(q);
        if (!in_universe[i]) continue;
        const Eigen::Vector2d centre = map.centre_of(q);
        if ((centre - p).norm() > radius || !map.segment_free(p, centre)) continue;
        seen.push_back(i);
      }
    }
    return seen;
  };
  for (const TopoNode& n : topo.nodes) {
    for (const size_t i : cells_seen_from(n.position_m.head<2>())) covered[i] = 1;
  }
  struct Candidate {
    Eigen::Vector2d at;
    std::vector<size_t> cells;
  };
  std::vector<Candidate> candidates;
  const int stride = std::max(1, int(std::lround(params.floor_candidate_spacing_m / res)));
  for (int y = 0; y < ny; y += stride) {
    for (int x = 0; x < nx; x += stride) {
      const size_t i = map.index({x, y});
      if (!in_universe[i]) continue;
      Candidate c{map.centre_of({x, y}), {}};
      c.cells = cells_seen_from(c.at);
      if (!c.cells.empty()) candidates.push_back(std::move(c));
    }
  }
  // Lazy greedy: a candidate's gain only falls as others are chosen.
  const auto gain = [&](const Candidate& c) {
    size_t g = 0;
    for (const size_t i : c.cells) g += !covered[i];
    return g;
  };
  std::priority_queue<std::pair<size_t, std::int64_t>> queue;  // gain, -index: earlier first
  for (size_t k = 0; k < candidates.size(); ++k)
    queue.push({gain(candidates[k]), -std::int64_t(k)});
  while (!queue.empty()) {
    const auto [g, neg_k] = queue.top();
    queue.pop();
    if (g == 0) break;
    const Candidate& c = candidates[size_t(-neg_k)];
    const size_t now = gain(c);
    if (now != g) {
      queue.push({now, neg_k});
      continue;
    }
    for (const size_t i : c.cells) covered[i] = 1;
    topo.nodes.push_back(make_node(map, c.at, int(SegClass::floor), -1));
  }
  // Cells no candidate sees (in corners between the candidates' lattice): a node on the cell.
  for (const size_t i : universe) {
    if (covered[i] || !map.free(i)) continue;
    Candidate c{map.centre_of(i), {}};
    c.cells = cells_seen_from(c.at);
    for (const size_t j : c.cells) covered[j] = 1;
    covered[i] = 1;
    topo.nodes.push_back(make_node(map, c.at, int(SegClass::floor), -1));
    candidates.push_back(std::move(c));
  }
  for (const size_t i : universe) topo.floor_cells_covered += covered[i];

  // The cover ignores how nodes connect: where the nodes that straight drives can join fall
  // into several groups, a candidate seen from two groups joins them (a corridor's corner), up
  // to 64 of them.
  const auto joinable = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - b).norm() <= params.max_edge_m && map.segment_drivable(a, b);
  };
  const auto at = [&](size_t i) -> Eigen::Vector2d { return topo.nodes[i].position_m.head<2>(); };
  Forest groups(topo.nodes.size());              // grown with the connectors added below
  std::vector<std::pair<size_t, size_t>> links;  // connectors' joins: always candidate edges
  for (size_t i = 0; i < topo.nodes.size(); ++i) {
    for (size_t j = i + 1; j < topo.nodes.size(); ++j) {
      if (joinable(at(i), at(j))) groups.join(i, j);
    }
  }
  std::vector<std::vector<size_t>> sees(candidates.size());  // the nodes each candidate joins
  for (size_t k = 0; k < candidates.size(); ++k) {
    for (size_t i = 0; i < topo.nodes.size(); ++i) {
      if (joinable(candidates[k].at, at(i))) sees[k].push_back(i);
    }
  }
  for (int round = 0; round < 64; ++round) {
    // The candidate that sees the most groups (at least two) joins them.
    size_t best = candidates.size(), best_groups = 1;
    std::vector<size_t> roots;
    for (size_t k = 0; k < candidates.size(); ++k) {
      if (sees[k].size() <= best_groups) continue;
      roots.clear();
      for (const size_t i : sees[k]) roots.push_back(groups.root(i));
      std::sort(roots.begin(), roots.end());
      const size_t distinct = size_t(std::unique(roots.begin(), roots.end()) - roots.begin());
      if (distinct > best_groups) best_groups = distinct, best = k;
    }
    if (best == candidates.size()) break;
    const size_t added = groups.add();
    topo.nodes.push_back(make_node(map, candidates[best].at, int(SegClass::floor), -1));
    ++topo.connector_nodes;
    for (const size_t i : sees[best]) groups.join(i, added), links.push_back({i, added});
    for (size_t k = 0; k < candidates.size(); ++k) {
      if (joinable(candidates[k].at, at(added))) sees[k].push_back(added);
    }
  }

  // Connectors along a cell path from node `from_node` towards node `to_node`, each as far
  // along it as a straight drive from the one before reaches, and the joins between them:
  // false when some stretch of the path no straight drive follows (nothing joined to to_node).
  const auto connect_along = [&](const std::vector<size_t>& path, size_t from_node,
                                 size_t to_node) {
    size_t previous = from_node, k = 0;
    while (!joinable(at(previous), at(to_node))) {
      size_t best = k;
      for (size_t m = k + 1; m + 1 < path.size(); ++m) {
        const Eigen::Vector2d q = map.centre_of(path[m]);
        if ((q - at(previous)).norm() > params.max_edge_m) break;
        if (joinable(at(previous), q)) best = m;
      }
      if (best == k) return false;
      const Eigen::Vector2d q = map.centre_of(path[best]);
      const CellKind kind = map.kind_at(q);
      const int cls = kind == CellKind::inclined_ramp ? int(SegClass::inclined_ramp)
                      : kind == CellKind::flat_ramp   ? int(SegClass::flat_ramp)
                                                      : int(SegClass::floor);
      const size_t added = groups.add();
      topo.nodes.push_back(make_node(map, q, cls, -1));
      ++topo.connector_nodes;
      groups.join(previous, added), links.push_back({previous, added});
      previous = added, k = best;
    }
    groups.join(previous, to_node), links.push_back({previous, to_node});
    return true;
  };
  const auto cell_index = [&](const Eigen::Vector2d& p) { return map.index(map.cell_of(p)); };

  // Groups the free cells still join but no straight drive between nodes does (a bend in a
  // narrow passage): nodes along the cells' shortest path from the start's group to the
  // nearest other group.
  if (!topo.nodes.empty()) {
    size_t home = 0;
    for (size_t i = 1; i < topo.nodes.size(); ++i) {
      if ((at(i) - from).norm() < (at(home) - from).norm()) home = i;
    }
    std::vector<std::uint8_t> given_up(topo.nodes.size(), 0);
    for (int round = 0; round < 256; ++round) {
      std::vector<size_t> sources;
      std::vector<std::uint8_t> target(map.spec().cell_count(), 0);
      std::vector<int> node_of(map.spec().cell_count(), -1);
      for (size_t i = 0; i < topo.nodes.size(); ++i) {
        if (!map.free_at(at(i))) continue;
        const size_t c = cell_index(at(i));
        const bool mine = groups.root(i) == groups.root(home);
        if (!mine && given_up[i]) continue;
        node_of[c] = int(i);
        if (mine)
          sources.push_back(c);
        else
          target[c] = 1;
      }
      const std::vector<size_t> path = map.path_between(sources, target);
      if (path.empty()) break;
      const size_t goal = size_t(node_of[path.back()]);
      const bool joined = connect_along(path, size_t(node_of[path.front()]), goal);
      given_up.resize(topo.nodes.size(), 0);
      if (!joined) given_up[goal] = 1;
    }
  }

  // Groups already joined can be joined the long way only (over a platform, while a passage
  // round a wall's end has no node): near pairs whose free-cell path is much shorter than
  // their distance over straight drives get connectors along it.
  {
    const size_t n0 = topo.nodes.size();
    constexpr double kFar = std::numeric_limits<double>::infinity();
    std::vector<std::vector<double>> graph(n0, std::vector<double>(n0, kFar));
    for (size_t i = 0; i < n0; ++i) {
      graph[i][i] = 0.0;
      for (size_t j = i + 1; j < n0; ++j) {
        if (joinable(at(i), at(j))) graph[i][j] = graph[j][i] = (at(i) - at(j)).norm();
      }
    }
    for (size_t k = 0; k < n0; ++k) {  // Floyd-Warshall: a few hundred nodes at most
      for (size_t i = 0; i < n0; ++i) {
        if (graph[i][k] == kFar) continue;
        for (size_t j = 0; j < n0; ++j)
          graph[i][j] = std::min(graph[i][j], graph[i][k] + graph[k][j]);
      }
    }
    std::vector<std::uint8_t> target(map.spec().cell_count(), 0);
    for (size_t i = 0; i < n0; ++i) {
      for (size_t j = i + 1; j < n0; ++j) {
        const double straight = (at(i) - at(j)).norm();
        const double worth = (graph[i][j] - params.detour_slack_m) / params.detour_ratio;
        // A cell path is never shorter than the straight line: most pairs end here.
        if (straight > params.max_edge_m || !(worth > straight)) continue;
        if (!map.free_at(at(i)) || !map.free_at(at(j))) continue;
        target[cell_index(at(j))] = 1;
        double length = 0.0;
        const std::vector<size_t> path =
            map.path_between({cell_index(at(i))}, target, &length, worth);
        target[cell_index(at(j))] = 0;
        // Not across an inclined ramp: the straight drives' test passes a ramp's side slope,
        // and the navigator tipped over on such connectors (small arena, seed 1, anchored).
        const bool off_ramps = std::none_of(path.begin(), path.end(), [&](size_t c) {
          return map.kind(c) == CellKind::inclined_ramp;
        });
        if (path.empty() || !off_ramps || !connect_along(path, i, j)) continue;
        ++topo.detours_joined;
        for (size_t a = 0; a < n0; ++a) {
          for (size_t b = 0; b < n0; ++b) {
            graph[a][b] = std::min({graph[a][b], graph[a][i] + length + graph[j][b],
                                    graph[a][j] + length + graph[i][b]});
          }
        }
      }
    }
  }

  // Candidate edges: each node to its nearest nodes.
  std::vector<TopoEdge> candidates_e;
  std::vector<std::uint8_t> crosses;
  const size_t n = topo.nodes.size();
  std::vector<std::vector<std::uint8_t>> linked(n, std::vector<std::uint8_t>(n, 0));
  for (size_t i = 0; i < n; ++i) {
    std::vector<std::pair<double, size_t>> near;
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double d = (topo.nodes[j].position_m - topo.nodes[i].position_m).norm();
      if (d <= params.max_edge_m) near.push_back({d, j});
    }
    std::sort(near.begin(), near.end());
    // Ramp and platform nodes are few and are where the floor meets the raised surfaces: they
    // try every node in reach, floor nodes their nearest few they can drive to.
    const bool raised = topo.nodes[i].seg_class != int(SegClass::floor);
    int found = 0;
    for (const auto& [d, j] : near) {
      if (!raised && found >= params.neighbours) break;
      if (linked[i][j]) {  // 1: refused, 2: a candidate
        found += linked[i][j] == 2;
        continue;
      }
      ++topo.candidate_edges;
      if (!map.segment_drivable(at(i), at(j))) {
        linked[i][j] = linked[j][i] = 1;
        ++topo.rejected_blocked;
        continue;
      }
      linked[i][j] = linked[j][i] = 2;
      ++found;
      const bool wall =
          segment_touches(map.spec(), wall_cells, at(i), at(j), map.params().robot_radius_m);
      candidates_e.push_back({int(i), int(j), d});
      crosses.push_back(wall);
    }
  }
  for (const auto& [i, j] : links) {
    if (linked[i][j] == 2) continue;
    linked[i][j] = linked[j][i] = 2;
    ++topo.candidate_edges;
    candidates_e.push_back({int(i), int(j), (at(i) - at(j)).norm()});
    crosses.push_back(
        segment_touches(map.spec(), wall_cells, at(i), at(j), map.params().robot_radius_m));
  }
  for (const std::uint8_t c : crosses) topo.rejected_crossing_walls += c;
  // The study's tree: a minimum spanning tree, rebuilt with raised weights while a chosen edge
  // crosses a wall. An edge the tree still needs at the end (no other joins its two sides) is
  // kept: every candidate passed the footprint test, which the study's wall test (a segment
  // against the wall cells inflated by the robot's radius, from the cells' centres) is coarser
  // than.
  std::vector<TopoEdge> weighted = candidates_e;
  std::vector<size_t> tree;
  for (;;) {
    tree = minimum_spanning_forest(n, weighted);
    bool raised = false;
    for (const size_t e : tree) {
      if (crosses[e] && weighted[e].weight_m < 1e6) weighted[e].weight_m *= 10.0, raised = true;
    }
    if (!raised || topo.mst_reruns >= params.max_mst_reruns) break;
    ++topo.mst_reruns;
  }
  std::vector<std::uint8_t> in_tree(candidates_e.size(), 0);
  for (const size_t e : tree) {
    in_tree[e] = 1;
    topo.kept_near_walls += crosses[e];
  }
  // As asked, every edge both tests pass besides the tree, so paths need not follow it.
  for (size_t e = 0; e < candidates_e.size(); ++e) {
    if (in_tree[e] || (params.keep_all_free_edges && !crosses[e])) {
      topo.edges.push_back(candidates_e[e]);
    }
  }
  return topo;
}

}  // namespace rescue
