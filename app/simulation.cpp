#include "app/simulation.hpp"

#include "engine/hash.hpp"
#include "engine/interrupt.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace rescue {

std::string_view stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::running:
      return "running";
    case StopReason::route_completed:
      return "route_completed";
    case StopReason::timed_out:
      return "timed_out";
    case StopReason::tipped_over:
      return "tipped_over";
    case StopReason::left_arena:
      return "left_arena";
    case StopReason::no_route:
      return "no_route";
    case StopReason::driver_done:
      return "driver_done";
    case StopReason::requested:
      return "requested";
    case StopReason::interrupted:
      return "interrupted";
    case StopReason::wheel_stalled:
      return "wheel_stalled";
  }
  return "unknown";
}

Simulation::Simulation(const Arena& arena, const RobotParams& robot,
                       const SimulationOptions& options)
    : model_(compile_arena(arena)),
      params_(robot),
      options_(options),
      loop_(robot.tick_hz),
      fault_rng_(derive_seed(options.seed, "faults")) {
  const FaultOptions& f = options.faults;
  if (f.glimpse_victim >= int(model_.victims.size())) {
    throw std::invalid_argument("faults: victim " + std::to_string(f.glimpse_victim) +
                                " to glimpse, but the arena has " +
                                std::to_string(model_.victims.size()) + " victims");
  }
  if (f.stuck_wheel > 3) {
    throw std::invalid_argument("faults: stuck wheel " + std::to_string(f.stuck_wheel) +
                                ", expected 0-3 (front-left, rear-left, front-right, rear-right)");
  }
  PhysicsSettings physics;
  physics.tick_hz = robot.tick_hz;
  physics.solver_iterations = robot.solver_iterations;
  physics_ = std::make_unique<PhysicsWorld>(physics);
  Material ground;
  ground.friction = 1.0;
  victim_bodies_ = add_arena_bodies(model_, *physics_, ground, options.plane_floor);

  const Pose2 start{arena.robot.at_m.x(), arena.robot.at_m.y(),
                    deg_to_rad(arena.robot.heading_deg)};
  robot_ =
      std::make_unique<P3at>(*physics_, robot, start, surface_height_m(arena, arena.robot.at_m));
  odometry_ = std::make_unique<WheelOdometry>(robot.wheels, robot.odometry, robot_->pose2(),
                                              robot_->T_world_body().translation().z(),
                                              Rng(derive_seed(options.seed, "odometry")));
  camera_ = std::make_unique<RgbdCamera>(robot.camera, Rng(derive_seed(options.seed, "camera")));
  follower_ = std::make_unique<RouteFollower>(robot.controller, arena.route_m);
  if (options.camera_enabled) {
    renderer_ = std::make_unique<OffscreenRenderer>(robot.camera.width, robot.camera.height);
    renderer_->add_mesh(build_arena_mesh(model_, f.glimpse_victim));
    if (f.glimpse_victim >= 0) {
      glimpse_mesh_ =
          renderer_->add_mesh(build_victim_mesh(model_.victims[size_t(f.glimpse_victim)]));
    }
  }
  last_position_m_ = robot_->T_world_body().translation();

  loop_.add_task_hz("controller", robot.controller.rate_hz, [this](std::int64_t t) { control(t); });
  if (options.camera_enabled) {
    loop_.add_task_hz("camera", robot.camera.rate_hz, [this](std::int64_t t) { capture(t); });
  }
  loop_.add_task("physics", 1, [this](std::int64_t t) { physics_tick(t); });
}

Simulation::~Simulation() = default;

void Simulation::set_frame_callback(std::function<void(const CameraFrame&)> callback) {
  on_frame_ = std::move(callback);
}

void Simulation::set_frame_need(std::function<FrameNeed(std::int64_t)> need) {
  frame_need_ = std::move(need);
}

void Simulation::control(std::int64_t) {
  const ModuleTiming::Scope timed(timing_, "controller");
  const Transform T = robot_->T_world_body();
  const Eigen::Quaterniond q(T.linear());
  const double pose_values[7] = {
      T.translation().x(), T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z()};
  pose_hash_ = fnv1a(pose_hash_, pose_values, sizeof pose_values);
  if (override_) {
    robot_->command(*override_);
    return;
  }
  const Pose2 pose = steering_pose();
  robot_->command(drive_ ? drive_(pose, loop_.sim_time_s()) : follower_->update(pose));
}

void Simulation::return_to_start() {
  const Arena& arena = model_.arena;
  const Pose2 start{arena.robot.at_m.x(), arena.robot.at_m.y(),
                    deg_to_rad(arena.robot.heading_deg)};
  robot_->place(start, surface_height_m(arena, arena.robot.at_m));
  odometry_ = std::make_unique<WheelOdometry>(params_.wheels, params_.odometry, robot_->pose2(),
                                              robot_->T_world_body().translation().z(),
                                              Rng(derive_seed(options_.seed, "odometry-return")));
  last_position_m_ = robot_->T_world_body().translation();
}

Pose2 Simulation::steering_pose() const {
  return options_.steer_by_ground_truth ? robot_->pose2() : odometry_->pose();
}

void Simulation::set_driver(std::function<Twist(const Pose2&, double)> drive,
                            std::function<bool()> done) {
  drive_ = std::move(drive);
  drive_done_ = std::move(done);
}

