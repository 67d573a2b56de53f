#include "world/arena_gen.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>

#include "engine/random.hpp"

namespace rescue {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kVictimBoxShare = 0.35;  // of victims in a dead end

enum class Cell : std::uint8_t { floor, incline, platform, victim };

// Cell (x, y) covers [x, x+1] x [y, y+1] cells. Edges: vertical_wall(x, y) lies on the line
// x = x (cells x-1 and x, row y); horizontal_wall(x, y) on the line y = y (column x).
class CellGrid {
 public:
  CellGrid(int nx, int ny)
      : nx_(nx),
        ny_(ny),
        cells_(size_t(nx * ny), Cell::floor),
        vertical_(size_t((nx + 1) * ny), false),
        horizontal_(size_t(nx * (ny + 1)), false) {}
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < nx_ && y < ny_; }
  Cell& at(int x, int y) { return cells_[size_t(y * nx_ + x)]; }
  Cell at(int x, int y) const { return cells_[size_t(y * nx_ + x)]; }
  std::vector<bool>::reference vertical(int x, int y) {
    return vertical_[size_t(y * (nx_ + 1) + x)];
  }
  std::vector<bool>::reference horizontal(int x, int y) { return horizontal_[size_t(y * nx_ + x)]; }
  bool vertical(int x, int y) const { return vertical_[size_t(y * (nx_ + 1) + x)]; }
  bool horizontal(int x, int y) const { return horizontal_[size_t(y * nx_ + x)]; }
  // True if a robot can drive from cell (x, y) to its neighbour (x + dx, y + dy).
  bool open(int x, int y, int dx, int dy) const {
    if (!inside(x + dx, y + dy)) return false;
    if (dx == 1) return !vertical(x + 1, y);
    if (dx == -1) return !vertical(x, y);
    if (dy == 1) return !horizontal(x, y + 1);
    return !horizontal(x, y);
  }

 private:
  int nx_, ny_;
  std::vector<Cell> cells_;
  std::vector<bool> vertical_, horizontal_;
};

constexpr int kDx[4] = {1, 0, -1, 0}, kDy[4] = {0, 1, 0, -1};

int uniform_int(Rng& rng, int lo, int hi) {  // [lo, hi]
  return lo + int(rng.uniform() * double(hi - lo + 1));
}

// Floor cells (Cell::floor) reachable from (sx, sy), with their BFS distance (-1: not reached).
std::vector<int> floor_distances(const CellGrid& g, int sx, int sy) {
  std::vector<int> dist(size_t(g.nx() * g.ny()), -1);
  std::queue<std::pair<int, int>> todo;
  dist[size_t(sy * g.nx() + sx)] = 0;
  todo.push({sx, sy});
  while (!todo.empty()) {
    const auto [x, y] = todo.front();
    todo.pop();
    for (int d = 0; d < 4; ++d) {
      const int px = x + kDx[d], py = y + kDy[d];
      if (!g.open(x, y, kDx[d], kDy[d]) || g.at(px, py) != Cell::floor) continue;
      int& dp = dist[size_t(py * g.nx() + px)];
      if (dp >= 0) continue;
      dp = dist[size_t(y * g.nx() + x)] + 1;
      todo.push({px, py});
    }
  }
  return dist;
}

bool floor_connected(const CellGrid& g, int sx, int sy) {
  const std::vector<int> dist = floor_distances(g, sx, sy);
  for (int y = 0; y < g.ny(); ++y)
    for (int x = 0; x < g.nx(); ++x)
      if (g.at(x, y) == Cell::floor && dist[size_t(y * g.nx() + x)] < 0) return false;
  return true;
}

// Coordinates are rounded to the millimetre so that the file reads cleanly.
double mm(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

Eigen::Vector2d centre(int x, int y) {
  return {mm((x + 0.5) * kArenaCell), mm((y + 0.5) * kArenaCell)};
}

Eigen::Vector2d corner(int x, int y) {
  return {mm(x * kArenaCell), mm(y * kArenaCell)};
}

double heading_of(int d) {
  return 90.0 * d;  // kDx/kDy order: +x, +y, -x, -y
}

}  // namespace

