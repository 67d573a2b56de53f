// Exploration: frontier extraction and scoring on hand-built maps, and the explorer driving a
// unicycle through a room it sees with a simple camera model (the real mission: the
// exploration scenarios).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "app/explorer.hpp"
#include "mapping/frontiers.hpp"

namespace rescue {
namespace {

CellSpec room_spec(int nx, int ny) {
  CellSpec spec;
  spec.dims = Eigen::Vector2i(nx, ny);
  return spec;
}

// The rooms here are level, their ramps too (labels, not heights) unless given heights z
// (m per cell): the level-ramp rule, which would take level ramps for floor, is off.
TraversabilityMap map_of(const CellSpec& spec, const std::vector<CellKind>& kind,
                         std::vector<float> z = {}) {
  TraversabilityParams params;
  params.level_ramps_are_floor = false;
  if (z.empty()) z.assign(spec.cell_count(), 0.0f);
  return TraversabilityMap(spec, kind, z, params);
}

// 6 x 3 m: floor for x < 1.5 m, a ramp rising 3 cm a cell eastwards to a 0.36 m platform at
// x 2.7, unknown past x 3 m (the large arena's corridor bridge, session 31); `falling`: the
// heights mirrored, the ramp falling towards the unknown.
TraversabilityMap ramp_to_unknown(bool falling = false) {
  const CellSpec spec = room_spec(60, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  std::vector<float> z(spec.cell_count(), 0.0f);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 30; ++x) {
      const size_t i = size_t(y) * 60 + size_t(x);
      kind[i] = x >= 15 && x < 27 ? CellKind::inclined_ramp : CellKind::floor;
      const float up = 0.03f * float(std::clamp(x - 14, 0, 12));
      z[i] = falling ? 0.36f - up : up;
    }
  }
  return map_of(spec, kind, z);
}

TEST(Frontiers, TheEdgeOfTheSeenFloorIsOneClusterWithAGoalInView) {
  // 6 x 3 m: floor seen for x < 3 m, unknown beyond.
  const CellSpec spec = room_spec(60, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) kind[size_t(y) * 60 + size_t(x)] = CellKind::floor;
  const TraversabilityMap map = map_of(spec, kind);
  std::vector<FrontierCluster> clusters = find_frontiers(map, FrontierParams{});
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].cells.size(), 30u);  // the column x = 29
  EXPECT_NEAR(clusters[0].centroid_m.x(), 2.95, 1e-9);
  const Eigen::Vector2d robot(0.5, 1.5);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of(robot))});
  FrontierParams params;
  params.view_max_m = 1.6;
  score_frontiers(map, dist, params, clusters);
  const FrontierCluster& c = clusters[0];
  ASSERT_NE(c.goal_cell, SIZE_MAX);
  const Eigen::Vector2d goal = map.centre_of(c.goal_cell);
  const double range = (goal - c.look_at_m).norm();
  EXPECT_GE(range, FrontierParams{}.view_min_m - 1e-9);
  EXPECT_LE(range, params.view_max_m + 1e-9);
  // The nearest such cell: view_max_m (1.6 m) short of the frontier along x, so about
  // 2.95 - 1.6 - 0.5 = 0.85 m from the robot (a cell either way).
  EXPECT_NEAR(c.path_m, 0.85, 0.1);
  EXPECT_GT(c.score, 0.0);
}

TEST(Frontiers, ANearClusterCountsItsCellsUpToTheNearGainCap) {
  // 12 x 6 m, floor seen for x < 3 m: one cluster of 60 cells (the column x = 29), its goal
  // about 0.85 m from the robot.
  const CellSpec spec = room_spec(120, 60);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 30; ++x) kind[size_t(y) * 120 + size_t(x)] = CellKind::floor;
  const TraversabilityMap map = map_of(spec, kind);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of({0.5, 3.0}))});
  const auto gain = [&](int near_cap, double near_m) {
    FrontierParams params;
    params.near_gain_cap_cells = near_cap;
    params.near_gain_m = near_m;
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    EXPECT_EQ(clusters.size(), 1u);
    score_frontiers(map, dist, params, clusters);
    EXPECT_NE(clusters.at(0).goal_cell, SIZE_MAX);
    EXPECT_LT(clusters[0].path_m, 1.5);
    return clusters[0].gain;
  };
  const double capped = gain(0, 4.0);
  EXPECT_NEAR(gain(150, 4.0) - capped, 20.0, 1e-9);  // 60 cells counted, not 40
  EXPECT_NEAR(gain(50, 4.0) - capped, 10.0, 1e-9);
  EXPECT_NEAR(gain(150, 0.5) - capped, 0.0, 1e-9);  // beyond near_gain_m: the usual cap
}

TEST(Frontiers, ThePathCostPowerPutsANearSmallFrontierBeforeAFarLargeOne) {
  // 10 x 3 m of floor, the robot at x 4 m; a 2 x 5-cell unknown patch west of it (14 frontier
  // cells, viewed from 1.0 m away), a 10 x 5 one east (30 cells, 2.3 m away). Power 1:
  // 14 / 2 < 30 / 3.3, the far one first; power 2: 14 / 4 > 30 / 10.9, the near one first.
  const CellSpec spec = room_spec(100, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  for (int y = 13; y < 18; ++y) {
    for (int x = 12; x < 14; ++x) kind[size_t(y) * 100 + size_t(x)] = CellKind::unknown;
    for (int x = 80; x < 90; ++x) kind[size_t(y) * 100 + size_t(x)] = CellKind::unknown;
  }
  const TraversabilityMap map = map_of(spec, kind);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of({4.05, 1.55}))});
  for (const double power : {1.0, 2.0}) {
    FrontierParams params;
    params.path_cost_power = power;
    params.goals_by_view = false;  // the nearest goals, whose paths are the figures above
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    ASSERT_EQ(clusters.size(), 2u);
    score_frontiers(map, dist, params, clusters);
    const bool near_first = clusters[0].centroid_m.x() < 4.0;
    EXPECT_EQ(near_first, power == 2.0)
        << "power " << power << ": " << clusters[0].cells.size() << " cells, path "
        << clusters[0].path_m << " m first; " << clusters[1].cells.size() << " cells, path "
        << clusters[1].path_m << " m second";
    EXPECT_NEAR(clusters[near_first ? 0 : 1].path_m, 1.0, 0.15);
    EXPECT_NEAR(clusters[near_first ? 1 : 0].path_m, 2.3, 0.15);
  }
}

TEST(Frontiers, TheTurnCostPutsAFrontierAheadBeforeOneBehind) {
  // 10 x 3 m of floor, the robot at x 5 m facing east; two 2 x 5-cell unknown patches, one
  // 2.5 m west of it and one 2.6 m east (their goals 0.9 and 1.0 m away): the west one scores
  // higher on its path alone, the east one once the half turn the west one takes counts
  // (0.4 m a radian: 1.3 m).
  const CellSpec spec = room_spec(100, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  for (int y = 13; y < 18; ++y) {
    for (int x = 23; x < 25; ++x) kind[size_t(y) * 100 + size_t(x)] = CellKind::unknown;
    for (int x = 77; x < 79; ++x) kind[size_t(y) * 100 + size_t(x)] = CellKind::unknown;
  }
  const TraversabilityMap map = map_of(spec, kind);
  const Eigen::Vector2d robot(5.05, 1.55);
  std::vector<size_t> previous;
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of(robot))}, &previous);
  for (const double cost : {0.0, 0.4}) {
    FrontierParams params;
    params.turn_cost_m_per_rad = cost;
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    ASSERT_EQ(clusters.size(), 2u);
    score_frontiers(map, dist, params, clusters);
    add_turn_costs(map, dist, previous, robot, 0.0, params, clusters);
    const bool east_first = clusters[0].centroid_m.x() > 5.0;
    EXPECT_EQ(east_first, cost > 0.0) << "turn cost " << cost << ": paths " << clusters[0].path_m
                                      << " then " << clusters[1].path_m << " m, scores "
                                      << clusters[0].score << " then " << clusters[1].score;
  }
}

