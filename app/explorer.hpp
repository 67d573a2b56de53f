#pragma once
// Autonomous exploration, the mapping drive without a route: look round at the start, then
// again and again pick the best frontier of the map as it is (mapping/frontiers.hpp; or the
// first of a tour through them, FrontierParams::tour), plan the shortest path to a cell it can
// be seen from over the traversability map, drive there with the study's controller (turn in
// place, then 0.2 m/s; slower on inclined ramps), face the frontier and replan. Ends when no
// reachable frontier is left, or with the reason it cannot go on (the mission's time budget ends it
// from outside).

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/pose.hpp"
#include "mapping/frontiers.hpp"
#include "mapping/traversability.hpp"
#include "robot/robot_params.hpp"

namespace rescue {

struct ExplorationOptions {
  // Simulated seconds the exploration may take; 0: 300 s plus 2 s per square metre of arena.
  double budget_s = 0.0;
  double replan_every_s = 4.0;  // while driving, the map is rebuilt and the target checked
  double spin_deg = 360.0;      // the look round at the start
  // At a goal the robot turns to face its frontier cell until within look_faced_deg of it
  // (the camera sees 29 deg to either side), then stands look_hold_s (the metric map takes a
  // frame at 10 Hz, the detector at 5 Hz). 20 deg and 0.4 s in the large arena (seeds 1-4 at
  // 1800 s, session 31): 150 s more driven forward in seed 1, but 0.847, 0.903, 0.404 and
  // 0.410 of the floor against 0.868, 0.849, 0.826 and 0.870 (3 and 4 never crossed the
  // corridor bridge).
  double look_faced_deg = 10.0;
  double look_hold_s = 1.0;
  // The camera sees nothing nearer than 0.8 m: the ground within this of the start, which the
  // robot stands on, is taken for floor at its height where the map has not seen it.
  double start_radius_m = 0.9;
  double lookahead_m = 2.0;  // a straight leg follows the path at most this far
  // Off inclined ramps, the robot drives on while turning up to this heading error and turns
  // in place above it (0: the controller's turn_in_place_above_deg, as on ramps; a skid-steer
  // robot turning on a slope slides down it). 45 deg in the large arena (session 31, seeds
  // 1-4 at 1800 s): 0.799, 0.865, 0.405 and 0.408 of the floor.
  double turn_in_place_above_deg = 0.0;
  double ramp_speed_mps = 0.12;
  // The explorer's turns (in place, on the way, and to face a look) up to this yaw rate
  // command (rad/s), the controller's heading gain raised in step (the same turn, faster), on
  // level ground with no ramp or step within 0.5 m (elsewhere the controller's); 0: the robot
  // file's controller (0.8 rad/s for the P3-AT, which its skid turns at about 0.5 rad/s; 1.6
  // turns it at about 1.0). The navigation and a route keep the controller's, and the
  // targets' turn cost (FrontierParams::turn_cost_m_per_rad) stays as it is. Measured worse in
  // session 34, when the corridor bridge's map was not crossable half the time; 1.2 the default
  // since session 36, with TraversabilityParams::hit_height_surfaces (README "Exploration").
  double turn_rate_radps = 1.2;
  double slack_s = 15.0;  // a leg not done in slack_s plus twice its length at speed is stuck
  double backoff_s = 2.0;
  double backoff_speed_mps = 0.1;
  // With FrontierParams::uphill_goals, a look that ends on a rising ramp backs straight down
  // it at backoff_speed_mps until the chassis is off the slope, at most this far (m), before
  // the next target is chosen: that target may lie behind, and a skid-steer robot turning on
  // a slope slides down it (large seed 3, session 32: the next goal 11 m back, a turn on the
  // corridor bridge's ramp and a 12 deg roll reflex 1.5 s later).
  double descend_max_m = 2.0;
  int max_attempts = 1;  // a frontier looked at this often and still open is given up
  // A frontier whose path the rebuilt map closed on the way this often is given up: the
  // margins at a doorway's walls flicker with the noise of their ends, and one map that closed
  // the way gave the large arena's corridor up (seed 1) and ended the exploration there.
  int max_unreachable = 3;
  // A drive that fails farther than this from its goal counts as a path closed on the way, not
  // a look: the large arena's frontier past the corridor bridge was given up after one tilt
  // 10 m from it, on a ramp in room S2 (session 20, every helping option on).
  double attempt_radius_m = 1.5;
  double give_up_radius_m = 0.5;  // frontier cells this near a given-up one are left out
  // Boxed in where it stands (less than enclosed_area_m2 reachable), the robot plans from
  // every free cell within this as well.
  double escape_radius_m = 0.6;
  // With no frontier it can reach so while boxed in, or cut off from its start (a doorway
  // closed behind it by the noise at its walls' ends), it plans the target with margins of the
  // body's radius (the traversability's body_radius_m) in place of robot_radius_m, for that target
  // only.
  bool narrow_escape = true;
  // With no frontier left that the robot's margins reach, a frontier the body's reach is
  // planned to as well (wherever the robot is), before the exploration ends explored.
  bool narrow_to_finish = false;
  // With no frontier left, the given-up ones are tried once more from where the robot is (a
  // second pass), and again at each such end after which the map knows this much more ground
  // than at the pass before (m^2; 0: once, as till session 31): a frontier given up before
  // the one pass stays given up however much the robot sees after it. It never repeats
  // without progress. (The large arena's explorations that end `explored` at 0.40 with the
  // corridor bridge uncrossed, session 31, are not this: their bridge frontiers have no goal.)
  double pass_progress_m2 = 2.0;
  int max_failures = 8;  // targets given up in a row before exploration ends stuck
  // With no frontier left and less free floor than this reachable from where the robot
  // started, and never more from where it went, the start is enclosed (m^2).
  double enclosed_area_m2 = 2.0;
  // Commanded to move this long with less than no_motion_m and 5 degrees of motion: the robot
  // cannot move. Once it has driven moved_m, it is hung on something (a wheel up a ramp's side,
  // wedged at a ramp's foot): it gives the target up and backs off, up to max_hangs times with
  // no frontier looked at between, before it ends so.
  double no_motion_s = 15.0;
  double no_motion_m = 0.05;
  double moved_m = 1.0;
  int max_hangs = 3;
  // The tilt reflex: pitched more than this (a wheel climbing a wall the map does not hold;
  // the arenas' ramps are at most 20 deg) or rolled more than max_roll_deg (one side over a
  // ramp's edge), the robot backs off and keeps clear of the spot ahead of it.
  double max_pitch_deg = 25.0;
  double max_roll_deg = 12.0;
  double reflex_block_m = 0.3;  // radius of the spot kept clear, centred half a metre ahead
  // A tilt within this of an earlier one keeps the spot ahead clear wherever it is: the map's
  // ramp or wall beside it did not keep the robot off (the small arena, seed 2 of a sweep:
  // three tilts at the east ramp's top within 0.13 m of each other, then it tipped over).
  double reflex_repeat_m = 0.3;
  // Unless an obstacle or an inclined ramp the map holds lies within this of the robot's
  // centre: then the robot clipped it (its corners reach 0.33 m; a ramp's side near its foot is
  // a step too low for a drop, 8 cm at a fifth of the way up), and blocking a spot beside it
  // only cuts the way past it (a 0.3 m spot, inflated by the margin, closes a 1.2 m passage).
  double reflex_known_m = 0.45;
  // A victim the search has found is an obstacle of this radius in the map the explorer
  // plans on, inflated by the robot's radius as any obstacle is (a lying one is 0.9 m long;
  // the tracker places it within 0.1-0.4 m; a larger spot round a false one placed on a
  // ramp's edge closes the ramp).
  double victim_block_m = 0.3;
  // Paths keep this far from obstacles and drops where they can (the traversability's
  // clearance_cost_m; 0: shortest paths).
  double path_clearance_m = 0.45;
  // Occupied voxels the segmentation holds no point of (it takes the points of every few
  // frames) get their neighbours' class this many voxels deep (fill_unclassified's passes)
  // before the explorer's map is made from them; a column of unclassified voxels alone is an
  // obstacle. A platform's top seen from the floor, at a grazing angle, ends in a band of such
  // voxels 0.3-0.5 m deep (the large arena's corridor bridge, session 37): with two passes (the
  // topology's) obstacle cells lie across its top between its classified part and the
  // unknown, no frontier is left there, and the exploration can end without crossing the
  // bridge (traced in large seed 3; seeds 6 and 10 of session 36 ended the same way, not
  // traced). With 8 (`--class-fill-passes 8`,
  // session 37, README "Exploration") the large arena's seeds 1 and 3-11 all crossed, but
  // seeds 1 and 11, which had reached 0.99 and 0.98 of the floor, reached 0.84 and 0.87: left
  // off.
  int class_fill_passes = 2;
  // The final rules: from the first time the explorer is about to end for want of frontiers
  // (its final check), the maps are made with this many fill passes instead, and clusters of
  // final_min_cluster_cells count as frontiers. A frontier the shallow fill hid is found
  // before the exploration ends (the large arena's corridor bridge: seen from the floor, the
  // far end of its platform's top is a 7-cell frontier once the band is filled), while an
  // exploration that never runs short of frontiers runs as with class_fill_passes and
  // min_cluster_cells alone (session 38). Set them to those for one rule throughout.
  int final_class_fill_passes = 8;
  int final_min_cluster_cells = 4;
  // A path's move onto an inclined ramp costs this many times its length (the
  // traversability's ramp_cost_factor): the time it takes there, the shipped controller's
  // 0.2 m/s on the floor against ramp_speed_mps (a robot file with another speed keeps this
  // figure). 1: a ramp's cells cost as the floor's.
  double ramp_cost_factor = ControllerParams{}.speed_mps / ramp_speed_mps;
  // Looks round on the way: where a turn in place through 360 deg would see more unknown
  // ground (FrontierParams::unknown_round, weighed by unknown_gain, its cost the turn at
  // turn_cost_m_per_rad) than the best frontier's score, the robot turns round where it
  // stands before the next target: on entering a room it sees the room rather than one
  // frontier of it. Not on or within goal_ramp_clearance_m of a rising ramp, and not within
  // look_round_apart_m of an earlier look round. Needs unknown_gain > 0. Off by default: in
  // the generated arena (4-6 looks round a run) the mean coverage at 401 s was 0.93 with
  // them, 0.95 without (seeds 1-4), and on the floor box a turn in place slides the chassis
  // (README "Exploration", session 29).
  bool look_round = false;
  double look_round_apart_m = 1.5;
  // Second looks: a victim the detector glimpsed too few times to report (the lead source's
  // points) is looked at once, from a reachable cell this far from it with nothing the map
  // holds in between, before the next frontier; the robot faces it for lead_hold_s.
  bool second_looks = false;
  double lead_range_min_m = 1.0;  // the camera sees nothing nearer than 0.8 m
  double lead_range_max_m = 2.0;
  double lead_hold_s = 2.0;
  FrontierParams frontiers;
};

// One target the explorer chose (kept for the report).
struct ExplorationTarget {
  double t_s = 0.0;
  Eigen::Vector2d goal_m, look_at_m;
  double path_m = 0.0;
  size_t cluster_cells = 0;
  // looked_at, frontier_gone, stuck, unreachable, tilted, hung, running, looked_round (a look
  // round, ExplorationOptions::look_round); for a second look at a victim (lead):
  // lead_looked_at, lead_confirmed (reported on the way), or the same failures.
  std::string outcome;
  bool lead = false;
  // FrontierCluster::unknown_in_view (0 unless unknown_gain); for a look round (outcome
  // looked_round, or a failure), the unknown cells round (unknown_round).
  size_t unknown_in_view = 0;
};

// The traversability rules of the map the explorer plans on, over the topology's `base`:
// level wheels on paths, ramp sides as drops, and the exploration's path clearance.
TraversabilityParams explorer_traversability(const TraversabilityParams& base,
                                             const ExplorationOptions& options);
// Found victims as obstacles of options.victim_block_m in the explorer's map, where the map
// holds no obstacle within that already (a sitting one stands as high as a wall).
void mark_found_victims(TraversabilityMap& map, const std::vector<Eigen::Vector2d>& victims_m,
                        const ExplorationOptions& options);

class Explorer {
 public:
  // The map the explorer plans on, as the maps are now; `final_check` when the explorer is
  // about to end for want of frontiers (the source should first bring its classes up to
  // date). The map may come with marks not yet in its margins: the explorer adds its own and
  // calls update_margins().
  using MapSource = std::function<TraversabilityMap(bool final_check)>;
  Explorer(const ControllerParams& controller, const ExplorationOptions& options, MapSource maps);
  // Where victims were glimpsed but not yet reported (second_looks): world x, y.
  using LeadSource = std::function<std::vector<Eigen::Vector2d>()>;
  void set_leads(LeadSource leads) { leads_ = std::move(leads); }

