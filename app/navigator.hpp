#pragma once
// Autonomous navigation over the topological map with the source study's controller: plan with
// Dijkstra from the node nearest the robot to the node nearest the goal, drive to the next node
// at 0.2 m/s turning the short way, stop at each node and replan; slow on inclined ramps (the
// semantic label under the robot); back off and replan without an edge the robot could not
// follow in time, and give up after a stated number of tries.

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

  ControllerParams controller_;
  NavigationOptions options_;
  Topology topo_;
  TraversabilityMap map_;
  Eigen::Vector2d goal_m_;
  State state_ = State::plan;
  std::vector<int> plan_, first_plan_;     // node indices still to visit
  std::set<std::pair<int, int>> blocked_;  // edges given up on
  int from_node_ = -1;                     // the node the current leg starts from (-1: none)
  int at_node_ = -1;      // the node just reached, where the next plan starts (-1: the nearest)
  bool to_goal_ = false;  // the current leg ends at the goal itself
  Eigen::Vector2d target_m_ = Eigen::Vector2d::Zero();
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