TEST(Frontiers, TheTourTakesTheFrontierBehindBeforeTheTwoAhead) {
  // 16 x 3 m of floor, the robot at x 8 m facing east; 2 x 5-cell unknown patches 3 m west of
  // it and 3 m and 6 m east. The turn cost puts the near one ahead first; a tour that took it
  // first would drive back past the robot for the one behind (about 3 + 3 + 9 m against
  // 3 + 6 + 3 m): the tour takes the one behind first, then the two ahead in turn.
  const CellSpec spec = room_spec(160, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  for (int y = 13; y < 18; ++y) {
    for (const int x0 : {49, 110, 140}) {
      for (int x = x0; x < x0 + 2; ++x) kind[size_t(y) * 160 + size_t(x)] = CellKind::unknown;
    }
  }
  const TraversabilityMap map = map_of(spec, kind);
  const Eigen::Vector2d robot(8.05, 1.55);
  std::vector<size_t> previous;
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of(robot))}, &previous);
  FrontierParams params;
  std::vector<FrontierCluster> clusters = find_frontiers(map, params);
  ASSERT_EQ(clusters.size(), 3u);
  score_frontiers(map, dist, params, clusters);
  add_turn_costs(map, dist, previous, robot, 0.0, params, clusters);
  const auto x_of = [&](size_t k) { return clusters[k].centroid_m.x(); };
  EXPECT_GT(x_of(0), 8.0) << "best scored: the one ahead";
  const std::vector<size_t> tour = frontier_tour(map, clusters, {0, 1, 2}, params);
  ASSERT_EQ(tour.size(), 3u);
  EXPECT_LT(x_of(tour[0]), 8.0);
  EXPECT_LT(x_of(tour[1]), x_of(tour[2]));
  // The legs' costs: the search stops once its targets are reached, with a full one's costs.
  const size_t g0 = clusters[0].goal_cell, g2 = clusters[2].goal_cell;
  const std::vector<double> full = map.distances_from({g0});
  const std::vector<double> legs = map.costs_to(g0, {g2, g0});
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_DOUBLE_EQ(legs[0], full[g2]);
  EXPECT_GT(legs[0], 3.0);
  EXPECT_DOUBLE_EQ(legs[1], 0.0);
  // At most tour_max_clusters stops, the first candidates.
  params.tour_max_clusters = 2;
  const std::vector<size_t> two = frontier_tour(map, clusters, {0, 1, 2}, params);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(std::count(two.begin(), two.end(), 2u), 0);
}

TEST(Frontiers, TheUnknownGroundInTheTourPutsAPocketBehindBeforeTheWayOn) {
  // 20 x 3 m, the robot at x 8 m facing east: all unknown from x 11 m on (the way on), and a
  // 2 x 5-cell unknown pocket at x 3.5 m behind it. With the two frontiers alone the tour
  // takes the nearer one ahead first (either order drives the same leg between them); with
  // the unknown ground's blocks in the tour, which it must cross after either, the pocket.
  const CellSpec spec = room_spec(200, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  for (int y = 0; y < 30; ++y) {
    for (int x = 110; x < 200; ++x) kind[size_t(y) * 200 + size_t(x)] = CellKind::unknown;
    if (y >= 13 && y < 18) {
      for (int x = 35; x < 37; ++x) kind[size_t(y) * 200 + size_t(x)] = CellKind::unknown;
    }
  }
  const TraversabilityMap map = map_of(spec, kind);
  const Eigen::Vector2d robot(8.05, 1.55);
  std::vector<size_t> previous;
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of(robot))}, &previous);
  const FrontierParams params;
  std::vector<FrontierCluster> clusters = find_frontiers(map, params);
  ASSERT_EQ(clusters.size(), 2u);
  score_frontiers(map, dist, params, clusters);
  add_turn_costs(map, dist, previous, robot, 0.0, params, clusters);
  const std::vector<Eigen::Vector2d> blocks = unknown_blocks(map, params);
  // Blocks from x 10.8, 14.4 and 18.0 m (the first: 34 of its 36 columns unknown, x 11.0-14.4).
  ASSERT_EQ(blocks.size(), 3u);
  EXPECT_NEAR(blocks[0].x(), 12.7, 1e-9);
  EXPECT_TRUE(std::all_of(blocks.begin(), blocks.end(),
                          [](const Eigen::Vector2d& b) { return b.x() > 11.0; }));
  const auto x_of = [&](size_t k) { return clusters[k].centroid_m.x(); };
  EXPECT_GT(x_of(frontier_tour(map, clusters, {0, 1}, params).front()), 8.0);
  const std::vector<size_t> tour = frontier_tour(map, clusters, {0, 1}, params, blocks);
  ASSERT_EQ(tour.size(), 2u);  // the clusters only
  EXPECT_LT(x_of(tour[0]), 8.0);
}

TEST(Frontiers, TheUnknownInViewPutsADoorwayBeforeAPocketInASeenRoom) {
  // 14 x 4 m, the robot at x 6 m: a 4 x 8-cell unknown pocket in the seen floor west of it
  // (x 2.0-2.4 m: 24 frontier cells, 32 unknown), and east a wall at x 9 m with a 1 m doorway
  // (y 1.5-2.5 m), all unknown past it (10 frontier cells, the room behind them). On their
  // cells alone the pocket scores first; with the unknown each look sees, the doorway.
  const CellSpec spec = room_spec(140, 40);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  for (int y = 0; y < 40; ++y) {
    for (int x = 90; x < 140; ++x) {
      const bool doorway = x == 90 && y >= 15 && y < 25;
      kind[size_t(y) * 140 + size_t(x)] =
          x == 90 ? (doorway ? CellKind::floor : CellKind::obstacle) : CellKind::unknown;
    }
  }
  for (int y = 16; y < 24; ++y)
    for (int x = 20; x < 24; ++x) kind[size_t(y) * 140 + size_t(x)] = CellKind::unknown;
  const TraversabilityMap map = map_of(spec, kind);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of({6.05, 2.05}))});
  for (const double weight : {0.0, 0.1}) {
    FrontierParams params;
    params.unknown_gain = weight;
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    ASSERT_EQ(clusters.size(), 2u);
    score_frontiers(map, dist, params, clusters);
    const bool doorway_first = clusters[0].centroid_m.x() > 6.0;
    const FrontierCluster& doorway = clusters[doorway_first ? 0 : 1];
    const FrontierCluster& pocket = clusters[doorway_first ? 1 : 0];
    EXPECT_EQ(doorway_first, weight > 0.0)
        << "unknown gain " << weight << ": doorway " << doorway.cells.size() << " cells, "
        << doorway.unknown_in_view << " unknown, path " << doorway.path_m << " m; pocket "
        << pocket.cells.size() << " cells, " << pocket.unknown_in_view << " unknown, path "
        << pocket.path_m << " m";
    if (weight == 0.0) {
      EXPECT_EQ(doorway.unknown_in_view, 0u);  // not counted
      continue;
    }
    EXPECT_LE(pocket.unknown_in_view, 32u);
    // The room behind the doorway as far as unknown_range_m, the wall hiding the rest: less
    // than the view's whole sector past the near limit (50 deg, 0.9-3.0 m: 357 cells).
    EXPECT_GT(doorway.unknown_in_view, 100u);
    EXPECT_LT(doorway.unknown_in_view, 357u);
  }
}

TEST(Frontiers, ALookRoundCountsTheUnknownRoundUpToTheWalls) {
  // 8 x 8 m unknown but for the floor within 1 m of the robot at the middle: a look round sees
  // the ring from the near limit (0.9 m, plus the camera's 0.15 m ahead of the centre) out to
  // unknown_range_m (3 m, plus 0.15): pi (3.15^2 - 1.05^2) / 0.01 = 2771 cells, and cells the
  // ring's edges cross count too (their length, 26 m, is 264 cells). A wall 2 m east of it,
  // 4 m long, hides what lies behind it.
  const CellSpec spec = room_spec(80, 80);
  const Eigen::Vector2d robot(4.05, 4.05);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  for (size_t i = 0; i < kind.size(); ++i) {
    const Eigen::Vector2d c(0.1 * double(i % 80) + 0.05, 0.1 * double(i / 80) + 0.05);
    if ((c - robot).norm() <= 1.0) kind[i] = CellKind::floor;
  }
  const FrontierParams params;
  const size_t open = unknown_round(map_of(spec, kind), robot, params);
  EXPECT_GE(open, 2771u);
  EXPECT_LE(open, 2771u + 264u);
  for (int y = 20; y < 60; ++y) kind[size_t(y) * 80 + 60] = CellKind::obstacle;
  const size_t walled = unknown_round(map_of(spec, kind), robot, params);
  // Behind the wall (x > 6.1 m, within 3.15 m): about 250 cells, and the wall's own 40.
  EXPECT_LT(walled, open - 150);
  EXPECT_GT(walled, open - 450);
}

