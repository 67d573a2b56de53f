#pragma once
// A 2.5D view of the maps for a ground robot: per floor cell the height of the surface the
// robot would stand on, what that surface is, and whether the robot's footprint fits there.
// Built from the metric and semantic maps (what the robot knows) or from the arena's truth (the
// yardstick), then used for the topological map's edge checks and shortest paths.

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "mapping/occupancy_grid.hpp"

namespace rescue {

enum class CellKind : std::uint8_t { unknown, floor, inclined_ramp, flat_ramp, obstacle };

// A surface the robot drives on: floor, an inclined ramp or a flat ramp's top.
inline bool walkable(CellKind k) {
  return k == CellKind::floor || k == CellKind::inclined_ramp || k == CellKind::flat_ramp;
}

struct TraversabilityParams {
  // Obstacles and drops are inflated by it: the P3-AT's half width (0.25 m) and 5 cm for the
  // controller's and the odometry's errors (at 0.25 a leg past a wall stub's end clipped it).
  double robot_radius_m = 0.3;
  // The body's own half width (0.24 m over the wheels), margin-free: the yardstick built from
  // the true arena uses it in place of robot_radius_m.
  double body_radius_m = 0.25;
  double unknown_radius_m = 0.0;  // unknown cells are inflated by it (0: the cell alone)
  // Largest height change between neighbouring cells: one voxel layer of the 0.1 m grid (a
  // ramp's surface climbs in steps of one layer), while a platform's edge (0.339 m) is three.
  double max_step_m = 0.12;
  double clearance_m = 0.5;    // an obstacle within this height above the surface blocks
  double max_surface_m = 0.6;  // surfaces above this (wall tops) are not walked on
  // The wheels' lines run this far to each side of the centre (half the P3-AT's 0.40 m track).
  double half_track_m = 0.2;
  // Paths keep the wheels level: a move is taken only where the ground half_track_m to either
  // side of the new cell, across the move, is no obstacle and within max_step_m of the cell
  // (exploration's paths go anywhere, and across a ramp's side one wheel line climbs it while
  // the other stays below: the robot rolls over; the graph's edges are checked by
  // segment_drivable instead); and on inclined ramps moves run up or down the slope.
  bool level_wheels_on_paths = false;
  // An inclined ramp's side is a drop where the ramp stands a voxel layer or more above the
  // ground beside it, not only past max_step_m: near its foot the side is a step of 5-12 cm
  // that a wheel or a corner of the chassis climbs when a path runs along it (the robot
  // pitched 25 deg there and hung on it, high-centred). Its bottom edge, met along the slope,
  // stays open, and so do labels of noise: ramp cells with fewer than 6 of the 3 x 3 block
  // round them on the ramp, or with no rise of a voxel layer over 0.6 m (floor the network
  // took for a ramp).
  bool ramp_sides_are_drops = false;
  // An inclined ramp's slope (for the two rules above) from the plane fitted to its cells
  // within 0.3 m, a path on a ramp only along it (the move nearest the slope: the robot does
  // not turn there), and ramp cells whose cells within 0.3 m span less than half a voxel layer
  // taken for level ground (any move); off: the difference of two cells 0.3 m either way,
  // which turns 45 deg across a voxel layer's ragged edge (no path up the large arena's
  // corridor bridge). On by default since session 26, once exploration goals kept off the
  // ramps' raised part (FrontierParams::goal_ramp_clearance_m) ended the small arena's
  // tip-overs with it (`rescue mission --no-fitted-ramp-slopes`: off; README "Exploration").
  bool fitted_ramp_slopes = true;
  // Inclined-ramp cells on level ground at the floor's height (at most max_step_m above z = 0)
  // are floor: the walkable cells within 3 cells either way, some on each of the four sides, lie in
  // the cell's own voxel layer, all but level_ramp_outliers of them (noise). A ramp's 7 x 7
  // block spans two layers, with 3 in 7 of its cells or more off the centre's (a 15.8 deg
  // ramp's layers step every 0.36 m). The network labels patches of level floor inclined ramp
  // (the small arena: 316 of 1868 floor voxels in one exploration), and a ramp cell's rules
  // (moves along its slope only, none where it has no slope, no goal on it) boxed the robot in
  // among them. Not above the floor: a ramp's top layer is level too, and with goals there
  // the robot tipped over at the east ramp's top (2 of 6 explorations on the floor box). On by
  // default since session 24 (`rescue mission --no-level-ramps-are-floor`: off).
  bool level_ramps_are_floor = true;
  double level_ramp_outliers = 0.15;
  // Paths keep away from obstacles and drops: a move onto a cell nearer than clearance_cost_m
  // to one costs its length times 1 + clearance_cost_weight * (1 - distance / clearance_cost_m)
  // (0: off, paths are shortest). The margin of robot_radius_m lets a path pass a wall's end
  // 0.25 m from it, and the P3-AT's corners, 0.33 m from its centre, clip it when it turns
  // there (the chassis climbs the wall and tilts). With it on, the path lengths and distances
  // below are these costs, in metres.
  double clearance_cost_m = 0.0;
  double clearance_cost_weight = 2.0;
  // A move onto an inclined-ramp cell costs this many times its length (1: as any cell). The
  // explorer's maps count the time it drives there (ExplorationOptions::ramp_speed_mps):
  // paths go round a ramp where the way round is not much longer (the large arena's room N1:
  // a path along its half-ramp ridge slid the robot 0.3 m its odometry did not see, and the
  // doorway, mapped that far off, closed behind it).
  double ramp_cost_factor = 1.0;
  // A cell's surface height is the mean height of the points seen in its top walkable voxel
  // (OccupancyGrid::hit_height_m), not the voxel's centre: a surface's height within its
  // layer. The large arena's corridor bridge platform (0.339 m) lies 1.1 cm under the voxel
  // boundary at 0.35 m, so depth noise put some of its columns' tops in the layer above: at
  // voxel centres its cells read 0.3 and 0.4 m, the platform (labelled ramp) "rose" across the
  // corridor, and only moves north or south were allowed on it (no way across the bridge in
  // half the explorations in session 34's variants). On by default since session 36 (with
  // the explorer's faster turns, ExplorationOptions::turn_rate_radps; `--no-hit-heights`:
  // off): the large arena's explorations cross the bridge in 4 of 4 seeds (README
  // "Exploration", sessions 35-36).
  bool hit_height_surfaces = true;
};

// Cells of `resolution_m` over x, y from `origin_m` (world frame, corner of cell 0).
struct CellSpec {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();
  double resolution_m = 0.1;
  Eigen::Vector2i dims = Eigen::Vector2i::Zero();
  size_t cell_count() const { return size_t(dims.x()) * size_t(dims.y()); }
};

// The cells of a grid's x, y layers (the metric map's columns).
CellSpec cells_of(const GridSpec& grid);

// Cell offsets within a radius (cells, centre to centre), for inflating.
std::vector<Eigen::Vector2i> cell_disc(double radius_cells);

class TraversabilityMap {
 public:
  // `kind` and `surface_z_m` per cell, x fastest; computes the inflated blocked mask.
  TraversabilityMap(const CellSpec& spec, std::vector<CellKind> kind,
                    std::vector<float> surface_z_m, const TraversabilityParams& params);

