#include "app/explorer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "app/image_files.hpp"
#include "app/topology_mapper.hpp"
#include "robot/route_follower.hpp"

namespace rescue {

namespace {

constexpr size_t kNone = std::numeric_limits<size_t>::max();
// A frontier still counts as the one aimed at while frontier cells remain this near the cell
// the goal was chosen for (m).
constexpr double kSameFrontierM = 0.3;
constexpr double kGoalToleranceM = 0.15;
// A lead this near one tried before is that one (the tracker's merge radius).
constexpr double kSameLeadM = 0.6;
// The sight line to a lead ends this short of its point: the figure's own cells (a sitting
// one is an obstacle in the map) do not hide it.
constexpr double kLeadFigureM = 0.35;

}  // namespace

TraversabilityParams explorer_traversability(const TraversabilityParams& base,
                                             const ExplorationOptions& options) {
  TraversabilityParams params = base;
  params.level_wheels_on_paths = true;
  params.ramp_sides_are_drops = true;
  params.clearance_cost_m = options.path_clearance_m;
  params.ramp_cost_factor = options.ramp_cost_factor;
  return params;
}

void mark_found_victims(TraversabilityMap& map, const std::vector<Eigen::Vector2d>& victims_m,
                        const ExplorationOptions& options) {
  const double r = options.victim_block_m;
  for (const Eigen::Vector2d& v : victims_m) {
    if (!map.kind_within(v, r, [](CellKind k) { return k == CellKind::obstacle; })) {
      map.mark_obstacle(v, r);
    }
  }
}

Explorer::Explorer(const ControllerParams& controller, const ExplorationOptions& options,
                   MapSource maps)
    : controller_(controller), fast_(controller), options_(options), maps_(std::move(maps)) {
  frontiers_ = options_.frontiers;
  if (options_.turn_rate_radps > 0.0 && controller_.max_turn_rate_radps > 0.0) {
    fast_.heading_gain *= options_.turn_rate_radps / controller_.max_turn_rate_radps;
    fast_.max_turn_rate_radps = options_.turn_rate_radps;
  }
}

const ControllerParams& Explorer::turning(const Pose2& pose) const {
  if (!(options_.turn_rate_radps > 0.0)) return controller_;
  if (!map_) return fast_;  // the look round at the start, on the floor the robot was put on
  // Not on a ramp, nor within the chassis' reach of one or of a step: there a skid-steer robot
  // turning slides (the large arena's bridge: rolled 12 deg at its west ramp's top).
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  const Eigen::Vector2i c = map_->cell_of(p);
  if (!map_->contains(c) || !walkable(map_->kind(map_->index(c)))) return controller_;
  const float z = map_->surface_z_m(map_->index(c));
  const double step = map_->params().max_step_m;
  const bool uneven = map_->cell_within(p, kFastTurnClearM, [&](size_t i) {
    const CellKind k = map_->kind(i);
    return k == CellKind::inclined_ramp ||
           (walkable(k) && std::abs(map_->surface_z_m(i) - z) > step);
  });
  return uneven ? controller_ : fast_;
}

void Explorer::finish(const std::string& reason) {
  state_ = State::done;
  end_reason_ = reason;
  if (!targets_.empty() && targets_.back().outcome == "running") targets_.back().outcome = reason;
}

double Explorer::reached_area_m2(const std::vector<double>& distance_m) const {
  const double cell_m2 = map_->spec().resolution_m * map_->spec().resolution_m;
  return cell_m2 * double(std::count_if(distance_m.begin(), distance_m.end(),
                                        [](double d) { return std::isfinite(d); }));
}

std::vector<size_t> Explorer::source_cells(const Eigen::Vector2d& p) const {
  const Eigen::Vector2i c = map_->cell_of(p);
  if (map_->contains(c) && map_->free(map_->index(c))) return {map_->index(c)};
  // Beside a wall the robot's own cell may be blocked by the margin: the nearest free one.
  Eigen::Vector2d q;
  if (!map_->nearest_free(p, 0.5, q)) return {};
  return {map_->index(map_->cell_of(q))};
}

void Explorer::refresh_map(bool final_check) {
  map_ = maps_(final_check);
  ++refreshes_;
  ignore_.resize(map_->spec().cell_count(), 0);
  for (const Eigen::Vector2d& b : bumped_m_) map_->mark_obstacle(b, options_.reflex_block_m);
  if (narrow_) map_->set_robot_radius(map_->params().body_radius_m);
  map_->update_margins();
}

bool Explorer::tilt_source_near(const Eigen::Vector2d& p, double radius_m) const {
  return map_ && map_->kind_within(p, radius_m, [](CellKind k) {
    return k == CellKind::obstacle || k == CellKind::inclined_ramp;
  });
}

std::vector<size_t> Explorer::free_cells_round(const Eigen::Vector2d& p) const {
  const int r = int(std::ceil(options_.escape_radius_m / map_->spec().resolution_m));
  const Eigen::Vector2i c = map_->cell_of(p);
  std::vector<size_t> cells;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const Eigen::Vector2i q(c.x() + dx, c.y() + dy);
      if (dx * dx + dy * dy <= r * r && map_->contains(q) && map_->free(map_->index(q))) {
        cells.push_back(map_->index(q));
      }
    }
  }
  return cells;
}