TEST(Frontiers, NoGoalStandsWithinTheRampClearanceOfAnInclinedRamp) {
  // The room of the first test with a 0.4 x 0.6 m patch of ramp cells where its nearest goal
  // would be (x 1.2-1.6, y 1.2-1.8), rising 3 cm a cell eastwards: the robot turns in place at
  // a goal, and beside a ramp two of its wheels stand on the slope.
  const CellSpec spec = room_spec(60, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  std::vector<float> z(spec.cell_count(), 0.0f);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 30; ++x) {
      const bool ramp = x >= 12 && x < 16 && y >= 12 && y < 18;
      kind[size_t(y) * 60 + size_t(x)] = ramp ? CellKind::inclined_ramp : CellKind::floor;
      if (ramp) z[size_t(y) * 60 + size_t(x)] = 0.02f + 0.03f * float(x - 12);
    }
  }
  const TraversabilityMap map = map_of(spec, kind, z);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of({0.55, 1.45}))});
  const auto nearest_ramp_m = [&](const Eigen::Vector2d& p) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < kind.size(); ++i)
      if (kind[i] == CellKind::inclined_ramp)
        nearest = std::min(nearest, (map.centre_of(i) - p).norm());
    return nearest;
  };
  for (const double clearance : {0.0, FrontierParams{}.goal_ramp_clearance_m}) {
    FrontierParams params;
    params.goal_ramp_clearance_m = clearance;
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    ASSERT_EQ(clusters.size(), 1u);
    score_frontiers(map, dist, params, clusters);
    ASSERT_NE(clusters[0].goal_cell, SIZE_MAX);
    const double ramp_m = nearest_ramp_m(map.centre_of(clusters[0].goal_cell));
    if (clearance == 0.0) {
      EXPECT_LT(ramp_m, 0.45) << "the nearest goal is beside the ramp";
    } else {
      EXPECT_GT(ramp_m, clearance);
    }
  }
  // A patch of ramp labels on level ground (a platform's edge the network took for a ramp)
  // keeps no goal off: the robot stands level there.
  const TraversabilityMap level = map_of(spec, kind);
  std::vector<FrontierCluster> clusters = find_frontiers(level, FrontierParams{});
  ASSERT_EQ(clusters.size(), 1u);
  score_frontiers(level, level.distances_from({level.index(level.cell_of({0.55, 1.45}))}),
                  FrontierParams{}, clusters);
  ASSERT_NE(clusters[0].goal_cell, SIZE_MAX);
  EXPECT_LT(nearest_ramp_m(level.centre_of(clusters[0].goal_cell)), 0.45);
}

TEST(Frontiers, APlatformsTopLabelledRampHoldsGoalsOnlyWithLevelRampGoals) {
  // A platform 0.4 m high (x < 3 m) the network labelled inclined ramp, level, unknown past its
  // east edge; the robot on it (as on the large arena's corridor bridge, session 31). Every
  // cell in view of the edge is a ramp cell: no goal, each refused as on an inclined ramp.
  // With level_ramp_goals a goal stands on it, 0.9-1.6 m from the edge.
  const CellSpec spec = room_spec(60, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  std::vector<float> z(spec.cell_count(), 0.0f);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 30; ++x) {
      kind[size_t(y) * 60 + size_t(x)] = CellKind::inclined_ramp;
      z[size_t(y) * 60 + size_t(x)] = 0.4f;
    }
  }
  const TraversabilityMap map = map_of(spec, kind, z);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of({0.55, 1.55}))});
  for (const bool level_ramp_goals : {false, true}) {
    FrontierParams params;
    params.level_ramp_goals = level_ramp_goals;
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    ASSERT_EQ(clusters.size(), 1u);
    score_frontiers(map, dist, params, clusters);
    const GoalRefusals why = explain_goals(map, dist, params, clusters[0]);
    EXPECT_GT(why.tried, 0u);
    EXPECT_EQ(why.tried, why.blocked + why.unreached + why.on_ramp + why.not_level + why.near_ramp +
                             why.from_unseen + why.too_near + why.behind_obstacle +
                             why.below_surface + why.usable);
    if (!level_ramp_goals) {
      EXPECT_EQ(clusters[0].goal_cell, SIZE_MAX);
      EXPECT_EQ(why.usable, 0u);
      EXPECT_GT(why.on_ramp, 0u);
    } else {
      ASSERT_NE(clusters[0].goal_cell, SIZE_MAX);
      const Eigen::Vector2d goal = map.centre_of(map.cell_at(clusters[0].goal_cell));
      EXPECT_GE(goal.x(), 3.0 - FrontierParams{}.view_max_m - 0.05);
      EXPECT_LE(goal.x(), 3.0 - FrontierParams{}.view_min_m + 0.05);
      EXPECT_GT(why.usable, 0u);
      EXPECT_EQ(why.on_ramp, 0u);
    }
  }
}

TEST(Frontiers, ARampsTopHasAGoalUpItsSlopeOnlyWithUphillGoals) {
  // ramp_to_unknown (the large arena's corridor bridge, session 31). Every cell from which
  // the camera would see the platform's edge lies on the ramp or within the ramp clearance of
  // it: no goal. With uphill_goals a goal stands on the ramp facing up it.
  const TraversabilityMap map = ramp_to_unknown();
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of({0.55, 1.55}))});
  for (const bool uphill_goals : {false, true}) {
    FrontierParams params;
    params.uphill_goals = uphill_goals;
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    ASSERT_EQ(clusters.size(), 1u);
    score_frontiers(map, dist, params, clusters);
    const GoalRefusals why = explain_goals(map, dist, params, clusters[0]);
    if (!uphill_goals) {
      EXPECT_EQ(clusters[0].goal_cell, SIZE_MAX);
      EXPECT_EQ(why.usable, 0u);
      EXPECT_GT(why.on_ramp, 0u);
      EXPECT_GT(why.near_ramp, 0u);
      continue;
    }
    ASSERT_NE(clusters[0].goal_cell, SIZE_MAX);
    EXPECT_GT(why.usable, 0u);
    const Eigen::Vector2d goal = map.centre_of(map.cell_at(clusters[0].goal_cell));
    EXPECT_EQ(map.kind_at(goal), CellKind::inclined_ramp);
    // It faces up the slope (east) to within the rule's 8 deg (and the cells' 0.1 m steps).
    const Eigen::Vector2d to = clusters[0].look_at_m - goal;
    EXPECT_LT(std::abs(std::atan2(to.y(), to.x())), 10.0 * M_PI / 180.0);
  }
  // Facing down a slope is no goal: the same map mirrored (the ramp falls towards the unknown,
  // the robot on a platform west of it) has none with uphill_goals either.
  const TraversabilityMap falling = ramp_to_unknown(true);
  FrontierParams params;
  params.uphill_goals = true;
  std::vector<FrontierCluster> clusters = find_frontiers(falling, params);
  ASSERT_EQ(clusters.size(), 1u);
  score_frontiers(falling, falling.distances_from({falling.index(falling.cell_of({0.55, 1.55}))}),
                  params, clusters);
  EXPECT_EQ(clusters[0].goal_cell, SIZE_MAX);
}

TEST(Frontiers, SmallAndIgnoredAndHiddenFrontiersAreLeftOut) {
  const CellSpec spec = room_spec(60, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  // Two unknown cells in the floor: a frontier of the 6 cells beside them, kept with a
  // minimum of 6; with 7 it is noise.
  kind[size_t(15) * 60 + 10] = kind[size_t(15) * 60 + 11] = CellKind::unknown;
  const TraversabilityMap small = map_of(spec, kind);
  FrontierParams loose;
  loose.min_cluster_cells = 6;
  EXPECT_EQ(find_frontiers(small, loose).size(), 1u);
  FrontierParams strict;
  strict.min_cluster_cells = 7;
  EXPECT_EQ(find_frontiers(small, strict).size(), 0u);
  std::vector<std::uint8_t> ignore(spec.cell_count(), 1);
  EXPECT_EQ(find_frontiers(small, loose, &ignore).size(), 0u);
  // A frontier whose only viewpoints lie behind a wall gets no goal: the wall at x = 3 splits
  // the room, the robot is left of it, the unknown patch is right beside the wall's far side.
  std::vector<CellKind> walled(spec.cell_count(), CellKind::floor);
  for (int y = 0; y < 30; ++y) walled[size_t(y) * 60 + 30] = CellKind::obstacle;
  for (int y = 10; y < 20; ++y)
    for (int x = 31; x < 33; ++x) walled[size_t(y) * 60 + size_t(x)] = CellKind::unknown;
  const TraversabilityMap split = map_of(spec, walled);
  std::vector<FrontierCluster> clusters = find_frontiers(split, FrontierParams{});
  ASSERT_EQ(clusters.size(), 1u);
  const std::vector<double> dist = split.distances_from({split.index(split.cell_of({0.5, 1.5}))});
  score_frontiers(split, dist, FrontierParams{}, clusters);
  EXPECT_EQ(clusters[0].goal_cell, SIZE_MAX);
  EXPECT_EQ(clusters[0].score, 0.0);
}

TEST(Frontiers, FloorBesideAPlatformIsNotLookedAtFromItsTop) {
  // A platform 0.34 m high (x < 3 m), the floor at its foot seen for 0.2 m (x 3-3.2 m), unknown
  // beyond; the robot on the platform. From its top the camera's lower edge meets the floor
  // only 1.5 m out (0.9 m plus 1.7 times the height), and from that far the platform's edge
  // hides the floor 0.2 m past it: no goal on the platform sees the frontier. The nearest
  // goal (goals_by_view off) stands 0.9-1.6 m from it on the platform all the same.
  const CellSpec spec = room_spec(60, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::unknown);
  std::vector<float> z(spec.cell_count(), 0.0f);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 32; ++x) {
      const size_t i = size_t(y) * 60 + size_t(x);
      kind[i] = x < 30 ? CellKind::flat_ramp : CellKind::floor;
      if (x < 30) z[i] = 0.34f;
    }
  }
  const TraversabilityMap map = map_of(spec, kind, z);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of({0.55, 1.55}))});
  for (const bool by_view : {true, false}) {
    FrontierParams params;
    params.goals_by_view = by_view;
    std::vector<FrontierCluster> clusters = find_frontiers(map, params);
    ASSERT_EQ(clusters.size(), 1u);
    score_frontiers(map, dist, params, clusters);
    if (by_view) {
      EXPECT_EQ(clusters[0].goal_cell, SIZE_MAX)
          << "goal at " << map.centre_of(clusters[0].goal_cell).transpose() << ", looking at "
          << clusters[0].look_at_m.transpose();
    } else {
      ASSERT_NE(clusters[0].goal_cell, SIZE_MAX);
      EXPECT_LT(map.centre_of(clusters[0].goal_cell).x(), 3.0);
    }
  }
}