  // From the metric map's occupied voxels and their semantic classes (SegClass per voxel,
  // kSegIgnore where none): the highest walkable voxel below max_surface_m is the surface; an
  // occupied voxel up to clearance_m above it makes the cell an obstacle (unless it is a lone
  // voxel of noise: one voxel, not a wall, no obstacle cell beside); a column with no walkable
  // voxel is unknown, or an obstacle if it holds occupied voxels.
  static TraversabilityMap from_maps(const OccupancyGrid& grid,
                                     const std::vector<std::uint8_t>& voxel_classes,
                                     const TraversabilityParams& params);

  // The marks below (mark_driven, assume_floor, mark_obstacle) change the cells only: after a
  // batch of them, update_margins() recomputes what the robot's radius blocks, once. Until then
  // every question about free cells or paths throws std::logic_error.
  //
  // Cells within radius_m of where the robot has driven (world x, y and the ground's z) are
  // known to carry it: unknown ones among them become floor at the track's height. (The camera
  // sees nothing nearer than 0.8 m, so the ground under the start and under the last stretch
  // of a drive is never in view.)
  void mark_driven(const std::vector<Eigen::Vector3d>& track_m, double radius_m);

  // The ground the camera's blind range hides round where the robot stands (p_m: world x, y
  // and the ground's z): along each ray from p, unknown cells up to radius_m become floor at
  // p's height when the first known cell past them is walkable within a step of it (a ray
  // that meets an obstacle or nothing known stays unknown: a wall nearer than the blind
  // range is not taken for floor, as long as what lies past it is unseen).
  // Returns those cells (the map is not changed): the robot's first look round settles them,
  // later maps apply them with assume_floor (a cell seen from elsewhere later, past a wall
  // inside the blind range, would otherwise open a way through it).
  std::vector<size_t> floor_round(const Eigen::Vector3d& p_m, double radius_m) const;
  // The unknown ones among `cells` become floor at height z_m, and are marked assumed.
  void assume_floor(const std::vector<size_t>& cells, double z_m);
  // Cell i is floor by assume_floor only: the camera has not seen it.
  bool assumed(size_t i) const { return !unseen_.empty() && unseen_[i] == kAssumed; }
  // Cell i is floor by assume_floor or mark_driven only.
  bool unseen(size_t i) const { return !unseen_.empty() && unseen_[i] != 0; }
  // Cells within radius_m of p (world x, y) become obstacles (something the robot ran into
  // that the map does not hold).
  void mark_obstacle(const Eigen::Vector2d& p_m, double radius_m);
  // The blocked mask from the cells as they now are (the obstacles' and drops' margins).
  void update_margins();
  // Margins of this radius from the next update_margins() on (a way out of a spot the
  // robot_radius_m margins box it in: the body's own radius, corners not kept clear).
  void set_robot_radius(double radius_m) {
    params_.robot_radius_m = radius_m;
    margins_stale_ = true;
  }
  // Paths and straight segments keep the wheels level from now on (level_wheels_on_paths; the
  // margins do not change).
  void set_level_wheels_on_paths(bool on) { params_.level_wheels_on_paths = on; }