bool Explorer::choose_target(const Pose2& pose, double t_s, bool final_check) {
  // Each target is planned with the robot's margins; where they leave it no frontier to reach
  // (boxed in by them, or a doorway the noise at its walls' ends has closed behind it), with
  // the body's, for that target only.
  for (narrow_ = false;; narrow_ = true) {
    if (choose_on_map(pose, t_s, final_check)) {
      narrow_legs_ += narrow_;
      return true;
    }
    if (narrow_ || !options_.narrow_escape) return false;
    if (!boxed_in() &&
        (clusters_.empty() || (!options_.narrow_to_finish && !cut_off_from_start()))) {
      return false;
    }
  }
}

double Explorer::start_reachable_m2() const {
  const std::vector<size_t> from_start = source_cells(start_m_);
  return from_start.empty() ? 0.0 : reached_area_m2(map_->distances_from(from_start));
}

bool Explorer::cut_off_from_start() const {
  return start_reachable_m2() > 2.0 * reachable_area_m2_;
}

bool Explorer::choose_on_map(const Pose2& pose, double t_s, bool final_check) {
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  if (final_check && final_rules_from_s_ < 0.0) {
    // Run short of frontiers once: from now on smaller clusters count too (the source takes
    // its own final rules from the same call).
    final_rules_from_s_ = t_s;
    frontiers_.min_cluster_cells = options_.final_min_cluster_cells;
  }
  refresh_map(final_check);
  clusters_ = find_frontiers(*map_, frontiers_, &ignore_);
  const std::vector<size_t> sources = source_cells(p);
  if (sources.empty()) {
    reachable_area_m2_ = 0.0;
    return false;
  }
  std::vector<size_t> previous;
  std::vector<double> dist = map_->distances_from(sources, &previous);
  reachable_area_m2_ = reached_area_m2(dist);
  if (reachable_area_m2_ < options_.enclosed_area_m2) {
    // Boxed in by the map's margins (noise beside a wall, a drop's inflated edge) where the
    // robot stands: plan from the free cells round it as well.
    const std::vector<size_t> round = free_cells_round(p);
    if (round.size() > sources.size()) {
      dist = map_->distances_from(round, &previous);
      reachable_area_m2_ = reached_area_m2(dist);
      ++escapes_;
    }
  }
  // Still boxed in: no target in the box, the body's margins first (choose_target).
  if (boxed_in() && !narrow_ && options_.narrow_escape) return false;
  most_reachable_m2_ = std::max(most_reachable_m2_, reachable_area_m2_);
  score_frontiers(*map_, dist, options_.frontiers, clusters_);
  add_turn_costs(*map_, dist, previous, p, pose.yaw_rad, options_.frontiers, clusters_);
  // Clusters looked at often enough are given up (given_up_here); of the rest, the best
  // scored one or, with a tour, the first of the tour.
  const FrontierCluster* chosen = nullptr;
  if (options_.frontiers.tour) {
    std::vector<size_t> open;
    for (size_t k = 0; k < clusters_.size() && clusters_[k].goal_cell != kNone; ++k) {
      if (!given_up_here(clusters_[k])) open.push_back(k);
    }
    if (!open.empty()) {
      const std::vector<size_t> tour = frontier_tour(*map_, clusters_, open, options_.frontiers,
                                                     unknown_blocks(*map_, options_.frontiers));
      chosen = &clusters_[tour.front()];
    }
  } else {
    for (const FrontierCluster& c : clusters_) {
      if (c.goal_cell == kNone) break;  // the unreachable ones come last
      if (given_up_here(c)) continue;
      chosen = &c;
      break;
    }
  }
  if (!chosen) return false;
  const FrontierCluster& c = *chosen;
  lead_target_ = false;
  size_t unknown_round_cells = 0;
  if (options_.look_round && !narrow_ && look_round_wins(p, c.score, unknown_round_cells)) {
    look_round_target_ = true;
    looked_round_m_.push_back(p);
    goal_m_ = look_at_m_ = p;
    ++selected_;
    if (targets_.size() < kMaxTargets) {
      targets_.push_back({t_s, p, p, 0.0, 0, "running", false, unknown_round_cells});
    }
    return true;
  }
  goal_cell_ = c.goal_cell;
  goal_m_ = map_->centre_of(goal_cell_);
  look_at_m_ = c.look_at_m;
  path_m_.clear();
  for (size_t i = goal_cell_; i != kNone; i = previous[i]) {
    path_m_.push_back(map_->centre_of(i));
  }
  std::reverse(path_m_.begin(), path_m_.end());
  path_next_ = 0;
  ++selected_;
  if (targets_.size() < kMaxTargets) {
    targets_.push_back(
        {t_s, goal_m_, look_at_m_, c.path_m, c.cells.size(), "running", false, c.unknown_in_view});
  }
  leg_start_s_ = t_s;
  leg_budget_s_ = options_.slack_s + 2.0 * c.path_m / controller_.speed_mps;
  next_refresh_s_ = t_s + options_.replan_every_s;
  return true;
}

