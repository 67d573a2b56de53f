#include "app/truth_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rescue {

namespace {

// The solid's footprint bounds (world x, y) and height range.
void bounds(const ArenaSolid& solid, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = Eigen::Vector3d::Constant(1e300);
  hi = -lo;
  if (solid.shape == ArenaSolid::Shape::box) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d h = solid.half_extents_m;
      const Eigen::Vector3d c =
          solid.T_world_box * Eigen::Vector3d((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(),
                                              (i & 4 ? 1 : -1) * h.z());
      lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
    }
    return;
  }
  for (const auto* ring : {&solid.bottom_m, &solid.top_m}) {
    for (const Eigen::Vector3d& c : *ring) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  }
}

// The world corners of a wall box's footprint, in order around it.
std::array<Eigen::Vector2d, 4> footprint(const ArenaSolid& wall) {
  const Eigen::Vector3d h = wall.half_extents_m;
  std::array<Eigen::Vector2d, 4> corners;
  const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  for (int i = 0; i < 4; ++i) {
    corners[size_t(i)] =
        (wall.T_world_box * Eigen::Vector3d(sx[i] * h.x(), sy[i] * h.y(), 0.0)).head<2>();
  }
  return corners;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

bool segments_intersect(const Eigen::Vector2d& p, const Eigen::Vector2d& p2,
                        const Eigen::Vector2d& q, const Eigen::Vector2d& q2) {
  const Eigen::Vector2d r = p2 - p, s = q2 - q;
  const double denom = cross(r, s);
  if (std::abs(denom) < 1e-12) return false;  // parallel: a wall's side, never crossed alone
  const double t = cross(q - p, s) / denom, u = cross(q - p, r) / denom;
  return t >= 0 && t <= 1 && u >= 0 && u <= 1;
}

}  // namespace

TraversabilityMap true_traversability(const ArenaModel& model, const CellSpec& spec,
                                      const TraversabilityParams& params) {
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  std::vector<float> surface(spec.cell_count(), -1e9f);
  std::vector<std::uint8_t> obstacle(spec.cell_count(), 0);
  const auto for_cells = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, auto&& visit) {
    const int x0 = std::max(0, int(std::floor((lo.x() - spec.origin_m.x()) / spec.resolution_m)));
    const int y0 = std::max(0, int(std::floor((lo.y() - spec.origin_m.y()) / spec.resolution_m)));
    const int x1 = std::min(spec.dims.x() - 1,
                            int(std::floor((hi.x() - spec.origin_m.x()) / spec.resolution_m)));
    const int y1 = std::min(spec.dims.y() - 1,
                            int(std::floor((hi.y() - spec.origin_m.y()) / spec.resolution_m)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d c =
            spec.origin_m + spec.resolution_m * Eigen::Vector2d(x + 0.5, y + 0.5);
        visit(size_t(y) * size_t(spec.dims.x()) + size_t(x), c);
      }
    }
  };
  for (const ArenaSolid& solid : model.solids) {
    Eigen::Vector3d lo, hi;
    bounds(solid, lo, hi);
    for_cells(lo, hi, [&](size_t i, const Eigen::Vector2d& c) {
      if (solid.cls == SemanticClass::wall || hi.z() > params.max_surface_m) {
        // Obstacles mark every cell they overlap (walls are thinner than a cell): 4 x 4
        // points across the cell at mid height.
        if (lo.z() >= params.clearance_m) return;
        for (int k = 0; k < 16 && !obstacle[i]; ++k) {
          const Eigen::Vector2d d =
              spec.resolution_m * Eigen::Vector2d((k % 4 - 1.5) / 4.0, (k / 4 - 1.5) / 4.0);
          obstacle[i] = solid_contains(
              solid, Eigen::Vector3d(c.x() + d.x(), c.y() + d.y(), 0.5 * (lo.z() + hi.z())));
        }
        return;
      }
      // The solid's column at c: inside at its lowest point, then bisect for its top.
      const Eigen::Vector3d base(c.x(), c.y(), lo.z() + 1e-6);
      if (!solid_contains(solid, base) &&
          !solid_contains(solid, Eigen::Vector3d(c.x(), c.y(), 0.5 * (lo.z() + hi.z())))) {
        return;
      }
      double in = lo.z(), out = hi.z() + 1e-3;
      if (!solid_contains(solid, Eigen::Vector3d(c.x(), c.y(), in + 1e-6)))
        in = 0.5 * (lo.z() + hi.z());
      for (int k = 0; k < 30; ++k) {
        const double mid = 0.5 * (in + out);
        (solid_contains(solid, Eigen::Vector3d(c.x(), c.y(), mid)) ? in : out) = mid;
      }
      if (in > surface[i]) {
        surface[i] = float(in);
        kind[i] = solid.cls == SemanticClass::inclined_ramp ? CellKind::inclined_ramp
                  : solid.cls == SemanticClass::flat_ramp   ? CellKind::flat_ramp
                                                            : CellKind::floor;
      }
    });
  }
  for (const VictimTruth& v : model.victims) {
    Transform T = v.figure.T_world_figure;
    T.translation() = T * v.figure.box_centre_m;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    const Eigen::Vector3d h = v.figure.box_half_extents_m;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c =
          T * Eigen::Vector3d((k & 1 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(),
                              (k & 4 ? 1 : -1) * h.z());
      lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
    }
    for_cells(lo, hi, [&](size_t i, const Eigen::Vector2d&) { obstacle[i] = 1; });
  }
  for (size_t i = 0; i < kind.size(); ++i) {
    if (obstacle[i]) kind[i] = CellKind::obstacle;
    if (kind[i] == CellKind::unknown || kind[i] == CellKind::obstacle) surface[i] = 0.0f;
  }
  return TraversabilityMap(spec, std::move(kind), std::move(surface), params);
}