// 6 x 3 m of floor seen but for a disc of 0.6 m round the robot at (1.55, 1.55), and past
// x = unknown_from_m: the disc's cells within 0.25 m of the robot driven on, the rest assumed
// floor (as round the start).
const Eigen::Vector2d kDiscRobot(1.55, 1.55);
TraversabilityMap room_with_assumed_disc(double unknown_from_m) {
  const CellSpec spec = room_spec(60, 30);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  std::vector<size_t> round;
  for (size_t i = 0; i < kind.size(); ++i) {
    const Eigen::Vector2d c(0.1 * double(i % 60) + 0.05, 0.1 * double(i / 60) + 0.05);
    if (c.x() > unknown_from_m) kind[i] = CellKind::unknown;
    if ((c - kDiscRobot).norm() > 0.6) continue;
    kind[i] = CellKind::unknown;
    round.push_back(i);
  }
  TraversabilityMap map = map_of(spec, kind);
  map.mark_driven({{kDiscRobot.x(), kDiscRobot.y(), 0.0}}, 0.25);
  map.assume_floor(round, 0.0);
  map.update_margins();
  return map;
}

TEST(Frontiers, GroundAssumedUnseenIsAFrontierLookedAtFromSeenGround) {
  const TraversabilityMap map = room_with_assumed_disc(std::numeric_limits<double>::infinity());
  const Eigen::Vector2d& robot = kDiscRobot;
  FrontierParams params;
  params.assumed_is_frontier = false;
  EXPECT_TRUE(find_frontiers(map, params).empty());  // nothing unknown is left
  params.assumed_is_frontier = true;
  std::vector<FrontierCluster> clusters = find_frontiers(map, params);
  ASSERT_EQ(clusters.size(), 1u);
  size_t assumed = 0;
  for (const size_t i : clusters[0].cells) assumed += map.assumed(i);
  EXPECT_EQ(assumed, clusters[0].cells.size());
  EXPECT_GT(assumed, 60u);
  const std::vector<double> dist = map.distances_from({map.index(map.cell_of(robot))});
  score_frontiers(map, dist, params, clusters);
  ASSERT_NE(clusters[0].goal_cell, SIZE_MAX);
  // Not from the driven or assumed cells, where the camera would look out of the disc.
  EXPECT_FALSE(map.unseen(clusters[0].goal_cell));
  EXPECT_GT((map.centre_of(clusters[0].goal_cell) - robot).norm(), 0.6);
  EXPECT_GE((map.centre_of(clusters[0].goal_cell) - clusters[0].look_at_m).norm(),
            FrontierParams{}.view_min_m - 1e-9);
}

TEST(Frontiers, AssumedGroundAndTheUnknownsEdgeAreClusteredApart) {
  // The same disc of assumed ground, now beside unknown space: the cells x > 2.0 m unknown,
  // the disc reaching to x = 2.15. The edge of the unknown and the assumed disc meet, but each
  // is a cluster of its own (a cluster given up is given up whole): the disc, and the edge
  // north and south of it.
  const TraversabilityMap map = room_with_assumed_disc(2.0);
  FrontierParams params;
  params.assumed_is_frontier = true;
  const std::vector<FrontierCluster> clusters = find_frontiers(map, params);
  ASSERT_EQ(clusters.size(), 3u);
  size_t of_the_disc = 0;
  for (const FrontierCluster& f : clusters) {
    size_t assumed = 0;
    for (const size_t i : f.cells) assumed += map.assumed(i);
    EXPECT_TRUE(assumed == 0 || assumed == f.cells.size()) << assumed << " of " << f.cells.size();
    of_the_disc += assumed > 0;
  }
  EXPECT_EQ(of_the_disc, 1u);
}

// A room with a wall stub; a unicycle robot; a camera that reveals the true cells between 0.8
// and 3.5 m within +-29 degrees of its heading that no obstacle cell hides.
struct FakeWorld {
  CellSpec spec = room_spec(60, 40);  // 6 x 4 m
  std::vector<CellKind> truth, known;
  Pose2 pose{0.6, 0.6, 1.57};
  bool can_move = true;
  double held_from_s = -1.0, held_until_s = -1.0;  // held still (hung on something) then
  std::function<double(const Pose2&)> pitch_at;    // the chassis' pitch there (none: level)
  std::vector<Eigen::Vector3d> track;

  explicit FakeWorld(bool enclosed = false) {
    truth.assign(spec.cell_count(), CellKind::floor);
    for (int y = 0; y < 40; ++y) {
      for (int x = 0; x < 60; ++x) {
        const bool border = x == 0 || y == 0 || x == 59 || y == 39;
        const bool stub = x == 30 && y < 24;
        const bool box = enclosed && (x == 14 || y == 14) && x <= 14 && y <= 14;
        if (border || stub || box) truth[size_t(y) * 60 + size_t(x)] = CellKind::obstacle;
      }
    }
    known.assign(spec.cell_count(), CellKind::unknown);
  }
  const TraversabilityMap truth_map() const { return map_of(spec, truth); }
  void look() {
    const TraversabilityMap t = truth_map();
    const Eigen::Vector2d c(pose.x_m, pose.y_m);
    for (size_t i = 0; i < spec.cell_count(); ++i) {
      const Eigen::Vector2d q = t.centre_of(i);
      const Eigen::Vector2d d = q - c;
      const double r = d.norm();
      if (r < 0.8 || r > 3.5) continue;
      if (std::abs(wrap_angle_rad(std::atan2(d.y(), d.x()) - pose.yaw_rad)) > deg_to_rad(29)) {
        continue;
      }
      bool hidden = false;
      for (int s = 1; s < int(r / 0.05) && !hidden; ++s) {
        const Eigen::Vector2i cell = t.cell_of(c + d * (s * 0.05 / r));
        // The unicycle has no walls to stop it: backing off, it may leave the room, and a
        // sight line from outside crosses ground off the map.
        hidden =
            !t.contains(cell) || (t.index(cell) != i && truth[t.index(cell)] == CellKind::obstacle);
      }
      if (!hidden) known[i] = truth[i];
    }
  }
  std::vector<size_t> start_floor;  // settled by the first map, as the mission does
  TraversabilityMap map() {
    TraversabilityMap m = map_of(spec, known);
    m.mark_driven(track, 0.25);
    if (start_floor.empty())
      start_floor = m.floor_round({0.6, 0.6, 0.0}, ExplorationOptions{}.start_radius_m);
    m.assume_floor(start_floor, 0.0);
    return m;
  }
  // Runs the explorer for up to `seconds`; returns the simulated time it took.
  double run(Explorer& explorer, double seconds) {
    const double dt = 1.0 / 30.0;
    int tick = 0;
    double t = 0;
    for (; t < seconds && !explorer.done(); t += dt, ++tick) {
      if (tick % 10 == 0) look();
      track.emplace_back(pose.x_m, pose.y_m, 0.0);
      const Twist u = explorer.update(pose, t, pitch_at ? pitch_at(pose) : 0.0);
      if (!can_move || (t >= held_from_s && t < held_until_s)) continue;
      pose.yaw_rad = wrap_angle_rad(pose.yaw_rad + u.omega_radps * dt);
      pose.x_m += u.v_mps * std::cos(pose.yaw_rad) * dt;
      pose.y_m += u.v_mps * std::sin(pose.yaw_rad) * dt;
    }
    return t;
  }
  // The share of the cells the robot's centre can truly reach that the map has seen.
  double coverage() const {
    const TraversabilityMap t = truth_map();
    const std::vector<std::uint8_t> reach = t.reachable_from({0.6, 0.6});
    size_t n = 0, seen = 0;
    for (size_t i = 0; i < reach.size(); ++i) {
      if (!reach[i]) continue;
      ++n;
      seen += known[i] == CellKind::floor;
    }
    return n ? double(seen) / double(n) : 0.0;
  }
};