  const CellSpec& spec() const { return spec_; }
  const TraversabilityParams& params() const { return params_; }
  bool contains(const Eigen::Vector2i& cell) const {
    return cell.x() >= 0 && cell.y() >= 0 && cell.x() < spec_.dims.x() && cell.y() < spec_.dims.y();
  }
  size_t index(const Eigen::Vector2i& cell) const {
    return size_t(cell.y()) * size_t(spec_.dims.x()) + size_t(cell.x());
  }
  Eigen::Vector2i cell_of(const Eigen::Vector2d& p_m) const;
  Eigen::Vector2d centre_of(const Eigen::Vector2i& cell) const;
  Eigen::Vector2i cell_at(size_t i) const {
    return {int(i % size_t(spec_.dims.x())), int(i / size_t(spec_.dims.x()))};
  }
  Eigen::Vector2d centre_of(size_t i) const { return centre_of(cell_at(i)); }
  CellKind kind(size_t i) const { return kind_[i]; }
  // The ground the camera has seen: cells not unknown and not unseen (m^2).
  double known_area_m2() const;
  // Some cell whose centre lies within radius_m of p (world x, y) is one `wanted` accepts
  // (called with the cell's index).
  template <typename Wanted>
  bool cell_within(const Eigen::Vector2d& p_m, double radius_m, Wanted&& wanted) const {
    const int r = int(std::ceil(radius_m / spec_.resolution_m));
    const Eigen::Vector2i c = cell_of(p_m);
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector2i q(c.x() + dx, c.y() + dy);
        if (contains(q) && (centre_of(q) - p_m).norm() <= radius_m && wanted(index(q))) {
          return true;
        }
      }
    }
    return false;
  }
  // Some cell whose centre lies within radius_m of p is of a kind `wanted` accepts.
  template <typename Wanted>
  bool kind_within(const Eigen::Vector2d& p_m, double radius_m, Wanted&& wanted) const {
    return cell_within(p_m, radius_m, [&](size_t i) { return wanted(kind_[i]); });
  }
  // Some cell whose centre lies within radius_m of p is an inclined-ramp cell that rises
  // (ramp_rises): a robot standing there has a slope under its chassis.
  bool rises_within(const Eigen::Vector2d& p_m, double radius_m) const {
    return cell_within(p_m, radius_m, [&](size_t i) { return ramp_rises(i); });
  }
  float surface_z_m(size_t i) const { return surface_z_[i]; }
  // The robot's centre may stand here: walkable, no obstacle or drop within the robot's
  // radius, no unknown cell within unknown_radius_m.
  bool free(size_t i) const { return !blocked()[i]; }
  bool free_at(const Eigen::Vector2d& p_m) const;
  // The ground half_track_m round cell i (8 directions) holds no obstacle and no walkable
  // cell more than max_step_m from i's surface: the robot can turn in place there.
  bool level_round(size_t i) const;
  // Distance (m) from cell i's centre to the nearest obstacle or drop cell's centre, up to
  // clearance_cost_m (that value where none is nearer; 0 everywhere when the cost is off).
  float clearance_m(size_t i) const { return clearance_.empty() ? 0.0f : clearance_[i]; }
  // That clearance at a point (0 outside the map), and the least of it along a straight
  // segment (sampled every quarter cell from a quarter cell past a to b).
  double clearance_at(const Eigen::Vector2d& p_m) const;
  double segment_clearance_m(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m) const;
  // Per cell 1 where it is a walkable cell beside a drop: with the obstacles, the cells whose
  // margins update_margins() lays down, and what `rescue traversability --drops` shows.
  std::vector<std::uint8_t> drops() const;
  // The kind of surface under a point (unknown outside the map).
  CellKind kind_at(const Eigen::Vector2d& p_m) const;
  // Cell i is an inclined-ramp cell whose surroundings rise a voxel layer (a robot there
  // stands on a slope; false for any other cell): its
  // slope_of rises more than half a layer over 0.6 m; with fitted_ramp_slopes, the cells of its
  // kind within 3 cells either way span more than half a layer (the fitted plane is flattened
  // where a ramp's top meets a platform labelled ramp too; the span is not. Measured: no
  // exploration's tip-over was this rule's). A platform's edges the network labels ramp do not.
  bool ramp_rises(size_t i) const;

  // True when the robot can drive straight from a to b: every cell the segment passes (sampled
  // every quarter cell) is free and no two consecutive samples differ by more than max_step_m.
  bool segment_free(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m) const;
  // True when the robot's body can follow a to b: the centre line is free (segment_free) and
  // each wheel line (half_track_m to either side) crosses no obstacle cell and no step over
  // max_step_m along it or between the two sides (a robot with one side on a ramp's edge and
  // the other below rolls over); unknown cells under a wheel are passed over. With
  // level_wheels_on_paths, over inclined ramps the segment runs along the slope, as the paths'
  // moves there do.
  bool segment_drivable(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m) const;
  // Length of the shortest 8-connected path between the cells of a and b over free cells with
  // steps of at most max_step_m (Dijkstra); a negative value when there is none.
  double shortest_path_m(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m) const;
  // The shortest such path from any of the source cells to a cell marked in `target` (cell
  // indices, source first; empty when none, or when it is longer than max_length_m: the
  // search stops there), and its length.
  std::vector<size_t> path_between(
      const std::vector<size_t>& sources, const std::vector<std::uint8_t>& target,
      double* length_m = nullptr,
      double max_length_m = std::numeric_limits<double>::infinity()) const;
  // Length of the shortest such path from any of the source cells to every cell (infinity
  // where there is none) and, with `previous`, each cell's predecessor on it (SIZE_MAX at the
  // sources and the cells not reached).
  std::vector<double> distances_from(const std::vector<size_t>& sources,
                                     std::vector<size_t>* previous = nullptr) const;
  // The path costs (as distances_from counts them) from one cell to each of `targets`, in
  // their order (infinity where there is none); the search stops once every target is reached.
  std::vector<double> costs_to(size_t source, const std::vector<size_t>& targets) const;
  // Free cells reachable from a point (as shortest_path_m moves), as a mask per cell.
  std::vector<std::uint8_t> reachable_from(const Eigen::Vector2d& p_m) const;
  // The free cell nearest a point (breadth-first over cells, up to max_distance_m); false if
  // none.
  bool nearest_free(const Eigen::Vector2d& p_m, double max_distance_m,
                    Eigen::Vector2d& out_m) const;

  // The rise of the surface over 3 cells either way of cell i, in x and in y (m): the
  // difference of the walkable cells there (a component 0 where one is not walkable), or with
  // fitted_ramp_slopes from the plane fitted to the cells of its kind round it (zero where too
  // few are).
  Eigen::Vector2d slope_of(size_t i) const;

 private:
  bool step_ok(size_t a, size_t b) const;
  // The ground at offset_m (world, from cell i's centre) and its opposite is no obstacle and,
  // where walkable, within max_step_m of i's surface.
  bool level_across(size_t i, const Eigen::Vector2d& offset_m) const;
  // Off inclined ramps always; on one, when the move (any length) runs within 30 degrees of the
  // slope, up or down: a ramp is driven straight, never across. With fitted_ramp_slopes within
  // 22.5 degrees (the one of the 8 moves nearest the slope), and ramp cells that do not rise
  // (ramp_rises) or whose fitted slope rises less than half a voxel layer over 0.6 m (a
  // platform's edge labelled ramp past a ramp's top: its slope's direction is the noise of
  // the layers' ragged edges) are level ground: any move.
  bool along_slope(size_t i, const Eigen::Vector2d& move) const;
  // Dijkstra from the sources over the moves of for_each_move into dist and previous, until
  // stop(cell) says so for a cell taken from the queue; returns that cell, or SIZE_MAX.
  template <typename Stop>
  size_t dijkstra(const std::vector<size_t>& sources, std::vector<double>& dist,
                  std::vector<size_t>& previous, Stop&& stop) const;
  // Calls visit(j, length_m) for each move from cell i the paths take: to a free 8-neighbour
  // within a step, diagonals only with both cells beside them free.
  template <typename Visit>
  void for_each_move(size_t i, Visit&& visit) const;
  // Inclined-ramp cells in the 3 x 3 block round cell i (a ramp's side has 6; a lone label of
  // noise on the floor 1 to 3).
  int ramp_cells_round(size_t i) const;
  // How many of the cell's 8 neighbours are walkable within a step of height z.
  int level_neighbours(int x, int y, float z) const;
  // Per walkable cell, the median surface of the walkable cells of its 3 x 3 block (where it
  // holds at least 5): a lone spike or hole of noise is gone from it, a surface's edge is not.
  std::vector<float> median_surface() const;
  // Cells more than a step from that median (a mislabelled or noisy voxel's column) take it.
  void smooth_noise();
  // level_ramps_are_floor, on the smoothed surface.
  void relabel_level_ramps();
  // A walkable cell beside a drop: a 4-neighbour whose median surface is more than max_step_m
  // from its own (with ramp_sides_are_drops, a layer or more across an inclined ramp's side),
  // or an unknown 4-neighbour of a raised surface that is not a hole in it.
  bool at_drop(int x, int y, const std::vector<float>& median) const;
  // blocked_, checked current: a mark since the last update_margins() throws.
  const std::vector<std::uint8_t>& blocked() const {
    if (margins_stale_)
      throw std::logic_error("TraversabilityMap: marked without update_margins()");
    return blocked_;
  }
  CellSpec spec_;
  TraversabilityParams params_;
  std::vector<CellKind> kind_;
  std::vector<float> surface_z_;
  // Per cell 0, or floor by kDriven (mark_driven) or kAssumed (assume_floor) only; empty when
  // none is.
  static constexpr std::uint8_t kDriven = 1, kAssumed = 2;
  std::vector<std::uint8_t> unseen_;
  void mark_unseen(size_t i, std::uint8_t how) {
    if (unseen_.empty()) unseen_.assign(kind_.size(), 0);
    unseen_[i] = how;
  }
  std::vector<std::uint8_t> blocked_;
  std::vector<float> clearance_;  // with clearance_cost_m > 0, per cell
  bool margins_stale_ = true;
};

// How a path is followed by straight legs: the index of the farthest of path[next..] within
// lookahead_m along the path that a straight drive from p reaches (segment_drivable), the
// points taken in order (a leg never cuts a corner the path goes round), and, where the map
// keeps a clearance (clearance_cost_m > 0), whose leg keeps within 5 cm as far from obstacles
// as the path does up to it (a straight leg across a bend cuts the path's clearance: a wall's
// end 0.25 m from the leg is clipped). Where even path[next] fails, path[next] (the path as
// it is); path.size() when next is past its end.
size_t farthest_leg_point(const TraversabilityMap& map, const Eigen::Vector2d& p_m,
                          const std::vector<Eigen::Vector2d>& path_m, size_t next,
                          double lookahead_m);

}  // namespace rescue
