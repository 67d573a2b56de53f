#include "app/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robot/route_follower.hpp"

namespace rescue {

Navigator::Navigator(const ControllerParams& controller, const NavigationOptions& options,
                     Topology topology, const TraversabilityMap& map, const Eigen::Vector2d& goal_m)
    : controller_(controller),
      options_(options),
      topo_(std::move(topology)),
      map_(map),
      level_map_(map),
      goal_m_(goal_m) {
  level_map_.set_level_wheels_on_paths(true);
}

bool Navigator::on_slope(const Eigen::Vector2d& q) const {
  return map_.rises_within(q, map_.params().robot_radius_m);
}

size_t Navigator::passage_points(const Eigen::Vector2d& p) const {
  if (!options_.ramp_passages) return 0;
  const size_t count = plan_.size() + 1;  // the nodes, then the goal
  bool needed = false;
  Eigen::Vector2d from = p;
  for (size_t k = 0; k < count; ++k) {
    const Eigen::Vector2d q = leg_point(k);
    // A straight leg the graph's check lets across a ramp's slope.
    if (map_.segment_drivable(from, q) && !level_map_.segment_drivable(from, q)) needed = true;
    // The first point off the slope (or the goal) ends the passage.
    if (k + 1 == count || !on_slope(q)) return needed ? k + 1 : 0;
    // A turn on the slope.
    const Eigen::Vector2d in = q - from, out = leg_point(k + 1) - q;
    if (in.norm() > 1e-6 && out.norm() > 1e-6) {
      const double turn = std::acos(std::clamp(in.normalized().dot(out.normalized()), -1.0, 1.0));
      if (turn > deg_to_rad(options_.ramp_turn_deg)) needed = true;
    }
    from = q;
  }
  return 0;
}

void Navigator::start_leg(const Eigen::Vector2d& p, double t_s) {
  passage_.clear();
  passage_points_ = 0;
  target_m_ = to_goal_ ? goal_m_ : node_m(plan_.front());
  double length = (target_m_ - p).norm();
  if (const size_t points = passage_points(p); points > 0) {
    const Eigen::Vector2d end = leg_point(points - 1);
    // From the free cell at (or nearest) the robot to the one at (or nearest) the passage's end.
    const auto free_cell = [&](const Eigen::Vector2d& q, size_t& cell) {
      Eigen::Vector2d at = q;
      if (!level_map_.free_at(q) && !level_map_.nearest_free(q, options_.goal_snap_m, at)) {
        return false;
      }
      cell = level_map_.index(level_map_.cell_of(at));
      return true;
    };
    size_t source = 0, goal = 0;
    std::vector<size_t> cells;
    double path_m = 0.0;
    if (free_cell(p, source) && free_cell(end, goal)) {
      std::vector<std::uint8_t> target(level_map_.spec().cell_count(), 0);
      target[goal] = 1;
      cells = level_map_.path_between({source}, target, &path_m);
    }
    if (cells.empty()) {
      ++passage_paths_missing_;  // the straight legs, as planned
    } else {
      for (const size_t i : cells) passage_.push_back(level_map_.centre_of(i));
      passage_next_ = 0;
      passage_points_ = points;
      to_goal_ = points > plan_.size();
      target_m_ = end;
      length = path_m;
      ++ramp_passages_;
      next_waypoint(p);
    }
  }
  leg_start_s_ = t_s;
  leg_budget_s_ = options_.slack_s + 2.0 * length / controller_.speed_mps;
}

void Navigator::next_waypoint(const Eigen::Vector2d& p) {
  const size_t best =
      farthest_leg_point(level_map_, p, passage_, passage_next_, options_.lookahead_m);
  if (best == passage_.size()) {
    waypoint_m_ = target_m_;
    passage_next_ = passage_.size();
    return;
  }
  waypoint_m_ = passage_[best];
  passage_next_ = best + 1;
}

int Navigator::nearest_node(const Eigen::Vector2d& p, bool need_free_segment) const {
  int best = -1, best_any = -1;
  double best_d = std::numeric_limits<double>::infinity(), best_any_d = best_d;
  for (size_t i = 0; i < topo_.nodes.size(); ++i) {
    const Eigen::Vector2d q = topo_.nodes[i].position_m.head<2>();
    const double d = (q - p).norm();
    if (d < best_any_d) best_any_d = d, best_any = int(i);
    if (d < best_d && map_.segment_drivable(p, q)) best_d = d, best = int(i);
  }
  return best >= 0 || need_free_segment ? best : best_any;
}

void Navigator::finish(const std::string& reason, bool reached) {
  state_ = State::done;
  end_reason_ = reason;
  goal_reached_ = reached;
}

void Navigator::plan(const Pose2& pose, double t_s) {
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  ++replans_;
  if (!map_.free_at(goal_m_)) {
    // A goal in a cell the map does not know well enough (or too near an obstacle): the
    // nearest free point within the tolerance, else the goal is not reachable.
    Eigen::Vector2d snapped;
    if (map_.nearest_free(goal_m_, options_.goal_snap_m, snapped)) {
      goal_m_ = snapped;
      ++goal_snaps_;
    } else {
      finish("goal_not_free", false);
      return;
    }
  }
  goal_node_ = nearest_node(goal_m_, true);
  if (goal_node_ < 0) {
    finish("goal_unreachable_on_graph", false);
    return;
  }
  // From the node just reached, else (the first plan, after backing off) the nearest one a
  // straight drive reaches. Not the nearest after a node is reached: with two nodes closer
  // than twice the tolerance, the robot at the second is still nearest the first, the plan
  // from the first leads to the second, already reached, and so on for ever (the large
  // arena's maps once: 808 nodes "reached" between nodes 9 and 10 until the time ran out).
  const int start = at_node_ >= 0 ? at_node_ : nearest_node(p, false);
  at_node_ = -1;
  if (start < 0) {
    finish("no_start_node", false);
    return;
  }
  std::vector<TopoEdge> edges;
  for (const TopoEdge& e : topo_.edges) {
    if (!blocked_.count({std::min(e.a, e.b), std::max(e.a, e.b)})) edges.push_back(e);
  }
  double length = 0.0;
  plan_ = shortest_path(topo_.nodes.size(), edges, start, goal_node_, &length);
  if (plan_.empty()) {
    finish("goal_unreachable_on_graph", false);
    return;
  }
  if (first_plan_.empty()) first_plan_ = plan_, planned_length_m_ = length;
  // The first node is where the robot already is (or the node it drives to first).
  const Eigen::Vector2d first = topo_.nodes[size_t(plan_.front())].position_m.head<2>();
  if ((first - p).norm() <= controller_.waypoint_tolerance_m) {
    from_node_ = plan_.front();
    plan_.erase(plan_.begin());
  } else {
    from_node_ = -1;
  }
  to_goal_ = plan_.empty();
  if (legs_.size() < kMaxLegs) legs_.push_back({t_s, start, to_goal_ ? -1 : plan_.front()});
  start_leg(p, t_s);
  state_ = State::drive;
}

Twist Navigator::update(const Pose2& pose, double t_s) {
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  switch (state_) {
    case State::done:
      return Twist{};
    case State::plan:
      plan(pose, t_s);
      return Twist{};
    case State::hold:
      if (t_s >= until_s_) state_ = State::plan;
      return Twist{};
    case State::backoff:
      if (t_s >= until_s_) {
        state_ = State::plan;
        return Twist{};
      }
      return Twist{-options_.backoff_speed_mps, 0.0};
    case State::drive:
      break;
  }
  const double tolerance = to_goal_ ? options_.goal_tolerance_m : controller_.waypoint_tolerance_m;
  if ((target_m_ - p).norm() <= tolerance) {
    // The nodes a passage passes count as reached, without a stop at each.
    const size_t nodes = std::min(plan_.size(), std::max<size_t>(1, passage_points_));
    passage_.clear();
    passage_points_ = 0;
    if (to_goal_) {
      nodes_reached_ += int(plan_.size());
      finish("goal_reached", true);
      return Twist{};
    }
    nodes_reached_ += int(nodes);
    from_node_ = at_node_ = plan_[nodes - 1];
    plan_.erase(plan_.begin(), plan_.begin() + std::ptrdiff_t(nodes));
    if (plan_.empty()) {
      // At the goal's node: on to the goal itself.
      to_goal_ = true;
      start_leg(p, t_s);
      return Twist{};
    }
    // The study's rule: stop at each node and replan.
    state_ = State::hold;
    until_s_ = t_s + options_.node_stop_s;
    return Twist{};
  }
  if (t_s - leg_start_s_ > leg_budget_s_) {
    // Stuck (on a ramp's edge, against a wall): give up this leg's edge and replan.
    if (++tries_ > options_.max_tries) {
      finish("stuck", false);
      return Twist{};
    }
    if (from_node_ >= 0 && !plan_.empty()) {
      blocked_.insert({std::min(from_node_, plan_.front()), std::max(from_node_, plan_.front())});
    }
    state_ = State::backoff;
    until_s_ = t_s + options_.backoff_s;
    return Twist{-options_.backoff_speed_mps, 0.0};
  }
  if (!passage_.empty() && passage_next_ < passage_.size() &&
      (waypoint_m_ - p).norm() <= controller_.waypoint_tolerance_m) {
    next_waypoint(p);
  }
  const Eigen::Vector2d d = (passage_.empty() ? target_m_ : waypoint_m_) - p;
  const double error = wrap_angle_rad(std::atan2(d.y(), d.x()) - pose.yaw_rad);
  Twist twist;
  twist.omega_radps = RouteFollower::turn_rate(controller_, error);
  if (std::abs(error) <= deg_to_rad(controller_.turn_in_place_above_deg)) {
    const bool on_ramp = map_.kind_at(p) == CellKind::inclined_ramp;
    twist.v_mps =
        on_ramp ? std::min(options_.ramp_speed_mps, controller_.speed_mps) : controller_.speed_mps;
  }
  return twist;
}

nlohmann::json Navigator::report() const {
  nlohmann::json plan = nlohmann::json::array();
  for (const int i : first_plan_) plan.push_back(i);
  nlohmann::json legs = nlohmann::json::array();
  for (const Leg& leg : legs_) legs.push_back({leg.t_s, leg.start, leg.next});
  return {{"legs", legs},
          {"goal_reached", goal_reached_},
          {"end_reason", end_reason_},
          {"goal_m", {goal_m_.x(), goal_m_.y()}},
          {"goal_node", goal_node_},
          {"path_nodes", first_plan_.size()},
          {"planned_path", plan},
          {"planned_length_m", planned_length_m_},
          {"nodes_reached", nodes_reached_},
          {"replans", replans_},
          {"legs_given_up", tries_},
          {"ramp_passages", ramp_passages_},
          {"ramp_passage_paths_missing", passage_paths_missing_},
          {"goal_snapped", goal_snaps_ > 0},
          {"nearest_node_to_goal", nearest_node(goal_m_, false)}};
}

}  // namespace rescue
