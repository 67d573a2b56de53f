#pragma once
// Autonomous navigation over the topological map with the source study's controller: plan with
// Dijkstra from the node nearest the robot to the node nearest the goal, drive to the next node
// at 0.2 m/s turning the short way, stop at each node and replan; slow on inclined ramps (the
// semantic label under the robot); back off and replan without an edge the robot could not
// follow in time, and give up after a stated number of tries. Where the legs would turn on an
// inclined ramp's slope or cut across it, drive the map's level-wheel path past the ramp
// instead (NavigationOptions::ramp_passages).

#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/pose.hpp"
#include "mapping/topology.hpp"
#include "mapping/traversability.hpp"
#include "robot/robot_params.hpp"

namespace rescue {

struct NavigationOptions {
  double node_stop_s = 0.5;        // standing still at each node before replanning
  double ramp_speed_mps = 0.12;    // forward speed with an inclined ramp under the robot
  double goal_tolerance_m = 0.15;  // the goal counts as reached within this
  double goal_snap_m = 0.35;       // a goal in a blocked cell moves to the nearest free one
  // A leg not finished within slack_s plus twice its length at cruise speed counts as stuck.
  double slack_s = 20.0;
  double backoff_s = 2.0;  // reversing this long after getting stuck
  double backoff_speed_mps = 0.1;
  int max_tries = 4;  // legs given up before the navigation ends as stuck
  // Ramp passages: where the legs would have the robot turn on an inclined ramp's rising part
  // (TraversabilityMap::rises_within the robot's radius of a node, with the leg after it more
  // than ramp_turn_deg off the leg before) or cross one off its slope, the robot drives the
  // map's path with level wheels (level_wheels_on_paths: on a ramp up or down its slope only)
  // to the first node of the plan past the ramp instead, and stops at none of the nodes on it.
  // A skid-steer robot turning on a slope slides down it unseen by its odometry: a route that
  // reached a node 0.35 m up the large arena's corridor bridge from the side and turned 62 deg
  // there tipped the robot over the bridge's side (session 32). Off: the study's straight legs
  // from node to node.
  bool ramp_passages = true;
  double ramp_turn_deg = 20.0;
  double lookahead_m = 1.5;  // a passage's straight legs follow its path at most this far
};

class Navigator {
 public:
  // The graph and map are copied: the navigator owns its plan. goal_m in the world frame.
  Navigator(const ControllerParams& controller, const NavigationOptions& options, Topology topology,
            const TraversabilityMap& map, const Eigen::Vector2d& goal_m);

  // The command for the controller tick at `pose` (the pose the robot steers by).
  Twist update(const Pose2& pose, double sim_time_s);
  bool done() const { return state_ == State::done; }
  bool goal_reached() const { return goal_reached_; }
  // Why navigation ended: goal_reached, goal_not_free, goal_unreachable_on_graph, no_start_node,
  // stuck; empty while it runs.
  const std::string& end_reason() const { return end_reason_; }
  // The report section `navigation` (without the driven figures the mission adds).
  nlohmann::json report() const;
  // The nodes of the first plan, in order (for pictures).
  const std::vector<int>& first_plan() const { return first_plan_; }

 private:
  enum class State { plan, drive, hold, backoff, done };
  void plan(const Pose2& pose, double t_s);
  void finish(const std::string& reason, bool reached);
  // The node nearest p that a straight drive reaches (or the nearest node, if none).
  int nearest_node(const Eigen::Vector2d& p, bool need_free_segment) const;
  Eigen::Vector2d node_m(int i) const { return topo_.nodes[size_t(i)].position_m.head<2>(); }
  // The k-th point the legs from here pass: the plan's nodes, then the goal.
  Eigen::Vector2d leg_point(size_t k) const {
    return k < plan_.size() ? node_m(plan_[k]) : goal_m_;
  }
  // A rising ramp cell lies within the robot's radius of q.
  bool on_slope(const Eigen::Vector2d& q) const;
  // Starts the leg from p to the next node (or the goal), as a ramp passage where one is needed.
  void start_leg(const Eigen::Vector2d& p, double t_s);
  // How many of the legs' points (leg_point) from p a ramp passage takes in: up to the first
  // one past the ramp; 0 where the legs need none (NavigationOptions::ramp_passages).
  size_t passage_points(const Eigen::Vector2d& p) const;
  // The passage's next straight leg: the farthest point of its path within the lookahead a
  // straight drive from p keeps level wheels to, the points taken in order.
  void next_waypoint(const Eigen::Vector2d& p);

  ControllerParams controller_;
  NavigationOptions options_;
  Topology topo_;
  TraversabilityMap map_;
  TraversabilityMap level_map_;  // map_ with level wheels on its paths: the ramp passages'
  Eigen::Vector2d goal_m_;
  State state_ = State::plan;
  std::vector<int> plan_, first_plan_;     // node indices still to visit
  std::set<std::pair<int, int>> blocked_;  // edges given up on
  int from_node_ = -1;                     // the node the current leg starts from (-1: none)
  int at_node_ = -1;      // the node just reached, where the next plan starts (-1: the nearest)
  bool to_goal_ = false;  // the current leg ends at the goal itself
  Eigen::Vector2d target_m_ = Eigen::Vector2d::Zero();
  // A ramp passage: its path (cell centres; empty for a straight leg), the first point not
  // passed yet, how many leg points it takes in, and the point steered for.
  std::vector<Eigen::Vector2d> passage_;
  size_t passage_next_ = 0, passage_points_ = 0;
  Eigen::Vector2d waypoint_m_ = Eigen::Vector2d::Zero();
  int ramp_passages_ = 0, passage_paths_missing_ = 0;
  double leg_start_s_ = 0.0, leg_budget_s_ = 0.0, until_s_ = 0.0;
  int goal_snaps_ = 0;
  int tries_ = 0, replans_ = 0, nodes_reached_ = 0, goal_node_ = -1;
  bool goal_reached_ = false;
  std::string end_reason_;
  double planned_length_m_ = 0.0;
  // Each plan: when, the node it started from and the node (or -1: the goal) it drove to
  // next; the first kMaxLegs are kept for the report.
  struct Leg {
    double t_s;
    int start, next;
  };
  static constexpr size_t kMaxLegs = 300;
  std::vector<Leg> legs_;
};

}  // namespace rescue