bool Explorer::given_up_here(const FrontierCluster& c) {
  const auto looked = std::find_if(looked_.begin(), looked_.end(), [&](const Looked& l) {
    return (l.at_m - c.look_at_m).norm() <= kSameFrontierM;
  });
  if (looked == looked_.end() ||
      (looked->times < options_.max_attempts && looked->unreachable < options_.max_unreachable)) {
    return false;
  }
  // Looked at often enough: what is left there cannot be seen from where the robot goes.
  const int r = int(std::ceil(options_.give_up_radius_m / map_->spec().resolution_m));
  const Eigen::Vector2i a = map_->cell_of(looked->at_m);
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const Eigen::Vector2i q(a.x() + dx, a.y() + dy);
      if (map_->contains(q) && (dx * dx + dy * dy) <= r * r) ignore_[map_->index(q)] = 1;
    }
  }
  ++given_up_;
  return true;
}

bool Explorer::look_round_wins(const Eigen::Vector2d& p, double best_score,
                               size_t& unknown_cells) const {
  const FrontierParams& f = options_.frontiers;
  if (!(f.unknown_gain > 0.0)) return false;
  for (const Eigen::Vector2d& q : looked_round_m_) {
    if ((q - p).norm() < options_.look_round_apart_m) return false;
  }
  const Eigen::Vector2i here = map_->cell_of(p);
  if (!map_->contains(here)) return false;
  const size_t i = map_->index(here);
  if (!map_->free(i) || map_->kind(i) == CellKind::inclined_ramp || !map_->level_round(i) ||
      near_rising_ramp(*map_, f.goal_ramp_clearance_m)[i]) {
    return false;
  }
  unknown_cells = unknown_round(*map_, p, f);
  const double gain = f.unknown_gain * double(unknown_cells);
  const double cost = f.cost_offset_m + f.turn_cost_m_per_rad * 2.0 * M_PI;
  return gain / std::pow(cost, f.path_cost_power) > best_score;
}