  // The command for the controller tick at `pose` (the pose the robot steers by) and the
  // chassis attitude the IMU reads (rad).
  Twist update(const Pose2& pose, double sim_time_s, double pitch_rad = 0.0, double roll_rad = 0.0);
  bool done() const { return state_ == State::done; }
  // explored (no reachable frontier left), start_enclosed, robot_cannot_move, stuck; empty
  // while it runs.
  const std::string& end_reason() const { return end_reason_; }
  int frontiers_visited() const { return visited_; }
  // The report section `exploration` (the mission adds coverage, time and distance).
  nlohmann::json report() const;
  // The map of the last choice (null before the first), its frontiers, and where the robot
  // last was (world x, y, by the pose it steers by).
  const TraversabilityMap* map() const { return map_ ? &*map_ : nullptr; }
  const std::vector<FrontierCluster>& frontiers() const { return clusters_; }
  const Eigen::Vector2d& last_position_m() const { return last_position_m_; }
  // True when a rising inclined-ramp cell lies under the chassis at `pose` (its 0.5 x 0.5 m
  // footprint, sampled every 0.1 m).
  bool on_slope(const Pose2& pose) const;

 private:
  enum class State { spin, plan, drive, look, hold, backoff, descend, done };
  // update() without the time accounting.
  Twist command(const Pose2& pose, double t_s, double pitch_rad, double roll_rad);
  void finish(const std::string& reason);
  void refresh_map(bool final_check);  // the map from the source, with the bumped spots
  // Rebuilds the map; picks the best reachable frontier and its path (false: none), with the
  // robot's margins or, failing them, the body's (narrow_escape).
  bool choose_target(const Pose2& pose, double t_s, bool final_check);
  // More than twice the free floor reachable from the robot is reachable from its start: the
  // map has closed a way behind it.
  bool cut_off_from_start() const;
  // Free floor the current map joins to the start (m^2).
  double start_reachable_m2() const;
  // Less than enclosed_area_m2 reachable at the last plan.
  bool boxed_in() const { return reachable_area_m2_ < options_.enclosed_area_m2; }
  // One try of that on the map as refresh_map() makes it (with the margins narrow_ says).
  bool choose_on_map(const Pose2& pose, double t_s, bool final_check);
  // The cluster's frontier was looked at (or its path closed) often enough: its cells round
  // the look are left out from now on (ignore_), and it is counted given up.
  bool given_up_here(const FrontierCluster& c);
  // A lead not looked at yet, and a cell to look at it from: that target and its path (false:
  // none).
  bool choose_lead(const Pose2& pose, double t_s);
  // A look round at p (look_round) scores higher than `best_score`, the best frontier's;
  // `unknown_cells` says what it would see where it was counted (unknown_round).
  bool look_round_wins(const Eigen::Vector2d& p, double best_score, size_t& unknown_cells) const;
  // The current target is a lead the source still lists.
  bool lead_still_open() const;
  // The shortest path from the robot to goal_cell_ on the current map, as points (false: none).
  bool plan_path(const Eigen::Vector2d& p);
  // Out of frontiers the first time: forgets the given-up ones and chooses again (false: none).
  bool second_pass(const Pose2& pose, double t_s);
  void next_waypoint(const Eigen::Vector2d& p);
  void give_up_target(const std::string& outcome);
  // One more failure in a row: backing off (its command), or the end (stuck) past max_failures.
  Twist fail_and_back_off(double t_s, const Pose2& pose);
  // No obstacle cell of the map, and no step down of more than max_step_m (a drop), lies in
  // the strip a back-off from `pose` sweeps.
  bool clear_behind(const Pose2& pose) const;
  // One more look at (or drive failed near) the current frontier, or one more time its path
  // closed (or a drive to it failed) on the way.
  void count_attempt(bool unreachable = false);
  bool target_still_open() const;
  Twist drive_to(const Pose2& pose, const Eigen::Vector2d& target) const;
  std::vector<size_t> source_cells(const Eigen::Vector2d& p) const;
  // The area (m^2) of the cells a distance field from distances_from reaches.
  double reached_area_m2(const std::vector<double>& distance_m) const;
  // The free cells within escape_radius_m of p (a robot boxed in by the map's margins).
  std::vector<size_t> free_cells_round(const Eigen::Vector2d& p) const;
  // An obstacle cell (a wall, or a spot blocked before) or an inclined ramp's cell lies within
  // radius_m of p: the map knows of something the robot may have tilted on.
  bool tilt_source_near(const Eigen::Vector2d& p, double radius_m) const;