bool crosses_true_wall(const ArenaModel& model, const Eigen::Vector2d& a_m,
                       const Eigen::Vector2d& b_m) {
  for (const ArenaSolid& solid : model.solids) {
    if (solid.cls != SemanticClass::wall || solid.shape != ArenaSolid::Shape::box) continue;
    const auto c = footprint(solid);
    for (size_t k = 0; k < 4; ++k) {
      if (segments_intersect(a_m, b_m, c[k], c[(k + 1) % 4])) return true;
    }
  }
  return false;
}

ReachableFloor::ReachableFloor(const ArenaModel& model, const CellSpec& spec,
                               const TraversabilityParams& body, const Eigen::Vector2d& start_m)
    : spec_(spec) {
  const TraversabilityMap truth = true_traversability(model, spec, body);
  Eigen::Vector2d start = start_m;
  if (!truth.free_at(start)) truth.nearest_free(start_m, 0.5, start);
  const std::vector<std::uint8_t> reached = truth.reachable_from(start);
  for (size_t i = 0; i < reached.size(); ++i) {
    if (reached[i]) cells_.push_back(i);
  }
}

void ReachableFloor::check_cells(const TraversabilityMap& map) const {
  if (map.spec().cell_count() != spec_.cell_count()) {
    throw std::invalid_argument("ReachableFloor: the map's cells differ from the truth's");
  }
}

void ReachableFloor::missing(const TraversabilityMap& map, size_t& unknown,
                             size_t& obstacle) const {
  check_cells(map);
  unknown = obstacle = 0;
  for (const size_t i : cells_) {
    unknown += map.kind(i) == CellKind::unknown;
    obstacle += map.kind(i) == CellKind::obstacle;
  }
}

std::vector<ReachableFloor::MissingRegion> ReachableFloor::missing_regions(
    const TraversabilityMap& map) const {
  check_cells(map);
  // 0: not a missing cell, 1: missing and not yet clustered, 2: clustered.
  std::vector<std::uint8_t> state(spec_.cell_count(), 0);
  for (const size_t i : cells_) {
    if (!walkable(map.kind(i))) state[i] = 1;
  }
  std::vector<MissingRegion> regions;
  std::vector<size_t> stack;
  for (const size_t start : cells_) {
    if (state[start] != 1) continue;
    MissingRegion region;
    region.min_m = region.max_m = map.centre_of(map.cell_at(start));
    state[start] = 2;
    stack.assign(1, start);
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      const Eigen::Vector2i c = map.cell_at(i);
      const Eigen::Vector2d m = map.centre_of(c);
      ++region.cells;
      region.unknown += map.kind(i) == CellKind::unknown;
      region.obstacle += map.kind(i) == CellKind::obstacle;
      region.centroid_m += m;
      region.min_m = region.min_m.cwiseMin(m);
      region.max_m = region.max_m.cwiseMax(m);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector2i q(c.x() + dx, c.y() + dy);
          if (!map.contains(q) || state[map.index(q)] != 1) continue;
          state[map.index(q)] = 2;
          stack.push_back(map.index(q));
        }
      }
    }
    region.centroid_m /= double(region.cells);
    regions.push_back(region);
  }
  std::stable_sort(
      regions.begin(), regions.end(),
      [](const MissingRegion& a, const MissingRegion& b) { return a.cells > b.cells; });
  return regions;
}

double ReachableFloor::observed_share(const TraversabilityMap& map) const {
  check_cells(map);
  if (cells_.empty()) return 0.0;
  size_t seen = 0;
  for (const size_t i : cells_) seen += walkable(map.kind(i));
  return double(seen) / double(cells_.size());
}

}  // namespace rescue