bool Explorer::choose_lead(const Pose2& pose, double t_s) {
  if (!options_.second_looks || !leads_) return false;
  std::vector<Eigen::Vector2d> open;
  for (const Eigen::Vector2d& lead : leads_()) {
    if (std::none_of(leads_tried_.begin(), leads_tried_.end(),
                     [&](const Eigen::Vector2d& t) { return (t - lead).norm() <= kSameLeadM; })) {
      open.push_back(lead);
    }
  }
  if (open.empty()) return false;
  narrow_ = false;
  refresh_map(false);
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  const std::vector<size_t> sources = source_cells(p);
  if (sources.empty()) return false;
  std::vector<size_t> previous;
  const std::vector<double> dist = map_->distances_from(sources, &previous);
  const double res = map_->spec().resolution_m;
  const auto in_view = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& lead) {
    const Eigen::Vector2d d = lead - from;
    const double length = d.norm();
    for (double along = 0.0; along < length - kLeadFigureM; along += 0.25 * res) {
      const Eigen::Vector2i c = map_->cell_of(from + d * (along / length));
      if (!map_->contains(c) || map_->kind(map_->index(c)) == CellKind::obstacle) return false;
    }
    return true;
  };
  // Each lead's nearest cell to look from; the nearest of those is the target.
  size_t best = kNone;
  Eigen::Vector2d best_lead = Eigen::Vector2d::Zero();
  const int r = int(std::ceil(options_.lead_range_max_m / res));
  for (const Eigen::Vector2d& lead : open) {
    const Eigen::Vector2i centre = map_->cell_of(lead);
    size_t nearest = kNone;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector2i c(centre.x() + dx, centre.y() + dy);
        if (!map_->contains(c)) continue;
        const size_t i = map_->index(c);
        const double range = (map_->centre_of(i) - lead).norm();
        if (!std::isfinite(dist[i]) || range < options_.lead_range_min_m ||
            range > options_.lead_range_max_m || (nearest != kNone && dist[i] >= dist[nearest]) ||
            !in_view(map_->centre_of(i), lead)) {
          continue;
        }
        nearest = i;
      }
    }
    // Each lead once: one with no cell to look from now is not searched again at every plan.
    if (nearest == kNone) leads_tried_.push_back(lead);
    if (nearest != kNone && (best == kNone || dist[nearest] < dist[best])) {
      best = nearest, best_lead = lead;
    }
  }
  if (best == kNone) return false;
  leads_tried_.push_back(best_lead);
  lead_target_ = true;
  goal_cell_ = best;
  goal_m_ = map_->centre_of(best);
  look_at_m_ = best_lead;
  path_m_.clear();
  for (size_t i = goal_cell_; i != kNone; i = previous[i]) path_m_.push_back(map_->centre_of(i));
  std::reverse(path_m_.begin(), path_m_.end());
  path_next_ = 0;
  if (targets_.size() < kMaxTargets) {
    targets_.push_back({t_s, goal_m_, look_at_m_, dist[best], 0, "running", true});
  }
  leg_start_s_ = t_s;
  leg_budget_s_ = options_.slack_s + 2.0 * dist[best] / controller_.speed_mps;
  next_refresh_s_ = t_s + options_.replan_every_s;
  return true;
}

bool Explorer::lead_still_open() const {
  if (!leads_) return false;
  const std::vector<Eigen::Vector2d> leads = leads_();
  return std::any_of(leads.begin(), leads.end(), [&](const Eigen::Vector2d& l) {
    return (l - look_at_m_).norm() <= kSameLeadM;
  });
}

bool Explorer::plan_path(const Eigen::Vector2d& p) {
  if (goal_cell_ >= map_->spec().cell_count() || !map_->free(goal_cell_)) return false;
  std::vector<std::uint8_t> target(map_->spec().cell_count(), 0);
  target[goal_cell_] = 1;
  std::vector<size_t> cells = map_->path_between(source_cells(p), target);
  if (cells.empty()) {
    // Boxed in by the map's margins where it stands: from the free cells round it.
    cells = map_->path_between(free_cells_round(p), target);
  }
  if (cells.empty()) return false;
  path_m_.clear();
  for (const size_t i : cells) path_m_.push_back(map_->centre_of(i));
  path_next_ = 0;
  ++replans_;
  return true;
}

bool Explorer::second_pass(const Pose2& pose, double t_s) {
  // At the end: the frontiers given up, from where the robot is now (a frontier no goal could
  // clear then may be seen from a way opened since); again at each end after which the map
  // knows pass_progress_m2 more ground than at the pass before (never with no progress).
  if (looked_.empty() && given_up_ == 0) return false;
  const double known_m2 = map_ ? map_->known_area_m2() : 0.0;
  if (passes_ > 0 && (options_.pass_progress_m2 <= 0.0 ||
                      known_m2 < known_at_pass_m2_ + options_.pass_progress_m2)) {
    return false;
  }
  ++passes_;
  known_at_pass_m2_ = known_m2;
  looked_.clear();
  std::fill(ignore_.begin(), ignore_.end(), 0);
  return choose_target(pose, t_s, false);
}

void Explorer::next_waypoint(const Eigen::Vector2d& p) {
  const size_t best = farthest_leg_point(*map_, p, path_m_, path_next_, options_.lookahead_m);
  if (best == path_m_.size()) {
    waypoint_m_ = goal_m_;
    path_next_ = path_m_.size();
    return;
  }
  waypoint_m_ = path_m_[best];
  path_next_ = best + 1;
}

bool Explorer::target_still_open() const {
  for (const FrontierCluster& c : clusters_) {
    for (const size_t i : c.cells) {
      if ((map_->centre_of(i) - look_at_m_).norm() <= kSameFrontierM) {
        return true;
      }
    }
  }
  return false;
}