  ControllerParams controller_;
  ControllerParams fast_;  // controller_ at options_.turn_rate_radps (turning)
  // The controller the explorer turns with at `pose`: fast_ on level ground with no ramp or
  // step within kFastTurnClearM, else controller_.
  const ControllerParams& turning(const Pose2& pose) const;
  static constexpr double kFastTurnClearM = 0.5;
  ExplorationOptions options_;
  MapSource maps_;
  LeadSource leads_;
  std::vector<Eigen::Vector2d> leads_tried_;     // each lead is driven to once
  bool lead_target_ = false;                     // the current target is a lead
  bool look_round_target_ = false;               // the current target is a look round here
  std::vector<Eigen::Vector2d> looked_round_m_;  // where the looks round were chosen
  int leads_looked_ = 0;
  std::optional<TraversabilityMap> map_;
  std::vector<FrontierCluster> clusters_;  // of the current map
  std::vector<std::uint8_t> ignore_;       // frontier cells given up
  struct Looked {
    Eigen::Vector2d at_m;
    int times = 0;        // looked at, or a drive failed near it (stuck, tilted, hung)
    int unreachable = 0;  // its path closed, or a drive failed, on the way
  };
  std::vector<Looked> looked_;
  std::vector<Eigen::Vector2d> bumped_m_;  // spots the tilt reflex keeps clear
  struct Reflex {
    double t_s;
    Eigen::Vector2d at_m;
    double pitch_deg, roll_deg;
    bool blocked;  // a spot ahead kept clear
  };
  std::vector<Reflex> reflex_log_;  // the first kMaxTargets, for the report
  Eigen::Vector2d last_position_m_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d descend_from_m_ = Eigen::Vector2d::Zero();  // where the descent began
  int reflexes_ = 0;
  int descents_ = 0;       // looks on a slope ended backing down it (FrontierParams::uphill_goals)
  int backoffs_held_ = 0;  // back-offs held still: a wall the map holds behind
  State state_ = State::spin;
  std::string end_reason_;
  // Where the simulated time went: the last tick's time, state and command, and the seconds
  // each state and each kind of motion (forward, backward, turning in place, still) held.
  double last_tick_s_ = -1.0;
  State last_state_ = State::spin;
  Twist last_twist_;
  std::array<double, 8> state_s_{};
  std::array<double, 4> motion_s_{};
  // The current target.
  size_t goal_cell_ = SIZE_MAX;
  Eigen::Vector2d goal_m_ = Eigen::Vector2d::Zero(), look_at_m_ = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> path_m_;  // cell centres from the robot to the goal
  size_t path_next_ = 0;                 // the first path point not passed yet
  Eigen::Vector2d waypoint_m_ = Eigen::Vector2d::Zero();
  double leg_start_s_ = 0.0, leg_budget_s_ = 0.0, until_s_ = 0.0, next_refresh_s_ = 0.0;
  // The spin: yaw turned so far, and the yaw at the last tick.
  double spun_rad_ = 0.0, last_yaw_rad_ = 0.0;
  bool spin_started_ = false;
  bool narrow_ = false;  // the current target planned with the body's margins
  int narrow_legs_ = 0;
  bool tilted_ = false;            // pitched or rolled past the reflex's limits at the last update
  int passes_ = 0;                 // second passes (second_pass)
  double known_at_pass_m2_ = 0.0;  // the map's known ground at the last one
  // The motion watchdog: where the robot was when it last moved, and how long since.
  Pose2 still_pose_;
  double still_since_s_ = -1.0;
  double driven_m_ = 0.0;            // the path the pose has moved along so far
  int hangs_ = 0, hangs_total_ = 0;  // watchdog firings: since the last frontier looked at, all
  int looks_round_ = 0;              // looks round done (look_round)
  int escapes_ = 0, failures_ = 0, visited_ = 0, selected_ = 0, given_up_ = 0, refreshes_ = 0,
      replans_ = 0;
  double reachable_area_m2_ = 0.0;  // free floor reachable from the robot at the last plan
  double start_area_m2_ = 0.0;      // and from its start, when it ended for want of frontiers
  double most_reachable_m2_ = 0.0;  // the most free floor reachable at any plan
  // The frontier rules in force: options_.frontiers, from final_rules_from_s_ (the first
  // final check; -1 before) with the final cluster size.
  FrontierParams frontiers_;
  double final_rules_from_s_ = -1.0;
  Eigen::Vector2d start_m_ = Eigen::Vector2d::Zero();
  std::vector<ExplorationTarget> targets_;
  static constexpr size_t kMaxTargets = 400;
};

// exploration_map.png: the explorer's last map as traversability_image draws it, the free
// cells its paths cannot join to the robot paler, frontier cells white (those of clusters too
// small or given up light
// grey), the robot a black 3 x 3 cell square.
void write_exploration_map(const std::filesystem::path& path, const Explorer& explorer);

}  // namespace rescue