Arena generate_arena(const ArenaGenOptions& options) {
  if (!(options.width_m > 0) || !(options.height_m > 0) || !std::isfinite(options.width_m) ||
      !std::isfinite(options.height_m) || options.width_m > kArenaGenMaxSide ||
      options.height_m > kArenaGenMaxSide) {
    throw std::invalid_argument("arena-gen: expected a size between 3.6 and 200 m per side");
  }
  const int nx = std::max(3, int(std::floor(options.width_m / kArenaCell + 1e-9)));
  const int ny = std::max(3, int(std::floor(options.height_m / kArenaCell + 1e-9)));
  Rng rng(derive_seed(options.seed, "arena-gen"));
  CellGrid g(nx, ny);
  Arena arena;
  arena.name =
      "gen_" + std::to_string(options.seed) + "_" + std::to_string(nx) + "x" + std::to_string(ny);
  arena.size_m = corner(nx, ny);
  const int cells = nx * ny;
  const int sx = uniform_int(rng, 0, nx - 1), sy = uniform_int(rng, 0, ny - 1);
  auto is_start = [&](int x, int y) { return x == sx && y == sy; };
  auto free_cell = [&](int x, int y) {
    return g.inside(x, y) && g.at(x, y) == Cell::floor && !is_start(x, y);
  };
  auto angle_rise = [&] {
    const double deg = 10.0 + 10.0 * rng.uniform();
    return mm(kArenaCell * std::tan(deg * kPi / 180.0));
  };
  // Structures are placed only where the floor stays connected.
  auto try_place = [&](const std::vector<std::pair<int, int>>& footprint, Cell cell) {
    for (const auto& [x, y] : footprint)
      if (!free_cell(x, y)) return false;
    for (const auto& [x, y] : footprint) g.at(x, y) = cell;
    if (floor_connected(g, sx, sy)) return true;
    for (const auto& [x, y] : footprint) g.at(x, y) = Cell::floor;
    return false;
  };

  // Elevated flat ramps, each with one or two inclined ramps leading up to it.
  const int platforms = std::max(1, int(std::lround(cells * 0.06)));
  for (int i = 0, attempts = 0; i < platforms && attempts < 200; ++attempts) {
    const int x = uniform_int(rng, 0, nx - 1), y = uniform_int(rng, 0, ny - 1);
    const int along = uniform_int(rng, 0, 1);  // 0: platform runs along x, 1: along y
    const int length = uniform_int(rng, 1, 2);
    const int ex = along == 0 ? x + length - 1 : x, ey = along == 1 ? y + length - 1 : y;
    // The first ramp at the platform's low end, rising towards it; maybe a second at the other.
    const int d_up = along == 0 ? 0 : 1;  // +x or +y
    const int rx = x - kDx[d_up], ry = y - kDy[d_up];
    const bool second = rng.uniform() < 0.5;
    const int qx = ex + kDx[d_up], qy = ey + kDy[d_up];
    std::vector<std::pair<int, int>> platform_cells;
    for (int k = 0; k < length; ++k)
      platform_cells.push_back({x + (along == 0) * k, y + along * k});
    std::vector<std::pair<int, int>> all = platform_cells;
    all.push_back({rx, ry});
    if (second) all.push_back({qx, qy});
    if (!try_place(all, Cell::platform)) continue;
    g.at(rx, ry) = Cell::incline;
    if (second) g.at(qx, qy) = Cell::incline;
    const double h = angle_rise();
    const Eigen::Vector2d lo = centre(x, y), hi = centre(ex, ey);
    FlatRampElement flat;
    flat.at_m = {mm(0.5 * (lo.x() + hi.x())), mm(0.5 * (lo.y() + hi.y()))};
    flat.size_m = {mm(kArenaCell * length), kArenaCell};
    flat.heading_deg = along == 0 ? 0.0 : 90.0;
    flat.height_m = h;
    arena.elements.push_back(flat);
    InclinedRampElement up;
    up.at_m = centre(rx, ry);
    up.size_m = {kArenaCell, kArenaCell};
    up.rise_m = h;
    up.heading_deg = heading_of(d_up);
    arena.elements.push_back(up);
    if (second) {
      InclinedRampElement down = up;
      down.at_m = centre(qx, qy);
      down.heading_deg = heading_of((d_up + 2) % 4);
      arena.elements.push_back(down);
    }
    ++i;
  }
  // Free-standing inclined ramps.
  const int inclines = std::max(1, int(std::lround(cells * 0.06)));
  for (int i = 0, attempts = 0; i < inclines && attempts < 200; ++attempts) {
    const int x = uniform_int(rng, 0, nx - 1), y = uniform_int(rng, 0, ny - 1);
    if (!try_place({{x, y}}, Cell::incline)) continue;
    InclinedRampElement ramp;
    ramp.at_m = centre(x, y);
    ramp.size_m = {kArenaCell, kArenaCell};
    ramp.rise_m = angle_rise();
    ramp.heading_deg = heading_of(uniform_int(rng, 0, 3));
    arena.elements.push_back(ramp);
    ++i;
  }
  // Walls on interior cell edges between floor cells, one or two cells long, kept only where
  // the floor stays connected.
  const int walls = std::max(1, int(std::lround(cells * 0.15)));
  for (int i = 0, attempts = 0; i < walls && attempts < 400; ++attempts) {
    const bool vertical = rng.uniform() < 0.5;
    const int length = uniform_int(rng, 1, 2);
    const int x = uniform_int(rng, vertical ? 1 : 0, vertical ? nx - 1 : nx - length);
    const int y = uniform_int(rng, vertical ? 0 : 1, vertical ? ny - length : ny - 1);
    bool ok = true;
    for (int k = 0; k < length && ok; ++k) {
      // Both cells beside each edge must be floor (walls do not touch ramps or platforms).
      const int ax = vertical ? x - 1 : x + k, ay = vertical ? y + k : y - 1;
      const int bx = vertical ? x : x + k, by = vertical ? y + k : y;
      ok = g.at(ax, ay) == Cell::floor && g.at(bx, by) == Cell::floor &&
           !(vertical ? g.vertical(x, y + k) : g.horizontal(x + k, y));
    }
    if (!ok) continue;
    for (int k = 0; k < length; ++k)
      (vertical ? g.vertical(x, y + k) : g.horizontal(x + k, y)) = true;
    if (!floor_connected(g, sx, sy)) {
      for (int k = 0; k < length; ++k)
        (vertical ? g.vertical(x, y + k) : g.horizontal(x + k, y)) = false;
      continue;
    }
    WallElement wall;
    wall.from_m = corner(x, y);
    wall.to_m = vertical ? corner(x, y + length) : corner(x + length, y);
    wall.height_m = arena.wall_height_m;
    wall.thickness_m = arena.wall_thickness_m;
    arena.elements.push_back(wall);
    ++i;
  }
  // Victims in dead ends: floor cells with one open floor neighbour, so that the rest of the
  // floor stays connected without them. The route stops beside them.
  const int victims = std::min(6, 2 + cells / 12);
  // Their looks come from a stream of their own, so that the layout does not depend on them,
  // and their boxes from another.
  Rng looks(derive_seed(options.seed, "arena-gen-victims"));
  Rng boxes(derive_seed(options.seed, "arena-gen-boxes"));
  for (int i = 0, attempts = 0; i < victims && attempts < 400; ++attempts) {
    const int x = uniform_int(rng, 0, nx - 1), y = uniform_int(rng, 0, ny - 1);
    if (!free_cell(x, y)) continue;
    int open_floor = 0;
    for (int d = 0; d < 4; ++d) {
      open_floor += g.open(x, y, kDx[d], kDy[d]) && g.at(x + kDx[d], y + kDy[d]) == Cell::floor;
    }
    // Late attempts take any cell whose removal keeps the floor connected.
    if (open_floor == 0 || (open_floor > 1 && attempts < 200)) continue;
    if (!try_place({{x, y}}, Cell::victim)) continue;
    VictimPlacement v;
    v.at_m =
        centre(x, y) + Eigen::Vector2d(0.3 * (rng.uniform() - 0.5), 0.3 * (rng.uniform() - 0.5));
    v.heading_deg = std::round(360.0 * rng.uniform()) - 180.0;
    v.pose = rng.uniform() < 0.5 ? VictimPose::lying : VictimPose::sitting;
    if (looks.uniform() < 0.3) v.pose = VictimPose::curled;
    v.height_m = std::round(100.0 * (0.65 + 0.35 * looks.uniform())) / 100.0;
    v.look = int(looks.next_u64() % 72);
    arena.victims.push_back(v);
    ++i;
    // Some lie in a box (NIST's voids): a low wall across half of their cell's one opening
    // hides them from much of the floor beyond, where it clears the figure.
    if (open_floor != 1 || boxes.uniform() >= kVictimBoxShare) continue;
    int d = 0;
    while (!(g.open(x, y, kDx[d], kDy[d]) && g.at(x + kDx[d], y + kDy[d]) == Cell::floor)) ++d;
    const Eigen::Vector2d c = centre(x, y), out(kDx[d], kDy[d]), side(-kDy[d], kDx[d]);
    const double half = boxes.uniform() < 0.5 ? -1.0 : 1.0;
    WallElement box;
    const Eigen::Vector2d from = c + 0.5 * kArenaCell * out;
    const Eigen::Vector2d to = from + half * 0.5 * kArenaCell * side;
    box.from_m = {mm(from.x()), mm(from.y())};
    box.to_m = {mm(to.x()), mm(to.y())};
    box.height_m = std::round(100.0 * (0.35 + 0.25 * boxes.uniform())) / 100.0;
    box.thickness_m = arena.wall_thickness_m;
    const double clearance = 0.5 * kArenaCell - (v.at_m - c).dot(out);
    if (clearance < 0.55 * v.height_m + 0.5 * box.thickness_m + 0.05) continue;
    arena.elements.push_back(box);
  }

  // The route: a depth-first tour of the floor cells from the start.
  std::vector<bool> seen(size_t(cells), false);
  std::vector<std::pair<int, int>> tour;
  std::vector<std::pair<int, int>> stack{{sx, sy}};
  seen[size_t(sy * nx + sx)] = true;
  std::vector<int> next_dir(size_t(cells), 0);
  const int dir_offset = uniform_int(rng, 0, 3);
  while (!stack.empty()) {
    const auto [x, y] = stack.back();
    int& d = next_dir[size_t(y * nx + x)];
    bool moved = false;
    while (d < 4 && !moved) {
      const int dd = (d + dir_offset) % 4;
      ++d;
      const int px = x + kDx[dd], py = y + kDy[dd];
      if (!g.open(x, y, kDx[dd], kDy[dd]) || g.at(px, py) != Cell::floor) continue;
      if (seen[size_t(py * nx + px)]) continue;
      seen[size_t(py * nx + px)] = true;
      stack.push_back({px, py});
      tour.push_back({px, py});
      moved = true;
    }
    if (!moved) {
      stack.pop_back();
      if (!stack.empty()) tour.push_back(stack.back());
    }
  }
  // No need to drive back to the start after the last new cell.
  size_t last_new = 0;
  {
    std::vector<bool> visited(size_t(cells), false);
    visited[size_t(sy * nx + sx)] = true;
    for (size_t i = 0; i < tour.size(); ++i) {
      const auto [x, y] = tour[i];
      if (!visited[size_t(y * nx + x)]) last_new = i + 1, visited[size_t(y * nx + x)] = true;
    }
  }
  tour.resize(last_new);
  // Keep the turning points only: a waypoint in line with its neighbours is dropped.
  Eigen::Vector2d previous = centre(sx, sy);
  for (size_t i = 0; i < tour.size(); ++i) {
    const Eigen::Vector2d here = centre(tour[i].first, tour[i].second);
    if (i + 1 < tour.size()) {
      const Eigen::Vector2d next = centre(tour[i + 1].first, tour[i + 1].second);
      const Eigen::Vector2d a = here - previous, b = next - here;
      if (std::abs(a.x() * b.y() - a.y() * b.x()) < 1e-9 && a.dot(b) > 0) continue;
    }
    arena.route_m.push_back(here);
    previous = here;
  }
  arena.robot.at_m = centre(sx, sy);
  if (!arena.route_m.empty()) {
    const Eigen::Vector2d d = arena.route_m.front() - arena.robot.at_m;
    arena.robot.heading_deg = std::round(std::atan2(d.y(), d.x()) * 180.0 / kPi);
  }
  // The goal: the floor cell farthest (in moves) from the start.
  const std::vector<int> dist = floor_distances(g, sx, sy);
  const auto far = std::max_element(dist.begin(), dist.end()) - dist.begin();
  arena.goal_m = centre(int(far % nx), int(far / nx));
  return arena;
}

}  // namespace rescue