void Explorer::give_up_target(const std::string& outcome) {
  if (!targets_.empty() && targets_.back().outcome == "running") targets_.back().outcome = outcome;
  // As a look (the map may open the way later, not for ever); a path closed on the way counts
  // apart, and so does a drive that failed far from its goal (a tilt, a hang or the leg's time
  // run out on the way): it tells of the way, not of the frontier.
  const bool on_the_way =
      outcome == "unreachable" || (last_position_m_ - goal_m_).norm() > options_.attempt_radius_m;
  if (!lead_target_) count_attempt(on_the_way);
}

void Explorer::count_attempt(bool unreachable) {
  auto looked = std::find_if(looked_.begin(), looked_.end(), [&](const Looked& l) {
    return (l.at_m - look_at_m_).norm() <= kSameFrontierM;
  });
  if (looked == looked_.end()) looked = looked_.insert(looked_.end(), Looked{look_at_m_});
  ++(unreachable ? looked->unreachable : looked->times);
}

Twist Explorer::drive_to(const Pose2& pose, const Eigen::Vector2d& target) const {
  const Eigen::Vector2d d = target - Eigen::Vector2d(pose.x_m, pose.y_m);
  const double error = wrap_angle_rad(std::atan2(d.y(), d.x()) - pose.yaw_rad);
  Twist twist;
  twist.omega_radps = RouteFollower::turn_rate(turning(pose), error);
  const bool on_ramp = map_ && map_->kind_at({pose.x_m, pose.y_m}) == CellKind::inclined_ramp;
  const double in_place_above_deg = on_ramp || options_.turn_in_place_above_deg <= 0.0
                                        ? controller_.turn_in_place_above_deg
                                        : options_.turn_in_place_above_deg;
  if (std::abs(error) <= deg_to_rad(in_place_above_deg)) {
    twist.v_mps =
        on_ramp ? std::min(options_.ramp_speed_mps, controller_.speed_mps) : controller_.speed_mps;
  }
  return twist;
}

bool Explorer::on_slope(const Pose2& pose) const {
  if (!map_) return false;
  const Eigen::Vector2d ahead(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad)),
      side(-ahead.y(), ahead.x());
  for (double along = -0.25; along <= 0.25 + 1e-9; along += 0.1) {
    for (double across = -0.25; across <= 0.25 + 1e-9; across += 0.1) {
      const Eigen::Vector2i c =
          map_->cell_of(Eigen::Vector2d(pose.x_m, pose.y_m) + along * ahead + across * side);
      if (map_->contains(c) && map_->ramp_rises(map_->index(c))) return true;
    }
  }
  return false;
}

bool Explorer::clear_behind(const Pose2& pose) const {
  if (!map_) return true;
  // The strip the back-off sweeps: from the chassis' rear (0.25 m) to its travel past it, as
  // wide as the wheels' track plus their width.
  const Eigen::Vector2d back(-std::cos(pose.yaw_rad), -std::sin(pose.yaw_rad));
  const Eigen::Vector2d side(-back.y(), back.x());
  // A drop too: a step down of more than max_step_m between two walkable cells on one of its
  // lines (a platform's edge; a ramp's layers step a voxel, 0.1 m). Large seed 2 with uphill
  // and level-ramp goals (session 32): three roll reflexes on the corridor bridge's platform,
  // each backing the robot further towards its side, and it tipped over the edge.
  const double reach = 0.25 + options_.backoff_s * options_.backoff_speed_mps + 0.05;
  const double max_step = map_->params().max_step_m;
  for (const double across : {-0.25, 0.0, 0.25}) {
    double last_z = std::numeric_limits<double>::quiet_NaN();
    for (double along = 0.0; along <= reach + 1e-9; along += 0.05) {
      const Eigen::Vector2i c =
          map_->cell_of(Eigen::Vector2d(pose.x_m, pose.y_m) + along * back + across * side);
      if (!map_->contains(c)) continue;
      const size_t i = map_->index(c);
      if (map_->kind(i) == CellKind::obstacle) return false;
      if (!walkable(map_->kind(i))) continue;
      if (last_z - map_->surface_z_m(i) > max_step) return false;
      last_z = map_->surface_z_m(i);
    }
  }
  return true;
}