TEST(Explorer, SeesTheWholeRoomAndEndsWhenNoFrontierIsLeft) {
  FakeWorld world;
  Explorer explorer(ControllerParams{}, ExplorationOptions{}, [&](bool) { return world.map(); });
  const double t = world.run(explorer, 900.0);
  ASSERT_TRUE(explorer.done()) << "still exploring after " << t << " s";
  EXPECT_EQ(explorer.end_reason(), "explored") << explorer.report().dump(2);
  // Everything but cells the camera's 0.8 m blind range and the wall stub's shadow can hide
  // from every viewpoint the explorer chose; measured 0.99.
  EXPECT_GE(world.coverage(), 0.95) << explorer.report().dump(2);
  EXPECT_GT(explorer.frontiers_visited(), 1);
  EXPECT_LT(t, 300.0);  // the small arena's target: the room is the same size
}

// The cells round the start (within the explorer's start_radius_m) that are truly floor and
// that the camera has seen, of all of them.
double start_seen_share(const FakeWorld& world) {
  const TraversabilityMap t = world.truth_map();
  size_t n = 0, seen = 0;
  for (size_t i = 0; i < t.spec().cell_count(); ++i) {
    if ((t.centre_of(i) - Eigen::Vector2d(0.6, 0.6)).norm() > ExplorationOptions{}.start_radius_m ||
        world.truth[i] != CellKind::floor) {
      continue;
    }
    ++n;
    seen += world.known[i] == CellKind::floor;
  }
  return double(seen) / double(n);
}

TEST(Explorer, TheGroundRoundTheStartIsLookedAtToo) {
  // The room known but for the ground round the start: the camera sees nothing nearer than
  // 0.8 m, the look round at the start leaves it unseen, and the map takes it for floor so that
  // the robot can plan from it. As a frontier it is looked at; without, only where the look
  // round left cells unknown beside the walls.
  const auto explore = [](bool assumed_is_frontier, bool goals_by_view = true) {
    FakeWorld world;
    const TraversabilityMap t = world.truth_map();
    for (size_t i = 0; i < world.spec.cell_count(); ++i) {
      if ((t.centre_of(i) - Eigen::Vector2d(0.6, 0.6)).norm() > ExplorationOptions{}.start_radius_m)
        world.known[i] = world.truth[i];
    }
    ExplorationOptions options;
    // The rule under test alone: the final rules' smaller clusters (from the first check
    // before ending) would look at what it leaves.
    options.final_min_cluster_cells = options.frontiers.min_cluster_cells;
    options.frontiers.assumed_is_frontier = assumed_is_frontier;
    options.frontiers.goals_by_view = goals_by_view;
    Explorer explorer(ControllerParams{}, options, [&](bool) { return world.map(); });
    world.run(explorer, 900.0);
    EXPECT_EQ(explorer.end_reason(), "explored") << explorer.report().dump(2);
    return start_seen_share(world);
  };
  // Measured: 0.83 of it seen, 0.59 without (each look from seen ground leaves what lies
  // within 0.8 m of the robot unseen, and a cluster under 8 cells is not looked at). The
  // nearest goals (no goals by view), which look at a cluster's near edge: 0.51, 0.27.
  const double looked = explore(true), left = explore(false);
  const double nearest = explore(true, false);
  EXPECT_GE(looked, 0.75) << left;
  EXPECT_GT(looked, left + 0.15) << left;
  EXPECT_GT(looked, nearest + 0.2) << nearest;
}

TEST(Explorer, ItsReportSaysWhereTheTimeWent) {
  // The unicycle moves exactly as commanded: the seconds driven forward and backward at the
  // controller's and the back-off's speeds give the track's length, the look round at the
  // start turns 2 pi at the full turn rate, and the states' and the motions' seconds each add
  // up to the run's time; each look round on the way (ExplorationOptions::look_round, on
  // here) turns 2 pi more.
  FakeWorld world;
  const ControllerParams controller;
  ExplorationOptions options;
  options.look_round = true;
  options.turn_rate_radps = 0.0;  // the controller's (the faster turns: their own test)
  Explorer explorer(controller, options, [&](bool) { return world.map(); });
  const double t = world.run(explorer, 900.0);
  const nlohmann::json report = explorer.report();
  const nlohmann::json& state = report["time_by_state_s"];
  const nlohmann::json& motion = report["time_by_motion_s"];
  const double dt = 1.0 / 30.0;
  double states = 0.0, motions = 0.0;
  for (const auto& [name, s] : state.items()) states += s.get<double>();
  for (const auto& [name, s] : motion.items()) motions += s.get<double>();
  // The last tick's command (the one that ended it) held for no time.
  EXPECT_NEAR(states, t - dt, 2 * dt) << report.dump(2);
  EXPECT_NEAR(motions, t - dt, 2 * dt);
  const int looks_round = report["looks_round"].get<int>();
  // Measured: one, at 39 s beside the wall stub's end, the room behind it not yet seen.
  EXPECT_GE(looks_round, 1) << report["targets"].dump();
  EXPECT_NEAR(state["spin"].get<double>(),
              (1 + looks_round) * 2 * kPi / controller.max_turn_rate_radps,
              2 * dt * (1 + looks_round));
  EXPECT_GT(motion["turning_in_place"].get<double>(), state["spin"].get<double>());
  double track_m = 0.0;
  for (size_t i = 1; i < world.track.size(); ++i)
    track_m += (world.track[i] - world.track[i - 1]).head<2>().norm();
  const double commanded_m = motion["forward"].get<double>() * controller.speed_mps +
                             motion["backward"].get<double>() * options.backoff_speed_mps;
  EXPECT_NEAR(commanded_m, track_m, 0.01) << report.dump(2);
}

TEST(Explorer, ArcsAndShortLooksTurnLessInPlaceAndSeeTheRoomAsWell) {
  // Turning while it drives up to 45 degrees of heading error, ending the look at a goal
  // within 20 degrees of the frontier (the camera sees 29 to either side) and holding 0.4 s:
  // the room is seen as well, with less time turning in place and standing (measured: 28 s
  // turning in place and 4 s still of 58 s, against 40 and 14 of 77), at the controller's
  // turn rate (at the explorer's default 1.2 rad/s the arcs turned more in place: 29.4 s
  // against 23.9).
  const auto explore = [](ExplorationOptions options) {
    options.turn_rate_radps = 0.0;
    FakeWorld world;
    Explorer explorer(ControllerParams{}, options, [&](bool) { return world.map(); });
    world.run(explorer, 900.0);
    EXPECT_EQ(explorer.end_reason(), "explored") << explorer.report().dump(2);
    EXPECT_GE(world.coverage(), 0.95) << explorer.report().dump(2);
    return explorer.report();
  };
  ExplorationOptions quick;
  quick.turn_in_place_above_deg = 45.0;
  quick.look_faced_deg = 20.0;
  quick.look_hold_s = 0.4;
  const nlohmann::json shipped = explore(ExplorationOptions{}), arcs = explore(quick);
  const auto seconds = [](const nlohmann::json& r, const char* part, const char* name) {
    return r[part][name].get<double>();
  };
  EXPECT_LT(seconds(arcs, "time_by_motion_s", "turning_in_place"),
            seconds(shipped, "time_by_motion_s", "turning_in_place"))
      << arcs.dump(2);
  // Each frontier looked at holds look_hold_s (to a tick).
  const double dt = 1.0 / 30.0;
  for (const auto& [r, hold_s] : {std::pair{&shipped, 1.0}, std::pair{&arcs, 0.4}}) {
    const int looked = (*r)["frontiers_visited"].get<int>();
    EXPECT_NEAR(seconds(*r, "time_by_state_s", "hold"), looked * hold_s, (looked + 1) * dt);
  }
}

