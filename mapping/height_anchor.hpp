#pragma once
// Keeps an odometry's height honest against the ground it has already seen. Wheel odometry
// integrates height from the wheel distance on slopes; a slide down a ramp's side or off a
// platform's edge turns no wheel, and every surface seen after it is mapped that much too high
// or low (measured: 0.11 m at the end of the small arena's exploration, seed 1; in the large
// arena's room S2 the map then held the floor at 0.3 m, labelled flat ramp, and the explorer
// ended there with 20 m^2 reachable). The anchor keeps, per 2D cell, the height of the first points
// that fell in it; a later frame's points over those cells, where they stand consistently higher or
// lower, say by how much the camera's height is off.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace rescue {

struct HeightAnchorParams {
  double resolution_m = 0.1;  // cell side, world x, y
  // A cell anchors once it holds settle_points points, and keeps its first keep_points only:
  // points that come later carry whatever drift the odometry has by then.
  int settle_points = 8;
  int keep_points = 24;
  // Anchors on one surface only: their points' heights spread no more than this (m; standard
  // deviation). A wall's face, a victim or a platform's edge spreads wider. (A 15.8 deg ramp's
  // surface spreads 0.008 m over a cell, the camera's depth noise about as much at 2 m.)
  double max_spread_m = 0.02;
  // Level anchors only (the default since session 36; `--no-anchor-level-only`: off): the
  // offset is measured on level cells alone, a cell whose mean differs from a settled
  // neighbour's by more than max_step_m lying on a slope or at an edge, where the odometry's
  // x, y error reads as a height error (0.28 m per m on a 15.8 deg ramp: it rises 0.028 m per
  // 0.1 m cell); and the frames anchor only while the robot stands level and the height is
  // trusted (trusts()). Measured in session 36 (README "Exploration"): the height at the end
  // of the large arena's explorations (seeds 1-8) 0.000-0.068 m off, above 0.035 in two;
  // without it 0.064-0.067 in seeds 5-7; the corridor bridge alone 0.0001 m against 0.015.
  bool level_only = true;
  double max_step_m = 0.012;
  double max_surface_m = 0.6;  // points above this are not ground (wall faces, victims' tops)
  double max_offset_m = 0.5;   // larger differences are other surfaces, not drift
  // An offset is reported when at least min_matches points fall on anchors and the
  // densest 3 cm of their differences holds min_share of them: the rest are points over the
  // wrong anchor (the odometry's x, y error puts a platform's top over the floor beside it).
  int min_matches = 150;
  double min_share = 0.4;
  // After a climb or a tilt the odometry's height holds the slipping wheels' error (measured:
  // 0.05-0.07 m at the top of the large arena's bridge ramp, 0.34 m high), and whatever it sees
  // then would anchor with it. So the points anchor again only once an offset within
  // resume_within_m has been measured against the anchors laid before, or after resume_after_s
  // level with none measured (new ground with nothing anchored in view is anchored as the
  // odometry has it).
  double resume_within_m = 0.01;
  double resume_after_s = 10.0;
};

class HeightAnchor {
 public:
  // Cells of resolution_m over world x, y from origin_m (corner of cell 0), dims cells.
  HeightAnchor(const Eigen::Vector2d& origin_m, const Eigen::Vector2i& dims,
               const HeightAnchorParams& params = {});

  // How far the points (world frame, m) stand above the anchors they fall on (with
  // level_only, the level ones): the mean of the densest 3 cm of their differences; none when
  // too few fall on anchors or they disagree.
  std::optional<double> offset_m(const std::vector<Eigen::Vector3f>& points_world_m) const;
  // Adds the points to the cells that have not yet kept their first keep_points.
  void add(const std::vector<Eigen::Vector3f>& points_world_m);

  // Whether a frame's points may anchor (trusted), from whether the robot stands level, the
  // offset measured on the frame (before its correction) and the frame's time: see
  // resume_within_m; always without level_only. Frames come in time order.
  bool trusts(bool level, const std::optional<double>& offset_m, double time_s);

  // Cells that anchor (settled, on one surface).
  size_t anchors() const;

 private:
  struct Cell {
    float sum_m = 0.0f, sum_sq_m2 = 0.0f;
    std::uint16_t count = 0;
  };
  // The cell a point falls in; SIZE_MAX outside the grid or above max_surface_m.
  size_t cell_of(const Eigen::Vector3f& p_m) const;
  bool anchors(const Cell& c) const;
  bool level_anchor(size_t i) const;  // anchors(cells_[i]) and level with its neighbours

  HeightAnchorParams params_;
  Eigen::Vector2d origin_m_;
  Eigen::Vector2i dims_;
  std::vector<Cell> cells_;
  bool trusted_ = true;                     // the odometry's height at the start is exact
  std::optional<double> level_since_s_;     // when the robot last came to stand level
  mutable std::vector<float> differences_;  // reused by offset_m
};

}  // namespace rescue