Twist Explorer::fail_and_back_off(double t_s, const Pose2& pose) {
  if (++failures_ > options_.max_failures) {
    finish("stuck");
    return Twist{};
  }
  state_ = State::backoff;
  until_s_ = t_s + options_.backoff_s;
  // Backing into a wall the map holds climbs it rear first and tips the robot over: then it
  // only waits out the back-off's time and plans again on the map as it then is.
  if (!clear_behind(pose)) {
    ++backoffs_held_;
    return Twist{};
  }
  return Twist{-options_.backoff_speed_mps, 0.0};
}

Twist Explorer::update(const Pose2& pose, double t_s, double pitch_rad, double roll_rad) {
  // The last command held from the last tick to this one.
  if (last_tick_s_ >= 0.0 && t_s > last_tick_s_) {
    const double dt = t_s - last_tick_s_;
    state_s_[static_cast<size_t>(last_state_)] += dt;
    const size_t motion = last_twist_.v_mps > 0.0          ? 0
                          : last_twist_.v_mps < 0.0        ? 1
                          : last_twist_.omega_radps != 0.0 ? 2
                                                           : 3;
    motion_s_[motion] += dt;
  }
  last_tick_s_ = t_s;
  last_state_ = state_;
  last_twist_ = command(pose, t_s, pitch_rad, roll_rad);
  return last_twist_;
}