TEST(Explorer, AFasterTurnRateTurnsTheSameTurnsInLessTime) {
  // turn_rate_radps 1.6 against the controller's 0.8: the look round at the start takes half
  // as long, the room is explored as well, in less time turning in place (measured 16.4 s
  // against 40.4 s; the fake world turns as commanded, with no skid).
  const auto explore = [](double turn_rate) {
    FakeWorld world;
    ExplorationOptions options;
    options.turn_rate_radps = turn_rate;
    Explorer explorer(ControllerParams{}, options, [&](bool) { return world.map(); });
    world.run(explorer, 900.0);
    EXPECT_EQ(explorer.end_reason(), "explored") << explorer.report().dump(2);
    EXPECT_GE(world.coverage(), 0.95) << explorer.report().dump(2);
    return explorer.report();
  };
  const nlohmann::json shipped = explore(0.0), fast = explore(1.6);
  const double dt = 1.0 / 30.0;
  EXPECT_NEAR(shipped["time_by_state_s"]["spin"].get<double>(), 2 * kPi / 0.8, 2 * dt);
  EXPECT_NEAR(fast["time_by_state_s"]["spin"].get<double>(), 2 * kPi / 1.6, 2 * dt);
  EXPECT_LT(fast["time_by_motion_s"]["turning_in_place"].get<double>(),
            0.75 * shipped["time_by_motion_s"]["turning_in_place"].get<double>())
      << fast.dump(2);
}

TEST(Explorer, ALookUpARampEndsBackingStraightDownOffItsSlope) {
  // ramp_to_unknown (rising east over x 1.5-2.7 to a 0.36 m top, unknown past x 3), the map
  // fixed. With uphill_goals the robot climbs to
  // a goal on the ramp, looks up it, then backs straight down, not turning, until the chassis
  // is off the slope, and only then plans again; without, the ramp's top has no goal.
  const TraversabilityMap map = ramp_to_unknown();
  for (const bool uphill_goals : {false, true}) {
    ExplorationOptions options;
    options.frontiers.uphill_goals = uphill_goals;
    Explorer explorer(ControllerParams{}, options, [&](bool) { return map; });
    Pose2 pose{0.55, 1.55, 0.0};
    const double dt = 1.0 / 30.0;
    double highest_x = pose.x_m, reversed_m = 0.0;
    int reversals = 0;  // runs of ticks backing
    bool backing = false, turned_backing = false, started_off_slope = false;
    for (double t = 0; t < 300.0 && !explorer.done(); t += dt) {
      const Twist u = explorer.update(pose, t);
      if (u.v_mps < 0.0) {
        if (!backing) {
          ++reversals;
          started_off_slope = started_off_slope || !explorer.on_slope(pose);
        }
        turned_backing = turned_backing || u.omega_radps != 0.0;
        reversed_m += -u.v_mps * dt;
      } else if (backing) {
        EXPECT_FALSE(explorer.on_slope(pose)) << "stopped backing at x " << pose.x_m;
      }
      backing = u.v_mps < 0.0;
      pose.yaw_rad = wrap_angle_rad(pose.yaw_rad + u.omega_radps * dt);
      pose.x_m += u.v_mps * std::cos(pose.yaw_rad) * dt;
      pose.y_m += u.v_mps * std::sin(pose.yaw_rad) * dt;
      highest_x = std::max(highest_x, pose.x_m);
    }
    ASSERT_TRUE(explorer.done());
    const nlohmann::json report = explorer.report();
    if (!uphill_goals) {
      EXPECT_EQ(report["descents"], 0);
      EXPECT_LT(highest_x, 1.5) << "it stays off the ramp";
      continue;
    }
    EXPECT_GE(report["descents"].get<int>(), 1) << report.dump(2);
    EXPECT_EQ(reversals, report["descents"].get<int>());
    EXPECT_GT(highest_x, 1.5) << "it stood on the ramp" << report["targets"].dump();
    EXPECT_FALSE(started_off_slope);
    EXPECT_FALSE(turned_backing);
    EXPECT_GT(reversed_m, 0.1);
    EXPECT_FALSE(explorer.on_slope(pose));
  }
}

TEST(Explorer, ATiltBacksOffOnlyWhereNoDropLiesBehind) {
  // A platform 0.34 m high for y >= 1 m (unknown past y 3 m), the floor below it. A tilt reflex
  // with the robot 0.2 m from the edge, its back to it: the back-off is held (backing would take a
  // wheel over the edge); 1 m from it, it backs.
  const CellSpec spec = room_spec(40, 40);
  std::vector<CellKind> kind(spec.cell_count(), CellKind::floor);
  std::vector<float> z(spec.cell_count(), 0.0f);
  for (size_t i = 0; i < z.size(); ++i) {
    if (i / 40 >= 10) z[i] = 0.34f;
    if (i / 40 >= 30) kind[i] = CellKind::unknown;  // a frontier to keep it exploring
  }
  const TraversabilityMap map = map_of(spec, kind, z);
  for (const double y : {1.2, 2.0}) {
    Explorer explorer(ControllerParams{}, ExplorationOptions{}, [&](bool) { return map; });
    // The look round at the start, turning in place, until the explorer holds its first map.
    Pose2 pose{1.5, y, M_PI / 2};
    double t = 0.0;
    for (; t < 30.0 && !explorer.map(); t += 1.0 / 30.0)
      pose.yaw_rad += explorer.update(pose, t).omega_radps / 30.0;
    ASSERT_NE(explorer.map(), nullptr);
    pose.yaw_rad = M_PI / 2;
    const Twist u = explorer.update(pose, t, 0.0, deg_to_rad(13.0));
    const nlohmann::json report = explorer.report();
    EXPECT_EQ(report["tilt_reflexes"], 1);
    if (y < 1.5) {
      EXPECT_EQ(u.v_mps, 0.0);
      EXPECT_EQ(report["backoffs_held"], 1);
    } else {
      EXPECT_LT(u.v_mps, 0.0);
      EXPECT_EQ(report["backoffs_held"], 0);
    }
  }
}

TEST(Explorer, AnEnclosedStartEndsWithThatReason) {
  FakeWorld world(true);  // walls round the start, 1.4 m a side
  Explorer explorer(ControllerParams{}, ExplorationOptions{}, [&](bool) { return world.map(); });
  world.run(explorer, 300.0);
  ASSERT_TRUE(explorer.done());
  EXPECT_EQ(explorer.end_reason(), "start_enclosed") << explorer.report().dump(2);
}

TEST(Explorer, AStartCutOffOnlyAfterTheDriveIsNoEnclosedStart) {
  // The maps join the whole room until the robot has looked at a frontier; from then on only a
  // 1 m square round the start is free (noise, a drop's margin), and nothing is unknown.
  FakeWorld world;
  Explorer* seen_by = nullptr;
  const auto source = [&](bool) {
    if (!seen_by || seen_by->frontiers_visited() == 0) return world.map();
    std::vector<CellKind> kind(world.spec.cell_count(), CellKind::obstacle);
    for (int y = 1; y <= 10; ++y) {
      for (int x = 1; x <= 10; ++x) kind[size_t(y) * 60 + size_t(x)] = CellKind::floor;
    }
    return map_of(world.spec, kind);
  };
  Explorer explorer(ControllerParams{}, ExplorationOptions{}, source);
  seen_by = &explorer;
  world.run(explorer, 600.0);
  ASSERT_TRUE(explorer.done());
  ASSERT_GE(explorer.frontiers_visited(), 1);
  // Boxed in where it stands: it backs off and tries again until it gives up.
  EXPECT_EQ(explorer.end_reason(), "stuck") << explorer.report().dump(2);
}

// A room the robot knows but for a corner far off (the explorer is on its way there), with an
// inclined ramp 1 m square at x 4-5, y 2.5-3.5; the robot tilts at each of `tilts` in turn
// facing +x, level for 3 s between (its back-off ends). Returns whether each reflex kept the
// spot ahead clear.
std::vector<bool> reflexes_block_spots(const std::vector<Eigen::Vector2d>& tilts) {
  FakeWorld world;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 60; ++x) {
      const size_t i = size_t(y) * 60 + size_t(x);
      if (x >= 40 && x < 50 && y >= 25 && y < 35) world.truth[i] = CellKind::inclined_ramp;
      if (x < 50 || y > 10) world.known[i] = world.truth[i];
    }
  }
  Explorer explorer(ControllerParams{}, ExplorationOptions{}, [&](bool) { return world.map(); });
  world.run(explorer, 20.0);
  EXPECT_FALSE(explorer.done()) << explorer.report().dump(2);
  const double dt = 1.0 / 30.0;
  double t = 20.0;
  for (const Eigen::Vector2d& at : tilts) {
    explorer.update(Pose2{at.x(), at.y(), 0.0}, t, deg_to_rad(26.0), 0.0);
    for (const double end = t + 3.0; t < end; t += dt)
      explorer.update(Pose2{at.x(), at.y(), 0.0}, t);
  }
  const nlohmann::json reflexes = explorer.report()["reflexes"];
  EXPECT_EQ(reflexes.size(), tilts.size()) << explorer.report().dump(2);
  std::vector<bool> blocked;
  for (const nlohmann::json& r : reflexes) blocked.push_back(r["spot_blocked"].get<bool>());
  return blocked;
}

bool reflex_blocks_spot(const Eigen::Vector2d& at) {
  const std::vector<bool> blocked = reflexes_block_spots({at});
  return !blocked.empty() && blocked[0];
}

