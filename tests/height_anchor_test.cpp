#include "mapping/height_anchor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace rescue {
namespace {

// Points on a level patch x0..x1, y0..y1 at height z_m, every 2.5 cm (16 per 0.1 m cell), with
// a little deterministic ripple of +-4 mm (the camera's depth noise at 1.5 m).
std::vector<Eigen::Vector3f> patch(double x0, double x1, double y0, double y1, double z_m) {
  std::vector<Eigen::Vector3f> points;
  int n = 0;
  for (double y = y0 + 0.0125; y < y1; y += 0.025) {
    for (double x = x0 + 0.0125; x < x1; x += 0.025, ++n) {
      points.emplace_back(float(x), float(y), float(z_m + 0.004 * std::sin(1.7 * n)));
    }
  }
  return points;
}

std::vector<Eigen::Vector3f> shifted(std::vector<Eigen::Vector3f> points,
                                     const Eigen::Vector3f& by_m) {
  for (Eigen::Vector3f& p : points) p += by_m;
  return points;
}

const Eigen::Vector2d kOrigin(0.0, 0.0);
const Eigen::Vector2i kDims(40, 40);  // 4 m x 4 m

TEST(HeightAnchor, TheFloorSeenAgainFromTooHighGivesTheOdometrysError) {
  HeightAnchor anchor(kOrigin, kDims);
  anchor.add(patch(1.0, 3.0, 1.0, 3.0, 0.0));
  EXPECT_EQ(anchor.anchors(), 400u);
  // After a slide off a platform the odometry still believes the robot 0.3 m up.
  const std::optional<double> off = anchor.offset_m(patch(1.5, 2.5, 1.5, 2.5, 0.3));
  ASSERT_TRUE(off.has_value());
  EXPECT_NEAR(*off, 0.3, 0.005);  // the ripple averages out over the window
}

TEST(HeightAnchor, PointsOverTheWrongAnchorsDoNotSwayIt) {
  // Floor at 0 west of x 2, a platform's top at 0.34 east of it. The odometry is 0.3 m off in
  // x and 0.1 m in height: a third of the frame's platform points fall over floor anchors.
  HeightAnchor anchor(kOrigin, kDims);
  anchor.add(patch(0.5, 2.0, 1.0, 3.0, 0.0));
  anchor.add(patch(2.0, 3.5, 1.0, 3.0, 0.34));
  const auto floor = shifted(patch(1.0, 2.0, 1.0, 3.0, 0.0), {-0.3f, 0.0f, 0.1f});
  const auto top = shifted(patch(2.0, 2.9, 1.0, 3.0, 0.34), {-0.3f, 0.0f, 0.1f});
  std::vector<Eigen::Vector3f> frame = floor;
  frame.insert(frame.end(), top.begin(), top.end());
  const std::optional<double> off = anchor.offset_m(frame);
  ASSERT_TRUE(off.has_value());
  EXPECT_NEAR(*off, 0.1, 0.005);
}

TEST(HeightAnchor, ARampsSlopeGivesNoHeightForAnXYError) {
  // Floor at 0 west of x 1.5, a 15.8 deg ramp rising east of it. The odometry's height is
  // right but it believes the robot 0.2 m west of where it is: the ramp's points then stand
  // 0.057 m over the ramp's anchors they fall on, the floor's over the floor's by nothing.
  const double rise = std::tan(15.8 * M_PI / 180.0);
  const auto ramp = [rise](double x0, double x1) {
    std::vector<Eigen::Vector3f> points = patch(x0, x1, 1.0, 3.0, 0.0);
    for (Eigen::Vector3f& p : points) p.z() += float((p.x() - 1.5) * rise);
    return points;
  };
  HeightAnchorParams any_cell;
  any_cell.level_only = false;
  HeightAnchor anchor(kOrigin, kDims), any(kOrigin, kDims, any_cell);
  for (HeightAnchor* a : {&anchor, &any}) {
    a->add(patch(0.5, 1.5, 1.0, 3.0, 0.0));
    a->add(ramp(1.5, 3.5));
    EXPECT_EQ(a->anchors(), 600u);  // settled on one surface, the ramp's cells too
  }
  std::vector<Eigen::Vector3f> frame = shifted(patch(1.0, 1.5, 1.0, 3.0, 0.0), {-0.2f, 0, 0});
  const auto slope = shifted(ramp(1.7, 3.5), {-0.2f, 0.0f, 0.0f});
  frame.insert(frame.end(), slope.begin(), slope.end());  // three in four on the ramp
  const std::optional<double> off = anchor.offset_m(frame);
  ASSERT_TRUE(off.has_value());
  EXPECT_NEAR(*off, 0.0, 0.005);
  // The ramp alone: no level anchor under it.
  EXPECT_FALSE(anchor.offset_m(slope).has_value());
  // Without level_only (before session 36) the ramp's anchors take the frame: 0.057 m.
  const std::optional<double> any_off = any.offset_m(frame);
  ASSERT_TRUE(any_off.has_value());
  EXPECT_NEAR(*any_off, 0.2 * rise, 0.005);
}

TEST(HeightAnchor, AWallsFaceAnchorsNothing) {
  // A wall's face: per cell, points from the floor up to 0.6 m.
  HeightAnchor anchor(kOrigin, kDims);
  std::vector<Eigen::Vector3f> wall;
  for (double z = 0.0; z <= 0.6; z += 0.02) {
    for (double y = 1.0125; y < 3.0; y += 0.025) wall.emplace_back(2.05f, float(y), float(z));
  }
  anchor.add(wall);
  EXPECT_EQ(anchor.anchors(), 0u);
  EXPECT_FALSE(anchor.offset_m(wall).has_value());
}

TEST(HeightAnchor, AnchorsKeepTheirFirstPoints) {
  // Later points carry the drift of their time: 24 points a cell at 0, then any number at 0.2
  // leave the anchors at 0 (the settle and keep counts of HeightAnchorParams).
  HeightAnchor anchor(kOrigin, kDims);
  anchor.add(patch(1.0, 2.0, 1.0, 2.0, 0.0));
  anchor.add(patch(1.0, 2.0, 1.0, 2.0, 0.0));  // 32 a cell seen: the first 24 kept
  for (int i = 0; i < 5; ++i) anchor.add(patch(1.0, 2.0, 1.0, 2.0, 0.2));
  const std::optional<double> off = anchor.offset_m(patch(1.0, 2.0, 1.0, 2.0, 0.2));
  ASSERT_TRUE(off.has_value());
  EXPECT_NEAR(*off, 0.2, 0.005);
}

TEST(HeightAnchor, TooFewPointsOnAnchorsOrNoAgreementGiveNoOffset) {
  HeightAnchor anchor(kOrigin, kDims);
  anchor.add(patch(1.0, 3.0, 1.0, 3.0, 0.0));
  // 64 points on anchors: under min_matches (150).
  EXPECT_FALSE(anchor.offset_m(patch(1.0, 1.2, 1.0, 1.2, 0.1)).has_value());
  // Unseen ground: no anchors under it.
  EXPECT_FALSE(anchor.offset_m(patch(3.2, 3.9, 3.2, 3.9, 0.1)).has_value());
  // Three equal parts 0.1 m apart: the densest 3 cm holds a third, under min_share (0.4).
  std::vector<Eigen::Vector3f> frame = patch(1.0, 1.6, 1.0, 3.0, 0.0);
  const auto b = patch(1.6, 2.2, 1.0, 3.0, 0.1), c = patch(2.2, 2.8, 1.0, 3.0, 0.2);
  frame.insert(frame.end(), b.begin(), b.end());
  frame.insert(frame.end(), c.begin(), c.end());
  EXPECT_FALSE(anchor.offset_m(frame).has_value());
}

TEST(HeightAnchor, AfterAClimbThePointsAnchorOnlyOnceTheHeightIsMeasuredAgain) {
  HeightAnchorParams any_time;
  any_time.level_only = false;
  EXPECT_TRUE(HeightAnchor(kOrigin, kDims, any_time).trusts(false, 0.3, 1.0));
  HeightAnchor anchor(kOrigin, kDims);
  EXPECT_TRUE(anchor.trusts(true, std::nullopt, 0.0));    // the start's height is exact
  EXPECT_FALSE(anchor.trusts(false, std::nullopt, 1.0));  // climbing
  EXPECT_FALSE(anchor.trusts(true, 0.05, 5.0));           // on top, 5 cm off
  EXPECT_FALSE(anchor.trusts(true, 0.02, 6.0));
  EXPECT_TRUE(anchor.trusts(true, 0.008, 7.0));  // corrected to within 1 cm
  EXPECT_TRUE(anchor.trusts(true, 0.03, 8.0));   // trusted until the next tilt
  // Nothing anchored in view after a tilt: trusted again after resume_after_s (10 s) level.
  EXPECT_FALSE(anchor.trusts(false, std::nullopt, 20.0));
  EXPECT_FALSE(anchor.trusts(true, std::nullopt, 21.0));
  EXPECT_FALSE(anchor.trusts(true, std::nullopt, 30.9));
  EXPECT_FALSE(anchor.trusts(false, std::nullopt, 31.0));  // a tilt starts the wait again
  EXPECT_FALSE(anchor.trusts(true, std::nullopt, 32.0));
  EXPECT_FALSE(anchor.trusts(true, std::nullopt, 41.9));
  EXPECT_TRUE(anchor.trusts(true, std::nullopt, 42.0));
}

TEST(HeightAnchor, BadParametersAreRefused) {
  HeightAnchorParams params;
  params.keep_points = params.settle_points - 1;
  EXPECT_THROW(HeightAnchor(kOrigin, kDims, params), std::invalid_argument);
  EXPECT_THROW(HeightAnchor(kOrigin, Eigen::Vector2i(0, 4)), std::invalid_argument);
}

}  // namespace
}  // namespace rescue