Twist Explorer::command(const Pose2& pose, double t_s, double pitch_rad, double roll_rad) {
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  // The path moved along since the last update (none at the first: last_position_m_ starts at 0).
  if (state_ != State::spin || spin_started_) driven_m_ += (p - last_position_m_).norm();
  last_position_m_ = p;
  Twist twist;
  const bool tilted = std::abs(pitch_rad) > deg_to_rad(options_.max_pitch_deg) ||
                      std::abs(roll_rad) > deg_to_rad(options_.max_roll_deg);
  // One reflex per tilt: until the robot is level again it backs off (or, tilted as it backed,
  // plans from there) and drives its plan off the tilt, not a reflex (and a failure) a tick.
  const bool new_tilt = tilted && !tilted_;
  tilted_ = tilted;
  if (state_ != State::done && new_tilt && state_ == State::backoff) {
    // Backing into something (a ramp's side, a wall the map lacks): plan from here.
    ++reflexes_;
    if (reflex_log_.size() < kMaxTargets) {
      reflex_log_.push_back({t_s, p, rad_to_deg(pitch_rad), rad_to_deg(roll_rad), false});
    }
    state_ = State::plan;
  } else if (state_ != State::done && new_tilt) {
    // Tilting where the map said flat: back off, and keep clear of the spot ahead.
    ++reflexes_;
    const bool repeat = std::any_of(reflex_log_.begin(), reflex_log_.end(), [&](const Reflex& r) {
      return (r.at_m - p).norm() <= options_.reflex_repeat_m;
    });
    const bool block = repeat || !tilt_source_near(p, options_.reflex_known_m);
    if (block) {
      bumped_m_.push_back(p +
                          0.5 * Eigen::Vector2d(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad)));
    }
    if (reflex_log_.size() < kMaxTargets) {
      reflex_log_.push_back({t_s, p, rad_to_deg(pitch_rad), rad_to_deg(roll_rad), block});
    }
    give_up_target("tilted");
    still_since_s_ = -1.0;
    return fail_and_back_off(t_s, pose);
  }
  switch (state_) {
    case State::done:
      return Twist{};
    case State::spin:
      if (!spin_started_) {
        spin_started_ = true;
        start_m_ = p;
        last_yaw_rad_ = pose.yaw_rad;
      }
      spun_rad_ += std::abs(wrap_angle_rad(pose.yaw_rad - last_yaw_rad_));
      last_yaw_rad_ = pose.yaw_rad;
      if (spun_rad_ >= deg_to_rad(look_round_target_ ? 360.0 : options_.spin_deg)) {
        if (look_round_target_) {
          look_round_target_ = false;
          ++looks_round_;
          if (!targets_.empty() && targets_.back().outcome == "running")
            targets_.back().outcome = "looked_round";
        }
        state_ = State::plan;
        break;
      }
      twist.omega_radps = turning(pose).max_turn_rate_radps;
      break;
    case State::plan:
      look_round_target_ = false;
      if (!choose_lead(pose, t_s) && !choose_target(pose, t_s, false) &&
          !choose_target(pose, t_s, true) && !second_pass(pose, t_s)) {
        // Enclosed: little free floor is reachable from where the robot started, and never was
        // from where it went (a map that ends with the start cut off by noise after a drive
        // through the arena is not an enclosed start).
        start_area_m2_ = start_reachable_m2();
        const bool enclosed = start_area_m2_ < options_.enclosed_area_m2 &&
                              most_reachable_m2_ < options_.enclosed_area_m2;
        if (!enclosed && boxed_in()) {
          // Boxed in where it stands while the start is open: back off and look again.
          twist = fail_and_back_off(t_s, pose);
          break;
        }
        finish(enclosed ? "start_enclosed" : "explored");
        return Twist{};
      }
      if (look_round_target_) {
        state_ = State::spin;
        spun_rad_ = 0.0;
        last_yaw_rad_ = pose.yaw_rad;
        break;
      }
      next_waypoint(p);
      state_ = State::drive;
      break;
    case State::drive: {
      if (t_s >= next_refresh_s_) {
        next_refresh_s_ = t_s + options_.replan_every_s;
        refresh_map(false);
        clusters_ = find_frontiers(*map_, frontiers_, &ignore_);
        // Not while on a ramp's slope: the next target may lie behind, and a skid-steer robot
        // turning round there slides down it (the small arena: a frontier seen from the east
        // ramp's top on the way down, the next goal 0.6 m behind on the platform, a turn, a
        // tilt reflex and the robot off the ramp's side in 2 of 12 explorations). It drives on
        // down the path, and takes the next target at the next refresh off the slope.
        const Eigen::Vector2i here = map_->cell_of(p);
        const bool sloped = map_->contains(here) && map_->ramp_rises(map_->index(here));
        if (!sloped && (lead_target_ ? !lead_still_open() : !target_still_open())) {
          // Seen on the way: on to the next one.
          if (targets_.size() && targets_.back().outcome == "running")
            targets_.back().outcome = lead_target_ ? "lead_confirmed" : "frontier_gone";
          state_ = State::plan;
          break;
        }
        if (!plan_path(p)) {
          give_up_target("unreachable");
          state_ = State::plan;
          break;
        }
        next_waypoint(p);
      }
      if ((goal_m_ - p).norm() <= kGoalToleranceM) {
        state_ = State::look;
        break;
      }
      if ((waypoint_m_ - p).norm() <= controller_.waypoint_tolerance_m) next_waypoint(p);
      if (t_s - leg_start_s_ > leg_budget_s_) {
        give_up_target("stuck");
        twist = fail_and_back_off(t_s, pose);
        break;
      }
      twist = drive_to(pose, waypoint_m_);
      break;
    }
    case State::look: {
      const Eigen::Vector2d d = look_at_m_ - p;
      const double error = wrap_angle_rad(std::atan2(d.y(), d.x()) - pose.yaw_rad);
      if (std::abs(error) <= deg_to_rad(options_.look_faced_deg)) {
        state_ = State::hold;
        until_s_ = t_s + (lead_target_ ? options_.lead_hold_s : options_.look_hold_s);
        break;
      }
      twist.omega_radps = RouteFollower::turn_rate(turning(pose), error);
      break;
    }
    case State::hold:
      if (t_s >= until_s_) {
        failures_ = 0;
        hangs_ = 0;
        if (!targets_.empty() && targets_.back().outcome == "running")
          targets_.back().outcome = lead_target_ ? "lead_looked_at" : "looked_at";
        if (lead_target_) {
          ++leads_looked_;
        } else {
          ++visited_;
          count_attempt();
        }
        state_ = State::plan;
        if (options_.frontiers.uphill_goals && on_slope(pose)) {
          state_ = State::descend;
          descend_from_m_ = p;
          ++descents_;
        }
      }
      break;
    case State::descend:
      // Straight back down, as it came up, until the chassis is off the slope (or the way
      // behind is blocked, or descend_max_m is backed).
      if (!on_slope(pose) || !clear_behind(pose) ||
          (p - descend_from_m_).norm() >= options_.descend_max_m) {
        state_ = State::plan;
        break;
      }
      twist.v_mps = -options_.backoff_speed_mps;
      break;
    case State::backoff:
      if (t_s >= until_s_) {
        state_ = State::plan;
        break;
      }
      if (clear_behind(pose)) twist.v_mps = -options_.backoff_speed_mps;
      break;
  }
  // The watchdog: commanded to move, the robot must move or turn now and then.
  if (twist.v_mps == 0.0 && twist.omega_radps == 0.0) {
    still_since_s_ = -1.0;
  } else if (still_since_s_ < 0 ||
             std::hypot(pose.x_m - still_pose_.x_m, pose.y_m - still_pose_.y_m) >=
                 options_.no_motion_m ||
             std::abs(wrap_angle_rad(pose.yaw_rad - still_pose_.yaw_rad)) >= deg_to_rad(5.0)) {
    still_pose_ = pose;
    still_since_s_ = t_s;
  } else if (t_s - still_since_s_ >= options_.no_motion_s) {
    still_since_s_ = -1.0;
    ++hangs_total_;
    if (driven_m_ < options_.moved_m || ++hangs_ > options_.max_hangs) {
      finish("robot_cannot_move");
      return Twist{};
    }
    // Hung on something after driving: as a failed drive, then back off.
    give_up_target("hung");
    return fail_and_back_off(t_s, pose);
  }
  return twist;
}