TEST(Explorer, TheTiltReflexBlocksNoSpotBesideARampOrWallTheMapHolds) {
  // On open floor: a wall the map missed, kept clear.
  EXPECT_TRUE(reflex_blocks_spot({1.5, 2.0}));
  // 0.35 m from the ramp's side (a ramp's foot is a step too low for a drop) or 0.25 m from
  // the wall stub at x 3: the robot clipped what the map holds, and a spot there cuts the way.
  EXPECT_FALSE(reflex_blocks_spot({3.65, 3.0}));
  EXPECT_FALSE(reflex_blocks_spot({4.5, 2.15}));
  EXPECT_FALSE(reflex_blocks_spot({2.8, 1.0}));
}

TEST(Explorer, ATiltRepeatedBesideARampBlocksItsSpot) {
  // 0.35 m from the ramp's side a first tilt blocks nothing; a second within 0.3 m of it does
  // (what the map holds did not keep the robot off); one 0.5 m away is a first again.
  EXPECT_EQ(reflexes_block_spots({{3.65, 3.0}, {3.7, 3.1}}), (std::vector<bool>{false, true}));
  EXPECT_EQ(reflexes_block_spots({{3.65, 3.0}, {3.65, 3.5}}), (std::vector<bool>{false, false}));
}

TEST(Explorer, BoxedInByTheMarginsItPlansWithTheBodysOwn) {
  // Walls round the start, 1.4 m a side, with a 0.6 m door at x 0.5-1.1 in the north one: the
  // robot's margins (0.3 m) close it, the body's (0.25 m) leave it a way out.
  const auto explore = [](bool narrow_escape) {
    FakeWorld world(true);
    for (int x = 5; x <= 10; ++x) world.truth[size_t(14) * 60 + size_t(x)] = CellKind::floor;
    ExplorationOptions options;
    options.narrow_escape = narrow_escape;
    // Planning from the free cells round a boxed-in robot (escape_radius_m) reaches past the
    // door from beside it (the margins close the door's row only): off, so that the body's
    // margins alone let it out.
    options.escape_radius_m = 0.0;
    // The start's ground as frontier too (the default) puts looks at it between the boxed
    // robot's give-ups: off here, so that the end says what held it.
    options.frontiers.assumed_is_frontier = false;
    Explorer explorer(ControllerParams{}, options, [&](bool) { return world.map(); });
    world.run(explorer, 600.0);
    EXPECT_TRUE(explorer.done());
    // The share of the room outside the box the map has seen (from the box, only what the
    // door shows).
    size_t outside = 0, seen = 0;
    for (size_t i = 0; i < world.truth.size(); ++i) {
      const int x = int(i % 60), y = int(i / 60);
      if ((x <= 14 && y <= 14) || world.truth[i] != CellKind::floor) continue;
      ++outside;
      seen += world.known[i] == CellKind::floor;
    }
    return std::make_pair(explorer.report(), double(seen) / double(outside));
  };
  const auto [boxed, boxed_seen] = explore(false);
  // Held in the box: what it can reach is less than an enclosed start's area.
  EXPECT_EQ(boxed["end_reason"], "start_enclosed") << boxed.dump(2);
  const auto [out, out_seen] = explore(true);
  EXPECT_EQ(out["end_reason"], "explored") << out.dump(2);
  EXPECT_GE(out["narrow_legs"].get<int>(), 1);
  EXPECT_GT(out_seen, 0.95) << out.dump(2);
  EXPECT_GT(out_seen, boxed_seen + 0.3) << boxed_seen;
}

// The room known but for a pocket at its east end (x > 5.5 m, y 1.7-2.3 m), reached only
// through the gap past the wall stub (x 3, y 2.4-3.9).
bool in_pocket(int x, int y) {
  return x >= 55 && y >= 17 && y < 23;
}
FakeWorld known_but_the_pocket() {
  FakeWorld world;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 60; ++x) {
      if (!in_pocket(x, y))
        world.known[size_t(y) * 60 + size_t(x)] = world.truth[size_t(y) * 60 + size_t(x)];
    }
  }
  return world;
}
// The pocket's cells still unseen (the border's aside).
int unseen_in_pocket(const FakeWorld& world) {
  int unseen = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 59; ++x) {
      unseen += in_pocket(x, y) && world.known[size_t(y) * 60 + size_t(x)] == CellKind::unknown;
    }
  }
  return unseen;
}

TEST(Explorer, AWayClosedInTheMapOnTheDriveIsTriedAgain) {
  // The room is known but for the pocket. The gap past the stub is closed in the first two maps
  // rebuilt on the drive to each frontier cell aimed at (the margins at a doorway's walls' ends
  // flicker with their noise): given up at the first, the pocket is never seen.
  const auto explore = [](int max_unreachable, bool final_rules = false) {
    FakeWorld world = known_but_the_pocket();
    ExplorationOptions options;
    // The rule under test alone: the final rules' smaller clusters (from the first check
    // before ending) would look at what it leaves.
    if (!final_rules) options.final_min_cluster_cells = options.frontiers.min_cluster_cells;
    options.max_unreachable = max_unreachable;
    const Explorer* explorer = nullptr;
    std::map<std::pair<int, int>, int> closed;  // per cell aimed at, the maps closed on the way
    Explorer e(ControllerParams{}, options, [&](bool) {
      TraversabilityMap map = world.map();
      const nlohmann::json targets = explorer->report()["targets"];
      if (targets.empty() || targets.back()["outcome"] != "running") return map;
      const nlohmann::json& at = targets.back()["look_at_m"];
      int& n = closed[{int(at[0].get<double>() * 10), int(at[1].get<double>() * 10)}];
      if (world.pose.x_m < 2.9 && n++ < 2) {
        for (double y = 2.45; y < 3.9; y += 0.1) map.mark_obstacle({3.05, y}, 0.01);
      }
      return map;
    });
    explorer = &e;
    world.run(e, 900.0);
    EXPECT_TRUE(e.done());
    EXPECT_EQ(e.end_reason(), "explored") << e.report().dump(2);
    return std::make_pair(e.report(), unseen_in_pocket(world));
  };
  const auto [once, once_unseen] = explore(1);
  EXPECT_GT(once_unseen, 12) << once.dump(2);  // of the pocket's 24 cells (the border's aside)
  const auto [again, unseen] = explore(ExplorationOptions{}.max_unreachable);
  EXPECT_EQ(unseen, 0) << again.dump(2);
  // Given up at the first, with the final rules (the defaults: smaller clusters count once
  // the explorer runs short) the pocket is seen all the same (measured: none of it unseen).
  const auto [final_rules, final_unseen] = explore(1, true);
  EXPECT_EQ(final_unseen, 0) << final_rules.dump(2);
  EXPECT_TRUE(final_rules["final_rules_from_s"].is_number()) << final_rules.dump(2);
  EXPECT_TRUE(once["final_rules_from_s"].is_number()) << once.dump(2);  // checked, still 8
}

TEST(Explorer, ADriveThatFailsFarFromItsGoalDoesNotGiveTheFrontierUp) {
  // As above, the pocket at the room's east end is all there is left to see; on the way there,
  // 3 m from the goal, the robot tilts (a wheel up something the map does not hold), backs off,
  // and tilts there again on the next try. That tells of the way, not of the frontier: with
  // every failure a look (the rule before), the frontier is given up at the first, tried again
  // only by the second pass, given up for good at the second, and the pocket is never seen.
  const auto explore = [](double attempt_radius_m) {
    FakeWorld world = known_but_the_pocket();
    int tilts = 0;
    bool armed = true;  // re-armed once the back-off has taken it back past x 1.1
    world.pitch_at = [&](const Pose2& p) {
      armed = armed || p.x_m < 1.1;
      if (!armed || tilts == 2 || p.x_m < 1.2) return 0.0;
      ++tilts, armed = false;
      return deg_to_rad(26.0);
    };
    ExplorationOptions options;
    // The rule under test alone: the final rules' smaller clusters (from the first check
    // before ending) would look at what it leaves.
    options.final_min_cluster_cells = options.frontiers.min_cluster_cells;
    options.attempt_radius_m = attempt_radius_m;
    Explorer e(ControllerParams{}, options, [&](bool) { return world.map(); });
    world.run(e, 900.0);
    EXPECT_EQ(e.report()["tilt_reflexes"], 2) << e.report().dump(2);
    EXPECT_EQ(e.end_reason(), "explored") << e.report().dump(2);
    return std::make_pair(e.report(), unseen_in_pocket(world));
  };
  const auto [looked, looked_unseen] = explore(std::numeric_limits<double>::infinity());
  EXPECT_GT(looked_unseen, 12) << looked.dump(2);  // of the pocket's 24 cells
  const auto [on_the_way, unseen] = explore(ExplorationOptions{}.attempt_radius_m);
  EXPECT_EQ(unseen, 0) << on_the_way.dump(2);
}