void Simulation::capture(std::int64_t) {
  // One draw per frame whether or not it is dropped: the stream does not depend on the rate.
  if (options_.faults.dropped_frames > 0 && fault_rng_.uniform() < options_.faults.dropped_frames) {
    ++faults_.frames_dropped;
    camera_->skip();
    return;
  }
  const FrameNeed need = frame_need_ ? frame_need_(camera_->frames_captured()) : FrameNeed::full;
  if (need == FrameNeed::none) {
    camera_->skip();
    return;
  }
  const RenderMode mode = need == FrameNeed::depth ? RenderMode::depth_only : options_.camera_mode;
  {
    const ModuleTiming::Scope timed(
        timing_, mode == RenderMode::depth_only ? "render_depth" : "render_full");
    camera_->capture(*renderer_, robot_->T_world_body(), loop_.sim_time_s(), mode, frame_);
  }
  ++(mode == RenderMode::depth_only ? frames_depth_ : frames_full_);
  if (glimpse_mesh_ >= 0) count_glimpse(frame_);
  if (on_frame_) on_frame_(frame_);
}

void Simulation::count_glimpse(const CameraFrame& frame) {
  if (frame.labels.empty() || faults_.glimpse_hidden_at_s >= 0 ||
      frame.index % std::max(1, options_.faults.glimpse_every_n_frames) != 0) {
    return;
  }
  const VictimTruth& victim = model_.victims[size_t(options_.faults.glimpse_victim)];
  const std::int32_t label = pack_label(SemanticClass::victim, victim.instance);
  int pixels = 0;
  for (const std::int32_t l : frame.labels.pixels) pixels += l == label;
  if (pixels < 200) return;
  if (++faults_.glimpse_frames_seen >= options_.faults.glimpse_frames) {
    // Gone from the next frame on: the figure far below the floor.
    Transform away = Transform::Identity();
    away.translation() = Eigen::Vector3d(0, 0, -1000);
    renderer_->set_mesh_pose(glimpse_mesh_, away);
    physics_->remove_body(victim_bodies_[size_t(options_.faults.glimpse_victim)]);
    faults_.glimpse_hidden_at_s = frame.time_s;
  }
}

void Simulation::physics_tick(std::int64_t) {
  const ModuleTiming::Scope timed(timing_, "physics");
  if (const FaultOptions& f = options_.faults; f.stuck_wheel >= 0) {
    const double t = loop_.sim_time_s();
    const bool stuck =
        t >= f.stuck_from_s && (f.stuck_for_s <= 0 || t < f.stuck_from_s + f.stuck_for_s);
    robot_->set_wheel_stuck(f.stuck_wheel, stuck);
    if (stuck) faults_.stuck_wheel_s += physics_->dt_s();
  }
  robot_->step_motors(physics_->dt_s());
  physics_->step();
  const WheelRates rates = robot_->wheel_rates();
  odometry_->update(rates, robot_->body_rates_radps(), robot_->pitch_rad(), robot_->roll_rad(),
                    physics_->dt_s());
  for (int i = 0; i < 4; ++i) {
    const double set = robot_->wheel_set_radps(i), turning = rates.wheel_radps[size_t(i)];
    const bool lagging = std::abs(set) > 1.0 && std::abs(turning) < 0.2 * std::abs(set);
    double& s = stall_s_[size_t(i)];
    s = lagging ? s + physics_->dt_s() : 0.0;
    faults_.longest_stall_s = std::max(faults_.longest_stall_s, s);
    if (s >= 1.0 && faults_.stalled_wheel < 0) faults_.stalled_wheel = i;
  }
  const Eigen::Vector3d p = robot_->T_world_body().translation();
  distance_m_ += (p - last_position_m_).norm();
  last_position_m_ = p;
}

void Simulation::step() {
  loop_.step();
}

StopReason Simulation::check_stop() const {
  if (stop_requested_) return StopReason::requested;
  if (interrupt_requested()) return StopReason::interrupted;
  // The chassis centre beyond the floor's edge (only possible without perimeter walls) is
  // leaving the arena, even if it is tipping over the edge as it goes.
  const Eigen::Vector3d p = robot_->T_world_body().translation();
  const Eigen::Vector2d size = model_.arena.size_m;
  if (p.x() < 0 || p.y() < 0 || p.x() > size.x() || p.y() > size.y() || p.z() < -0.5) {
    return StopReason::left_arena;
  }
  if (robot_->tipped_over()) return StopReason::tipped_over;
  if (faults_.stalled_wheel >= 0) return StopReason::wheel_stalled;
  if (drive_) return drive_done_ && drive_done_() ? StopReason::driver_done : StopReason::running;
  if (!override_ && follower_->done()) return StopReason::route_completed;
  return StopReason::running;
}

double Simulation::route_time_budget_s() const {
  double length = 0.0;
  Eigen::Vector2d previous = model_.arena.robot.at_m;
  for (const Eigen::Vector2d& p : model_.arena.route_m) {
    length += (p - previous).norm();
    previous = p;
  }
  const double turning_s = 10.0 * double(model_.arena.route_m.size());
  return 3.0 * length / params_.controller.speed_mps + turning_s + 30.0;
}

StopReason Simulation::run(double max_sim_time_s) {
  if (model_.arena.route_m.empty() && !override_ && !drive_) return StopReason::no_route;
  const auto max_ticks = static_cast<std::int64_t>(std::ceil(max_sim_time_s * loop_.tick_hz()));
  StopReason reason = StopReason::running;
  const std::int64_t end_tick = loop_.tick() + max_ticks;
  while (loop_.tick() < end_tick) {
    loop_.step();
    reason = check_stop();
    if (reason != StopReason::running) return reason;
  }
  return StopReason::timed_out;
}

}  // namespace rescue