nlohmann::json Explorer::report() const {
  nlohmann::json targets = nlohmann::json::array();
  for (const ExplorationTarget& t : targets_) {
    targets.push_back({{"t_s", t.t_s},
                       {"goal_m", {t.goal_m.x(), t.goal_m.y()}},
                       {"look_at_m", {t.look_at_m.x(), t.look_at_m.y()}},
                       {"path_m", t.path_m},
                       {"cluster_cells", t.cluster_cells},
                       {"unknown_in_view", t.unknown_in_view},
                       {"outcome", t.outcome},
                       {"lead", t.lead}});
  }
  nlohmann::json reflexes = nlohmann::json::array();
  for (const Reflex& r : reflex_log_) {
    reflexes.push_back({{"t_s", r.t_s},
                        {"at_m", {r.at_m.x(), r.at_m.y()}},
                        {"pitch_deg", r.pitch_deg},
                        {"roll_deg", r.roll_deg},
                        {"spot_blocked", r.blocked}});
  }
  return {{"end_reason", end_reason_},
          {"final_rules_from_s",
           final_rules_from_s_ >= 0.0 ? nlohmann::json(final_rules_from_s_) : nlohmann::json()},
          {"targets_chosen", selected_},
          {"looks_round", looks_round_},
          {"frontiers_visited", visited_},
          {"frontiers_given_up", given_up_},
          {"map_rebuilds", refreshes_},
          {"replans", replans_},
          {"frontier_clusters_left", clusters_.size()},
          {"reachable_area_m2", reachable_area_m2_},
          {"start_reachable_area_m2", start_area_m2_},
          {"escapes", escapes_},
          {"narrow_legs", narrow_legs_},
          {"second_looks",
           {{"on", options_.second_looks},
            {"leads_tried", leads_tried_.size()},
            {"looked_at", leads_looked_}}},
          {"second_pass", passes_ > 0},
          {"passes", passes_},
          {"tilt_reflexes", reflexes_},
          {"descents", descents_},
          {"backoffs_held", backoffs_held_},
          {"hangs", hangs_total_},
          {"time_by_state_s",
           {{"spin", state_s_[static_cast<size_t>(State::spin)]},
            {"plan", state_s_[static_cast<size_t>(State::plan)]},
            {"drive", state_s_[static_cast<size_t>(State::drive)]},
            {"look", state_s_[static_cast<size_t>(State::look)]},
            {"hold", state_s_[static_cast<size_t>(State::hold)]},
            {"backoff", state_s_[static_cast<size_t>(State::backoff)]},
            {"descend", state_s_[static_cast<size_t>(State::descend)]}}},
          {"time_by_motion_s",
           {{"forward", motion_s_[0]},
            {"backward", motion_s_[1]},
            {"turning_in_place", motion_s_[2]},
            {"still", motion_s_[3]}}},
          {"reflexes", reflexes},
          {"targets", targets}};
}

void write_exploration_map(const std::filesystem::path& path, const Explorer& explorer) {
  const TraversabilityMap& map = *explorer.map();
  const std::vector<std::uint8_t> reachable = map.reachable_from(explorer.last_position_m());
  ColorImage image = traversability_image(map, &reachable);
  FrontierParams every;
  every.min_cluster_cells = 1;
  for (const FrontierCluster& f : find_frontiers(map, every)) {
    for (const size_t i : f.cells) paint_cell(image, map, map.cell_at(i), {200, 200, 200});
  }
  for (const FrontierCluster& f : explorer.frontiers()) {
    for (const size_t i : f.cells) paint_cell(image, map, map.cell_at(i), {255, 255, 255});
  }
  const Eigen::Vector2i robot = map.cell_of(explorer.last_position_m());
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx)
      paint_cell(image, map, robot + Eigen::Vector2i(dx, dy), {0, 0, 0});
  }
  write_color_png(path, image);
}

}  // namespace rescue