TEST(Explorer, AFrontierGivenUpIsTriedAgainAfterEachPassThatSawMoreGround) {
  // As above, the pocket is all there is left to see, and every failure gives it up; the robot
  // tilts on the way there at its first two tries. The second pass tries it a second time;
  // while it does, the map learns 1.5 m^2 of ground more (a block of wall's inside, no
  // frontier), so at the next end a third pass tries again and sees the pocket. With one pass
  // only (pass_progress_m2 0: till session 31) the pocket stays unseen.
  const auto explore = [](double pass_progress_m2) {
    FakeWorld world = known_but_the_pocket();
    const auto in_block = [](int x, int y) { return x >= 1 && x <= 16 && y >= 25 && y <= 38; };
    const auto inside = [](int x, int y) { return x >= 2 && x <= 15 && y >= 26 && y <= 37; };
    for (int y = 0; y < 40; ++y) {
      for (int x = 0; x < 60; ++x) {
        const size_t i = size_t(y) * 60 + size_t(x);
        if (in_block(x, y)) world.truth[i] = CellKind::obstacle;
        if (in_block(x, y)) world.known[i] = inside(x, y) ? CellKind::unknown : CellKind::obstacle;
      }
    }
    int tilts = 0;
    bool armed = true;
    world.pitch_at = [&](const Pose2& p) {
      armed = armed || p.x_m < 1.1;
      if (!armed || tilts == 2 || p.x_m < 1.2) return 0.0;
      ++tilts, armed = false;
      return deg_to_rad(26.0);
    };
    ExplorationOptions options;
    // The rule under test alone: the final rules' smaller clusters (from the first check
    // before ending) would look at what it leaves.
    options.final_min_cluster_cells = options.frontiers.min_cluster_cells;
    options.attempt_radius_m = std::numeric_limits<double>::infinity();
    options.pass_progress_m2 = pass_progress_m2;
    const Explorer* explorer = nullptr;
    bool revealed = false;
    Explorer e(ControllerParams{}, options, [&](bool) {
      if (!revealed && explorer && explorer->report()["passes"].get<int>() >= 1) {
        revealed = true;
        for (int y = 0; y < 40; ++y)
          for (int x = 0; x < 60; ++x)
            if (inside(x, y)) world.known[size_t(y) * 60 + size_t(x)] = CellKind::obstacle;
      }
      return world.map();
    });
    explorer = &e;
    world.run(e, 900.0);
    EXPECT_EQ(e.end_reason(), "explored") << e.report().dump(2);
    EXPECT_TRUE(revealed);
    EXPECT_EQ(tilts, 2);
    return std::make_pair(e.report(), unseen_in_pocket(world));
  };
  const auto [once, once_unseen] = explore(0.0);
  EXPECT_EQ(once["passes"], 1);
  EXPECT_GT(once_unseen, 12) << once.dump(2);  // of the pocket's 24 cells
  const auto [again, unseen] = explore(1.0);
  EXPECT_EQ(again["passes"], 2) << again.dump(2);
  EXPECT_EQ(unseen, 0) << again.dump(2);
}

TEST(Explorer, ATiltHeldForManyTicksIsOneReflex) {
  FakeWorld world;
  Explorer explorer(ControllerParams{}, ExplorationOptions{}, [&](bool) { return world.map(); });
  world.run(explorer, 20.0);
  ASSERT_FALSE(explorer.done());
  // Tilted for a second longer than a back-off, as a wheel up a ramp's side holds the robot:
  // one reflex, one failure (a reflex a tick made the eight failures that end the exploration
  // stuck within 0.2 s; one each time a back-off ended still tilted, one more).
  const double dt = 1.0 / 30.0;
  double t = 20.0;
  const int ticks = int((ExplorationOptions{}.backoff_s + 1.0) / dt);
  for (int tick = 0; tick < ticks; ++tick, t += dt) {
    explorer.update(world.pose, t, deg_to_rad(26.0), 0.0);
  }
  EXPECT_EQ(explorer.report()["tilt_reflexes"], 1);
  EXPECT_FALSE(explorer.done()) << explorer.report().dump(2);
  // Level again, then a new tilt: a second one.
  explorer.update(world.pose, t, 0.0, 0.0);
  explorer.update(world.pose, t + dt, 0.0, deg_to_rad(13.0));
  EXPECT_EQ(explorer.report()["tilt_reflexes"], 2);
}

TEST(Explorer, GlimpsedVictimsAreEachLookedAtOnceFromWhereTheRobotSeesThem) {
  // Two leads the detector never confirms, listed together from the start: one right beside
  // the wall stub's far side (x 3, y < 2.4; the robot starts on the near side), one in the
  // room's north-west.
  const std::vector<Eigen::Vector2d> leads = {{3.4, 1.0}, {1.0, 3.4}};
  const auto explore = [&](bool second_looks) {
    FakeWorld world;
    ExplorationOptions options;
    options.second_looks = second_looks;
    Explorer explorer(ControllerParams{}, options, [&](bool) { return world.map(); });
    explorer.set_leads([&] { return leads; });
    world.run(explorer, 900.0);
    EXPECT_EQ(explorer.end_reason(), "explored") << explorer.report().dump(2);
    return std::make_pair(explorer.report(), world.truth_map());
  };
  const auto [off, unused] = explore(false);
  for (const nlohmann::json& t : off["targets"]) EXPECT_FALSE(t["lead"].get<bool>());
  const auto [on, truth] = explore(true);
  EXPECT_EQ(on["second_looks"]["looked_at"], 2) << on.dump(2);
  std::vector<int> looks(leads.size(), 0);
  for (const nlohmann::json& t : on["targets"]) {
    if (!t["lead"].get<bool>()) continue;
    EXPECT_EQ(t["outcome"], "lead_looked_at");
    const Eigen::Vector2d goal(t["goal_m"][0].get<double>(), t["goal_m"][1].get<double>());
    const Eigen::Vector2d at(t["look_at_m"][0].get<double>(), t["look_at_m"][1].get<double>());
    for (size_t k = 0; k < leads.size(); ++k) looks[k] += (at - leads[k]).norm() < 1e-9;
    const double range = (goal - at).norm();
    EXPECT_GE(range, ExplorationOptions{}.lead_range_min_m - 1e-9);
    EXPECT_LE(range, ExplorationOptions{}.lead_range_max_m + 1e-9);
    // No wall cell between the goal and the lead (round the stub for the first).
    for (double a = 0.0; a <= 1.0; a += 0.01) {
      EXPECT_NE(truth.kind_at(goal + a * (at - goal)), CellKind::obstacle) << goal.transpose();
    }
  }
  // Each once: a lead never confirmed is not driven to again.
  EXPECT_EQ(looks, std::vector<int>({1, 1}));
}

TEST(Explorer, HungAfterDrivingItBacksOffAndGoesOn) {
  // Held still for 40 s after 45 s of exploring (a wheel spinning on a ramp's side): it gives
  // the target up and backs off, and explores the room; held for good, it ends
  // robot_cannot_move after max_hangs + 1 watchdog firings.
  const ExplorationOptions defaults;
  FakeWorld world;
  world.held_from_s = 45.0;
  world.held_until_s = 85.0;
  Explorer explorer(ControllerParams{}, defaults, [&](bool) { return world.map(); });
  world.run(explorer, 900.0);
  EXPECT_EQ(explorer.end_reason(), "explored") << explorer.report().dump(2);
  EXPECT_GE(explorer.report()["hangs"].get<int>(), 2);
  EXPECT_GE(world.coverage(), 0.95);

  FakeWorld held;
  held.held_from_s = 45.0;
  held.held_until_s = 1e9;
  Explorer stopped(ControllerParams{}, defaults, [&](bool) { return held.map(); });
  const double t = held.run(stopped, 900.0);
  EXPECT_EQ(stopped.end_reason(), "robot_cannot_move") << stopped.report().dump(2);
  EXPECT_EQ(stopped.report()["hangs"], defaults.max_hangs + 1);
  EXPECT_LE(t, 45.0 + (defaults.max_hangs + 1) * (defaults.no_motion_s + defaults.backoff_s + 1.0));
}

TEST(Explorer, ARobotThatCannotMoveEndsWithThatReason) {
  FakeWorld world;
  world.can_move = false;
  Explorer explorer(ControllerParams{}, ExplorationOptions{}, [&](bool) { return world.map(); });
  const double t = world.run(explorer, 300.0);
  ASSERT_TRUE(explorer.done());
  EXPECT_EQ(explorer.end_reason(), "robot_cannot_move");
  EXPECT_LE(t, ExplorationOptions{}.no_motion_s + 1.0);
}

}  // namespace
}  // namespace rescue
