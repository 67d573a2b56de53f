#pragma once
// Frontiers for autonomous exploration: where the known walkable surface of a traversability
// map meets ground the camera has not seen, clustered, and for each cluster the free cell the
// robot should drive to so that its camera sees the cluster, with the path cost to get there.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mapping/traversability.hpp"

namespace rescue {

struct FrontierParams {
  // Smaller clusters are noise or not worth a drive (a few unseen cells at a wall's foot).
  int min_cluster_cells = 8;
  // The robot looks at a frontier from this far (m): the camera sees nothing nearer than
  // 0.8 m, and depth past 2 m is too coarse to settle a floor cell's height.
  double view_min_m = 0.9;
  double view_max_m = 1.6;
  // A cluster's gain is its size in cells up to this many (a long frontier along an open
  // hall is not worth a long drive more than a room's doorway). `--frontier-gain-cap`: 150 in
  // the large arena (session 30, seeds 1-4 at 1800 s) saw 0.963, 0.865, 0.741 and 0.807 of the
  // floor against 0.868, 0.849, 0.826 and 0.870: room N1's inside, seen from its doorway,
  // then outweighs the corridor ahead, but so do the rooms' leftovers 20 m back.
  int gain_cap_cells = 40;
  // A cluster whose path costs at most near_gain_m (the paths' costs, in metres) counts its
  // cells up to near_gain_cap_cells instead (when that is more; 0: off): a room seen from its
  // doorway then outweighs the corridor's frontier ahead, while the leftovers of rooms left
  // behind stay capped at gain_cap_cells (the cap of 150 for all drew the robot 20 m back to
  // them, session 30). `--near-gain-cap`; measured in session 33 (README "Exploration").
  int near_gain_cap_cells = 0;
  double near_gain_m = 4.0;
  double cost_offset_m = 1.0;  // score = gain / (path_m + cost_offset_m)^path_cost_power
  // 1: a frontier twice as far is worth half as much. 2 keeps the robot on the frontiers near
  // it: in the large arena the robot left small frontiers behind in the rooms it had explored
  // and drove 15-25 m back to them later (session 21).
  double path_cost_power = 1.0;
  // Ground the map takes for floor unseen (TraversabilityMap::assumed: round the start, which
  // the camera's blind range hides) is frontier too, looked at from seen ground: the coverage
  // counts it unseen, and three of six explorations of the small arena on a plane floor ended
  // with the start's corner never seen (88-113 cells of the reachable floor unknown). On by
  // default since session 24 (`rescue mission --no-look-at-start`: off): README "Exploration".
  bool assumed_is_frontier = true;
  // No goal within this of an inclined-ramp cell that rises (TraversabilityMap::ramp_rises;
  // not a platform's edge the network labels ramp): the robot stops within 0.15 m of its goal
  // and turns in place there, and a skid-steer robot turning with two wheels on a slope
  // slides down it unseen by its odometry (the small arena: goals on the platform's edge at
  // the east ramp's top, then 0.2 m of drift each 10 s of turns and tilt reflexes there, and
  // the robot off the ramp's side in 3 of 12 explorations). Half the robot's length over its
  // wheels (0.25 m) plus the goal tolerance (0.15 m), rounded down to whole cells; 0: only
  // the ramp's own cells.
  double goal_ramp_clearance_m = 0.4;
  // Goals on inclined-ramp cells that do not rise (TraversabilityMap::ramp_rises: a
  // platform's top the network labels ramp), level round and beyond goal_ramp_clearance_m of
  // the cells that do. Off: no goal on any inclined-ramp cell; the large arena's corridor
  // bridge, its platform labelled ramp, then has no goal in sight of the unknown past its top
  // (`rescue traversability --frontiers`: every goal refused as on a ramp, session 31).
  // Measured there (seeds 1-4 at 1800 s): 0.846, 0.888, 0.794 and 0.815 of the floor against
  // 0.868, 0.849, 0.826 and 0.870; the small and generated arenas as they were.
  bool level_ramp_goals = false;
  // Goals on a rising ramp when the frontier cell they face lies within 10 deg of the ramp's
  // fitted slope and the ramp goes on 0.45 m to either side (faces_up_slope): the robot
  // climbs to such a goal facing its look, its turn there is small, and the look ends backing
  // straight down off the slope (ExplorationOptions::descend_max_m). Off: the top of a ramp
  // has no goal below it, and the large arena's corridor bridge (its platform atop a 1.2 m ramp,
  // the strips beside it margin-blocked) kept its east half unseen in large seeds 3-4 with
  // short looks and level-ramp goals (0.40 of the floor, session 31). On with those (session
  // 32, seeds 1-4 at 1800 s): both cross, but the robot stands on the 1.2 m wide bridge more,
  // and seed 2 tipped over its platform's side (before Explorer::clear_behind held back-offs
  // towards a drop; with that, 0.863 and the goal reached: README "Exploration").
  bool uphill_goals = false;
  // The camera, as the goals are chosen: ahead of the robot's centre, its height above the
  // ground the robot stands on (the P3-AT's mount: 0.15 m ahead, 0.2 m above the chassis'
  // centre, which is 0.175 m up), and how much farther
  // out its lower edge meets ground that lies below the robot (1 / tan 30.5 deg: 8 deg of
  // pitch and half of 45 deg of vertical view). A goal on a platform sees the floor beside it
  // only past view_min_m plus 1.7 times the platform's height, and past the platform's edge.
  double camera_forward_m = 0.15;
  double camera_height_m = 0.375;
  double view_drop_ratio = 1.7;
  // Goals by what their look sees: of the goals from which some frontier cell is in view
  // (whose paths are at most view_detour_m longer than the nearest one's), the one whose look
  // sees the most cells of the cluster per metre of path (cells between the near limit and
  // view_far_m, within view_half_angle_deg of the frontier cell it faces, nothing the map
  // holds in between). Off: the nearest goal (till session 27), which looks at the near edge
  // of a cluster; the start's blind round then stayed unseen in 5 of 12 explorations of the
  // small arena (44-92 of its 1120 reachable cells: README "Exploration").
  bool goals_by_view = true;
  double view_detour_m = 1.5;
  double view_far_m = 2.0;
  double view_half_angle_deg = 25.0;  // of the camera's 29
  // The turns in place a target takes, counted as this much path per radian in its score
  // (add_turn_costs): from the robot's heading onto its path, and at its goal to face the
  // frontier. The P3-AT turns in place at about 0.5 rad/s (0.8 commanded, a third lost to
  // the skid), 2 s a radian, 0.4 m at 0.2 m/s. 0: the path alone (till session 28; in the
  // large arena the robot turned in place 500 s of its 1800, zigzagging across open rooms).
  double turn_cost_m_per_rad = 0.4;
  // The unknown ground a target's look would see, counted in its gain: each unknown cell in
  // the camera's view from the goal towards the frontier (within view_half_angle_deg, from the
  // near limit out to unknown_range_m, up to the first obstacle the map holds) adds this much
  // to the cluster's cells (those capped at gain_cap_cells). A room's doorway, a short cluster
  // with the room behind it, then outweighs a few cells left at a wall's foot nearby. 0: the
  // cluster's cells alone (till session 29; README "Exploration").
  double unknown_gain = 0.1;
  double unknown_range_m = 3.0;
  // Targets in the order of a tour (frontier_tour): the next target is the first of the
  // cheapest open tour from the robot through the goals of the best tour_max_clusters
  // clusters, not the best scored one. A greedy choice leaves a room's doorway behind for the
  // frontier ahead down a corridor and drives back to it across the arena later (the large
  // arena, session 30: room N1 seen only from its doorway at 295 s, and room S3 entered at
  // 1556 s after a 23 m drive back). Off: the best score. Measured worse there (session 30,
  // seeds 1-4 at 1800 s): 0.745, 0.795, 0.856 and 0.804 of the floor against 0.868, 0.849,
  // 0.826 and 0.870 (why is not known yet: README "Exploration", session 30).
  bool tour = false;
  int tour_max_clusters = 16;
  // The unknown ground is in the tour too, as stops it passes but never starts with: each
  // square block of tour_block_m whose cells are at least tour_block_unknown unknown, at its
  // unknown cells' centroid, its legs straight lines (the way there is not known). With the
  // frontiers alone the tour cannot tell the corridor's frontier, the whole unseen arena
  // behind it, from a room's doorway beside it (two stops, either order as cheap).
  double tour_block_m = 3.6;
  double tour_block_unknown = 0.5;
};

struct FrontierCluster {
  std::vector<size_t> cells;    // frontier cells (map cell indices)
  Eigen::Vector2d centroid_m;   // world x, y
  size_t goal_cell = SIZE_MAX;  // the free cell to view it from; SIZE_MAX: none reachable
  Eigen::Vector2d look_at_m;    // the frontier cell the goal was chosen for
  double path_m = 0.0;          // path length from the robot to the goal cell
  size_t unknown_in_view = 0;   // unknown cells the look from the goal sees (unknown_gain)
  double gain = 0.0;            // what the score divides by the path's cost
  double score = 0.0;
  double turn_rad = 0.0;  // the turns in place its drive takes (add_turn_costs)
};

// Frontier cells: walkable cells (floor, inclined or flat ramp) with an unknown 4-neighbour,
// and with assumed_is_frontier the cells the map assumes;
// clustered 8-connected, clusters under min_cluster_cells dropped. Cells where `ignore` is set
// (if given, one flag per cell) are left out.
std::vector<FrontierCluster> find_frontiers(const TraversabilityMap& map,
                                            const FrontierParams& params,
                                            const std::vector<std::uint8_t>* ignore = nullptr);

// For each cluster, the reachable free cell, level round and not on an inclined ramp (the
// robot turns there to look), between view_min_m and view_max_m of one of its cells and in
// sight of it, with the shortest path (`distance_m` from TraversabilityMap::distances_from)
// or, with goals_by_view, the most of the cluster in view per metre of path; its path length
// and score; then sorts the clusters best first (unreachable ones last, score 0).
void score_frontiers(const TraversabilityMap& map, const std::vector<double>& distance_m,
                     const FrontierParams& params, std::vector<FrontierCluster>& clusters);

// Why a cluster has the goal it has, or none: each pair of one of its cells and a cell of the
// view ring round it (view_min_m to view_max_m) counted by the first rule of score_frontiers'
// that the ring's cell fails as a goal for it, or as usable (in sight, a goal it could have).
struct GoalRefusals {
  size_t tried = 0;            // pairs inside the map
  size_t blocked = 0;          // not free: an obstacle, unknown, or blocked by the margins
  size_t unreached = 0;        // free, with no path from the robot
  size_t on_ramp = 0;          // on an inclined ramp
  size_t not_level = 0;        // not level round (TraversabilityMap::level_round)
  size_t near_ramp = 0;        // within goal_ramp_clearance_m of a rising ramp
  size_t from_unseen = 0;      // unseen ground looking at assumed ground
  size_t too_near = 0;         // nearer than the camera's lower edge meets the cell (goals_by_view)
  size_t behind_obstacle = 0;  // an obstacle cell on the line of sight
  size_t below_surface = 0;    // a known surface above the camera's line (goals_by_view)
  size_t usable = 0;
};
GoalRefusals explain_goals(const TraversabilityMap& map, const std::vector<double>& distance_m,
                           const FrontierParams& params, const FrontierCluster& cluster);

// Per cell, 1 within clearance_m (rounded down to whole cells: 0.4 m on the 0.1 m grid is 4)
// of an inclined-ramp cell that rises (TraversabilityMap::ramp_rises): where no goal stands
// (FrontierParams::goal_ramp_clearance_m); 0 m: none.
std::vector<std::uint8_t> near_rising_ramp(const TraversabilityMap& map, double clearance_m);

// The unknown cells a look round (a turn in place through 360 deg) at at_m would see, as
// unknown_in_view counts them (out to unknown_range_m, up to the first obstacle).
size_t unknown_round(const TraversabilityMap& map, const Eigen::Vector2d& at_m,
                     const FrontierParams& params);

// With turn_cost_m_per_rad > 0, the scored clusters' scores with the turns their drives take
// counted as path: from the robot's heading onto the path's first half metre (`previous`
// from the same TraversabilityMap::distances_from as distance_m), and at the goal from the
// path's last half metre to facing the frontier cell; then sorted best first again.
void add_turn_costs(const TraversabilityMap& map, const std::vector<double>& distance_m,
                    const std::vector<size_t>& previous, const Eigen::Vector2d& robot_m,
                    double yaw_rad, const FrontierParams& params,
                    std::vector<FrontierCluster>& clusters);

// The order to visit clusters in (indices into `clusters`, from `candidates`, reachable
// ones in their order, the first tour_max_clusters of them): the open tour from the robot
// through each one's goal cell that costs least, its first leg the cluster's path and turns
// (path_m, and turn_rad at turn_cost_m_per_rad), goal to goal the map's path costs. Nearest
// neighbour tours from each first cluster, the cheapest improved by moving one stop or
// reversing a stretch until neither helps; ties kept in the candidates' order. The
// unknown_stops are stops too, never the first, their legs straight lines; the order returned
// holds the clusters only.
std::vector<size_t> frontier_tour(const TraversabilityMap& map,
                                  const std::vector<FrontierCluster>& clusters,
                                  const std::vector<size_t>& candidates,
                                  const FrontierParams& params,
                                  const std::vector<Eigen::Vector2d>& unknown_stops = {});

// The tour's stops on unknown ground (FrontierParams::tour_block_m, tour_block_unknown):
// world x, y.
std::vector<Eigen::Vector2d> unknown_blocks(const TraversabilityMap& map,
                                            const FrontierParams& params);

}  // namespace rescue
