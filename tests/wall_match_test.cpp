#include "mapping/wall_match.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace rescue {
namespace {

// Points on a wall's face from a to b (world x, y), every 2 cm along it and every 10 cm up from
// 0.2 m to 1.2 m, with a deterministic ripple of +-1 cm across it (depth noise at 3 m).
std::vector<Eigen::Vector3f> wall(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  std::vector<Eigen::Vector3f> points;
  const Eigen::Vector2d along = b - a;
  const Eigen::Vector2d across = Eigen::Vector2d(-along.y(), along.x()).normalized();
  const int n = int(along.norm() / 0.02);
  for (int i = 0; i < n; ++i) {
    for (double z = 0.2; z <= 1.2; z += 0.1) {
      const Eigen::Vector2d p =
          a + along * (i + 0.5) / n + 0.01 * std::sin(2.3 * i + 7 * z) * across;
      points.emplace_back(float(p.x()), float(p.y()), float(z));
    }
  }
  return points;
}

std::vector<Eigen::Vector3f> joined(std::vector<Eigen::Vector3f> a,
                                    const std::vector<Eigen::Vector3f>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The points as an odometry off by `yaw_rad` about `pivot` and then by `t` would map them.
std::vector<Eigen::Vector2f> seen_off(const std::vector<Eigen::Vector2f>& points,
                                      const Eigen::Vector2d& pivot, double yaw_rad,
                                      const Eigen::Vector2d& t) {
  std::vector<Eigen::Vector2f> out;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  for (const Eigen::Vector2f& p : points) {
    const Eigen::Vector2d d = p.cast<double>() - pivot;
    const Eigen::Vector2d q =
        Eigen::Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y()) + pivot + t;
    out.push_back(q.cast<float>());
  }
  return out;
}

const Eigen::Vector2d kOrigin(0.0, 0.0), kSize(6.0, 4.0);

// The walls seen `times` times from the camera at `from` (world x, y): added, and the space
// between seen.
void learn(WallMatcher& m, const Eigen::Vector2d& from, const std::vector<Eigen::Vector2f>& walls,
           int times = 3) {
  for (int i = 0; i < times; ++i) m.add(walls);
  m.observe(from, walls);
}

// A room's corner: a wall along x at y 3.5 and one along y at x 5.5, the robot at (3.5, 1.5).
std::vector<Eigen::Vector2f> corner(const WallMatcher& m) {
  std::vector<Eigen::Vector2f> points;
  m.wall_points(joined(wall({2.0, 3.5}, {5.5, 3.5}), wall({5.5, 3.5}, {5.5, 0.5})), points);
  return points;
}

TEST(WallMatcher, AShiftedAndTurnedViewOfACornerGivesTheOdometrysError) {
  WallMatchParams params;
  params.max_points = 1000;
  WallMatcher m(kOrigin, kSize, params);
  const std::vector<Eigen::Vector2f> truth = corner(m);
  const Eigen::Vector2d pivot(3.5, 1.5);
  learn(m, pivot, truth);
  EXPECT_GT(m.walls(), 100u);
  // The odometry believes the robot 0.12 m east, 0.07 m south and 1.5 deg to the left of where
  // it is: its view of the corner lands that far off.
  const double yaw = 1.5 * M_PI / 180.0;
  const std::vector<Eigen::Vector2f> seen = seen_off(truth, pivot, yaw, {0.12, -0.07});
  const Eigen::Vector2d believed = pivot + Eigen::Vector2d(0.12, -0.07);
  const WallMatch c = m.match(seen, believed, believed);
  ASSERT_TRUE(c.accepted);
  // The correction undoes it to within the wall's thickness in the map (its points' ripple
  // spreads it over two 2.5 cm cells, and the field is flat across them).
  EXPECT_NEAR(c.dx_m, -0.12, 0.03);
  EXPECT_NEAR(c.dy_m, 0.07, 0.03);
  EXPECT_NEAR(c.dyaw_rad * 180.0 / M_PI, -1.5, 0.4);
  EXPECT_GT(c.score_after, c.score_before + 0.3);
  EXPECT_GE(c.matches, params.min_matches);
  // So far off, the frame's walls stay out of the map (they would widen the walls known); seen
  // again from the corrected pose, they agree and join.
  EXPECT_FALSE(m.joins(c));
  std::vector<Eigen::Vector2f> again = seen;
  WallMatcher::move(c, believed, again);
  const Eigen::Vector2d corrected = believed + Eigen::Vector2d(c.dx_m, c.dy_m);
  const WallMatch c2 = m.match(again, corrected, corrected);
  EXPECT_TRUE(m.joins(c2)) << c2.dx_m << " " << c2.dy_m << " " << c2.dyaw_rad;
}

TEST(WallMatcher, AlongALoneWallThePoseStaysPut) {
  // A corridor's wall along x: a shift along it changes nothing the points can tell.
  for (const double prior : {WallMatchParams{}.prior_weight, 0.0}) {
    WallMatchParams params;
    params.prior_weight = prior;
    WallMatcher m(kOrigin, kSize, params);
    std::vector<Eigen::Vector2f> truth;
    m.wall_points(wall({0.5, 3.0}, {5.5, 3.0}), truth);
    const Eigen::Vector2d pivot(3.0, 2.0);
    learn(m, pivot, truth);
    // Seen 0.15 m off along the wall and 0.1 m across it (only the middle 3 m: the ends stay
    // in view of no shift).
    std::vector<Eigen::Vector2f> middle;
    m.wall_points(wall({1.5, 3.0}, {4.5, 3.0}), middle);
    const Eigen::Vector2d believed = pivot + Eigen::Vector2d(0.15, 0.1);
    const WallMatch c = m.match(seen_off(middle, pivot, 0.0, {0.15, 0.1}), believed, believed);
    ASSERT_TRUE(c.accepted);
    EXPECT_NEAR(c.dy_m, -0.1, 0.03);  // across: recovered (as above)
    if (prior > 0.0) {
      EXPECT_NEAR(c.dx_m, 0.0, 0.01);  // along: the prior keeps the odometry's word
    } else {
      EXPECT_GT(std::abs(c.dx_m), 0.05);  // without it, any shift along is as good
    }
  }
}

TEST(WallMatcher, WallsNotSeenBeforeCorrectNothing) {
  WallMatcher m(kOrigin, kSize);
  std::vector<Eigen::Vector2f> old_walls, new_walls;
  m.wall_points(wall({0.5, 0.5}, {0.5, 3.5}), old_walls);
  learn(m, {2.0, 2.0}, old_walls);
  m.wall_points(joined(wall({3.0, 3.5}, {5.5, 3.5}), wall({5.5, 3.5}, {5.5, 0.5})), new_walls);
  const WallMatch c = m.match(new_walls, {3.5, 1.5}, {3.5, 1.5});
  EXPECT_EQ(c.matches, 0);
  EXPECT_FALSE(c.accepted);
  EXPECT_TRUE(m.joins(c));  // new walls join the map as the odometry puts them
}

TEST(WallMatcher, AViewWhereTheOdometryIsRightStaysPut) {
  WallMatcher m(kOrigin, kSize);
  const std::vector<Eigen::Vector2f> truth = corner(m);
  learn(m, {3.5, 1.5}, truth);
  // Nothing to gain over staying put: no correction.
  EXPECT_FALSE(m.match(truth, {3.5, 1.5}, {3.5, 1.5}).accepted);
}

TEST(WallMatcher, AViewPastTheEndOfTheWallSeenSoFarIsNotPulledOntoIt) {
  // The map holds 1.5 m of a wall along x, all that a first view took in; a later view from the
  // same spot, turned, sees it on to x 3.7. With the space past x 3.0 scored as a miss, moving
  // the view 0.2 m west would lay its last 0.2 m on the known part for a gain of a sixth.
  const Eigen::Vector2d pivot(2.5, 2.0);
  for (const double unseen : {0.0, WallMatchParams{}.unseen_score}) {
    WallMatchParams params;
    params.unseen_score = unseen;
    // The view's 1.2 m of wall gives 420 points, 281 of them near the known part at best.
    params.min_matches = 200;
    WallMatcher m(kOrigin, kSize, params);
    std::vector<Eigen::Vector2f> known, later;
    m.wall_points(wall({1.5, 3.0}, {3.0, 3.0}), known);
    learn(m, pivot, known);
    m.wall_points(wall({2.5, 3.0}, {3.7, 3.0}), later);
    const WallMatch c = m.match(later, pivot, pivot);
    if (unseen == 0.0) {
      EXPECT_TRUE(c.accepted);  // the failure the unseen score is there for
      EXPECT_LT(c.dx_m, -0.1);
    } else {
      EXPECT_FALSE(c.accepted) << c.dx_m << " " << c.score_before << " " << c.score_after;
      EXPECT_TRUE(m.joins(c));  // and the rest of the wall joins the map
    }
  }
}

TEST(WallMatcher, AViewThatLandsBehindAKnownWallIsPulledBack) {
  // The odometry 0.1 m short of the truth: the wall seen ahead lands behind the face known,
  // where no ray went. That place is hidden by the wall, not unseen: the points miss.
  const Eigen::Vector2d pivot(3.0, 2.0), believed(3.0, 2.1);
  for (const double behind : {WallMatchParams{}.behind_m, 0.0}) {
    WallMatchParams params;
    params.behind_m = behind;
    WallMatcher m(kOrigin, kSize, params);
    std::vector<Eigen::Vector2f> truth;
    m.wall_points(wall({1.5, 3.0}, {4.5, 3.0}), truth);
    learn(m, pivot, truth);
    const WallMatch c = m.match(seen_off(truth, pivot, 0.0, {0.0, 0.1}), believed, believed);
    if (behind > 0.0) {
      ASSERT_TRUE(c.accepted);
      EXPECT_NEAR(c.dy_m, -0.1, 0.03);
    } else {
      EXPECT_FALSE(c.accepted) << c.dy_m;  // scored as unseen, they say nothing
    }
  }
}

TEST(WallMatcher, FloorsRampsAndPlatformsAreNotWalls) {
  WallMatcher m(kOrigin, kSize);
  std::vector<Eigen::Vector3f> points;
  for (double x = 0.5; x < 5.5; x += 0.05) {
    points.emplace_back(float(x), 1.0f, 0.0f);    // floor
    points.emplace_back(float(x), 2.0f, 0.339f);  // a platform's top
    points.emplace_back(float(x), 2.5f, 0.45f);   // the top mapped 0.11 m high
  }
  std::vector<Eigen::Vector2f> kept;
  m.wall_points(points, kept);
  EXPECT_TRUE(kept.empty());
}

TEST(WallMatcher, BadParametersAreRefused) {
  WallMatchParams params;
  params.settle_points = 0;
  EXPECT_THROW(WallMatcher(kOrigin, kSize, params), std::invalid_argument);
  EXPECT_THROW(WallMatcher(kOrigin, {0.0, 4.0}), std::invalid_argument);
  params = {};
  params.unseen_score = 1.5;
  EXPECT_THROW(WallMatcher(kOrigin, kSize, params), std::invalid_argument);
}

}  // namespace
}  // namespace rescue
