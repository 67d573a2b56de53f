#pragma once
// Keeps an odometry's x, y and heading honest against the walls it has already seen. The wheels
// slip on ramps and slide off platforms' edges without turning; every wall seen after a slip is
// mapped that far off, and a robot steered by the odometry drives where the map is not
// (measured: 0.46-1.05 m and up to 10 deg off at the small arena's tip-overs, 0.95 m at the end
// of the large arena's exploration). The matcher keeps a 2D map of the walls seen, from points
// in a height band that floors, ramps and platforms never reach, and finds the small shift and
// turn of a later frame's wall points that lays them best on it: a 2D scan match against a
// likelihood field (as Hector SLAM and AMCL's likelihood-field model do).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rescue {

struct WallMatchParams {
  double resolution_m = 0.025;  // cell side, world x, y
  // World heights kept as wall (m): above the platforms' and ramps' tops (0.34 m; an odometry
  // height 0.11 m off still puts them below), below the walls' tops (1.2 m).
  double min_height_m = 0.5, max_height_m = 1.15;
  // A cell is wall once this many points fell in it (a wall's face puts a column of a frame's
  // points in each cell it crosses; depth noise's strays come one at a time).
  int settle_points = 5;
  // The likelihood of a point at distance d from a wall's cells: exp(-d^2 / 2 sigma^2).
  double sigma_m = 0.04;
  // Corrections tried: shifts within +-search_m in x and y, turns within +-search_deg about
  // the pivot, on a coarse lattice that is then refined three times at half the step.
  double search_m = 0.2, step_m = 0.05;
  double search_deg = 2.0, step_deg = 1.0;
  // A correction's score is its points' mean score (their likelihood; see unseen_score) less
  // prior_weight times its squared share of the search range (shift and turn): where the walls
  // in view say nothing (along a corridor's length) the pose stays where the odometry put it.
  double prior_weight = 0.05;
  int max_points = 250;  // a frame's wall points match() scores (evenly thinned)
  // Of a frame's wall points, how many must lie near known walls (likelihood >= 0.3) at the
  // correction: fewer see too little of them (a victim's side, a wall's end) to place the
  // robot. With 200, four matches of 213-240 points, turning in the large arena's room S1
  // (seed 2), moved the odometry 0.5 m in 1 s.
  int min_matches = 400;
  double min_gain = 0.1;  // mean score the correction must gain over staying put
  // A point that the odometry puts where nothing was seen (no ray passed, and no known wall
  // stands within behind_m before it on its ray) scores at least unseen_score at every
  // correction tried: nearly as much as on a wall. A partly seen wall ends where the view
  // ended, not where the wall does; were the unseen space beyond scored 0, a later view of
  // more of the wall would be pulled along it onto the part known (measured: 0.2 m at the
  // large arena's start; the 0.7 m in 6 s beside its wall stub, not traced to a cause, has
  // not recurred since), and by the same reasoning a wall's far face, seen first from the
  // next room, onto its near face. A point behind a known wall is a miss.
  double unseen_score = 0.9;
  double behind_m = 0.25;
  // A frame's points join the map at its full correction when that is within these (the
  // pose then agrees with the walls; a larger one may be a wrong match): frames far off add
  // nothing until the corrections have brought the pose back.
  double join_within_m = 0.03, join_within_deg = 0.5;
};

// A frame's match against the walls seen before. Accepted, it says how to move the pose (and
// the points seen from it): turn by dyaw_rad about the pivot, then shift by (dx_m, dy_m),
// world frame; refused, the three are 0.
struct WallMatch {
  bool accepted = false;
  double dx_m = 0.0, dy_m = 0.0, dyaw_rad = 0.0;
  int matches = 0;  // the frame's wall points near known walls at the best correction found
  double score_before = 0.0, score_after = 0.0;  // mean score of the (thinned) points
};

class WallMatcher {
 public:
  // Cells of resolution_m over the world's x, y from origin_m (corner of cell 0) to
  // origin_m + size_m.
  WallMatcher(const Eigen::Vector2d& origin_m, const Eigen::Vector2d& size_m,
              const WallMatchParams& params = {});

  // The points (world frame, m) within the wall band; `out` is reused.
  void wall_points(const std::vector<Eigen::Vector3f>& points_world_m,
                   std::vector<Eigen::Vector2f>& out) const;
  // The correction within the search range that lays the wall points (from wall_points) best
  // on the walls seen before, about pivot_m (world x, y: the robot's position), the points seen
  // from camera_m (world x, y); refused when fewer than min_matches then fall near known walls
  // or it gains less than min_gain over staying put.
  WallMatch match(const std::vector<Eigen::Vector2f>& points_m, const Eigen::Vector2d& pivot_m,
                  const Eigen::Vector2d& camera_m) const;
  // Whether a frame so matched adds its walls (moved by the correction) to the map: it saw too
  // few known walls to be placed (new walls), or its correction is within join_within.
  bool joins(const WallMatch& m) const;
  // Moves points (world x, y) by a match's correction about pivot_m.
  static void move(const WallMatch& m, const Eigen::Vector2d& pivot_m,
                   std::vector<Eigen::Vector2f>& points_m);
  // Adds the wall points to the map; a cell turns wall at settle_points.
  void add(const std::vector<Eigen::Vector2f>& points_m);
  // Marks the cells from `from_m` (the camera, world x, y) to each end (a depth point, world
  // x, y) as seen: walls reach from the floor above every ray, so a ray's cells hold none.
  void observe(const Eigen::Vector2d& from_m, const std::vector<Eigen::Vector2f>& ends_m);

  size_t walls() const { return walls_; }

 private:
  // The likelihood at a world point; 0 outside the grid.
  float likelihood(float x_m, float y_m) const;
  // Whether a point seen from camera_m lies where nothing was seen (see unseen_score).
  bool unseen(const Eigen::Vector2f& point_m, const Eigen::Vector2f& camera_m) const;
  // The cell holding a world point, -1 outside the grid; seen_cell: in seen_'s cells.
  long cell(double x_m, double y_m) const;
  long seen_cell(double x_m, double y_m) const;
  long index(double x_m, double y_m, double side_m, const Eigen::Vector2i& dims) const;
  // Mean score of the points turned by yaw about the pivot and shifted by t: the likelihood,
  // at least unseen_score for the points flagged in unseen_.
  double mean_score(const std::vector<Eigen::Vector2f>& points_m, const Eigen::Vector2d& pivot_m,
                    double yaw_rad, const Eigen::Vector2d& t_m) const;
  void stamp(int x, int y);

  WallMatchParams params_;
  Eigen::Vector2d origin_m_;
  Eigen::Vector2i dims_;
  std::vector<std::uint8_t> counts_;
  std::vector<float> likelihood_;
  // 1 where a ray passed or a wall point fell, in cells of twice the side (the rays of a
  // frame's 80 pixel columns lie 4.4 cm apart at the camera's 3.5 m range).
  Eigen::Vector2i seen_dims_;
  std::vector<std::uint8_t> seen_;
  size_t walls_ = 0;
  mutable std::vector<Eigen::Vector2f> thinned_;  // reused by match
  mutable std::vector<std::uint8_t> unseen_;      // per thinned point
};

}  // namespace rescue
