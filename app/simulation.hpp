#pragma once
// One run of the simulator: the compiled arena in the physics world and the renderer, the
// P3-AT with its odometry, camera and route follower, all driven by the fixed-rate loop. The
// app, the tests and the benchmarks build runs through this one class.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/fixed_rate_loop.hpp"
#include "engine/module_timing.hpp"
#include "engine/offscreen_renderer.hpp"
#include "engine/physics_world.hpp"
#include "robot/p3at.hpp"
#include "robot/rgbd_camera.hpp"
#include "robot/robot_params.hpp"
#include "robot/route_follower.hpp"
#include "robot/wheel_odometry.hpp"
#include "world/arena_model.hpp"

namespace rescue {

// Faults injected into a run (scenario `faults`, README "Fault injection"). Each draws from
// its own random stream of the seed, so a fault does not change the other streams.
struct FaultOptions {
  // Share of camera frames lost before any module reads them (a flaky USB link).
  double dropped_frames = 0.0;
  // A jammed wheel (0 front-left, 1 rear-left, 2 front-right, 3 rear-right; -1 none) from
  // from_s of simulated time for for_s seconds (0: to the end of the run).
  int stuck_wheel = -1;
  double stuck_from_s = 0.0;
  double stuck_for_s = 0.0;
  // A victim (index in the arena's victims; -1 none) the camera sees in `glimpse_frames`
  // frames before it is gone for good (carried away by others: out of the renderer and the
  // physics world, so the map and the robot find free floor where it was). Counted
  // are frames whose index is a multiple of glimpse_every_n_frames (the mission sets it to
  // the victim detector's stride) with the figure on >= 200 pixels of the label image, so
  // that a video or window, which render more frames, does not change when it vanishes.
  int glimpse_victim = -1;
  int glimpse_frames = 0;
  int glimpse_every_n_frames = 1;
  bool any() const { return dropped_frames > 0 || stuck_wheel >= 0 || glimpse_victim >= 0; }
};

// What the faults did in a run (the report's `faults` section).
struct FaultRecord {
  std::int64_t frames_dropped = 0;
  int stalled_wheel = -1;           // the wheel that stopped the run (wheel_stalled)
  double longest_stall_s = 0.0;     // longest time any wheel lagged its motor (any run)
  double stuck_wheel_s = 0.0;       // simulated time with the wheel jammed
  int glimpse_frames_seen = 0;      // frames with the victim in view before it vanished
  double glimpse_hidden_at_s = -1;  // when it vanished (-1: never)
};

struct SimulationOptions {
  std::uint64_t seed = 1;
  FaultOptions faults;
  bool camera_enabled = true;
  RenderMode camera_mode = RenderMode::color_depth_label;
  // Which pose the route follower steers by: wheel odometry (as the real robot) or the truth.
  bool steer_by_ground_truth = false;
  // The floor as a plane in the physics, not a box (add_arena_bodies): a turn in place then
  // leaves the chassis where it was. Off here (the dataset commands: their frames stay those the
  // shipped networks were trained on); a mission's default is the plane (MissionOptions).
  bool plane_floor = false;
};

// What the readers of a camera frame need from it: nothing (the frame is counted, not
// rendered), depth only, or colour, depth and labels.
enum class FrameNeed { none, depth, full };

enum class StopReason {
  running,
  route_completed,
  timed_out,
  tipped_over,
  left_arena,
  no_route,
  requested,    // request_stop() was called
  driver_done,  // the driver set with set_driver() said it is done
  interrupted,  // SIGINT or SIGTERM (engine/interrupt.hpp)
  // A wheel turned at under a fifth of its motor's rate for a second while driven at over
  // 1 rad/s: jammed, or the robot pushing against something. The firmware's stall stop.
  wheel_stalled,
};
std::string_view stop_reason_name(StopReason reason);

class Simulation {
 public:
  Simulation(const Arena& arena, const RobotParams& robot, const SimulationOptions& options);
  ~Simulation();

  // Called with every camera frame, right after it is captured.
  void set_frame_callback(std::function<void(const CameraFrame&)> callback);
  // Asked before each camera frame (with the index it will get) what it must hold; without
  // it every frame is rendered in SimulationOptions::camera_mode. Skipped frames reach no
  // callback.
  void set_frame_need(std::function<FrameNeed(std::int64_t frame_index)> need);

  // Runs until the route is completed, the robot tips over or leaves the arena, or
  // max_sim_time_s have passed. Returns why it stopped.
  StopReason run(double max_sim_time_s);
  // A time budget for the route: three times its length at cruise speed plus turning time.
  double route_time_budget_s() const;

  // Makes run() return StopReason::requested after the current tick (safe from callbacks).
  void request_stop() { stop_requested_ = true; }

  // Ticks once (for tests that drive the robot directly; the route follower still runs).
  void step();

  const ArenaModel& model() const { return model_; }
  const RobotParams& robot_params() const { return params_; }
  const FixedRateLoop& loop() const { return loop_; }
  P3at& robot() { return *robot_; }
  const P3at& robot() const { return *robot_; }
  const WheelOdometry& odometry() const { return *odometry_; }
  WheelOdometry& odometry() { return *odometry_; }
  const RouteFollower& follower() const { return *follower_; }
  const RgbdCamera& camera() const { return *camera_; }
  OffscreenRenderer* renderer() { return renderer_.get(); }
  std::int64_t frames() const { return camera_->frames_captured(); }
  // Frames rendered in full (colour, depth, labels) and depth only; the rest were skipped.
  std::int64_t frames_rendered_full() const { return frames_full_; }
  std::int64_t frames_rendered_depth() const { return frames_depth_; }
  // Wall time of the physics step (with odometry), the controller and the render (with the
  // sensor model) so far; the mission adds its modules to it.
  ModuleTiming& timing() { return timing_; }
  const ModuleTiming& timing() const { return timing_; }
  double distance_m() const { return distance_m_; }
  const FaultRecord& faults() const { return faults_; }
  // FNV-1a hash of the true chassis pose at every controller tick so far.
  std::uint64_t pose_hash() const { return pose_hash_; }
  // Overrides the route follower (tests drive fixed commands with it); nullopt restores it.
  void set_command_override(std::optional<Twist> twist) { override_ = twist; }
  // Replaces the route follower from the next controller tick: `drive` gets the pose the robot
  // steers by (odometry, or the truth with steer_by_ground_truth) and the simulated time, and
  // run() returns StopReason::driver_done once `done` says so.
  void set_driver(std::function<Twist(const Pose2& pose, double sim_time_s)> drive,
                  std::function<bool()> done);
  // Puts the robot back at rest at the arena's start and restarts its odometry there (the map
  // built so far stays in the same frame, which the odometry's start anchors).
  void return_to_start();
  // The pose the robot steers by (see set_driver).
  Pose2 steering_pose() const;

 private:
  void control(std::int64_t tick);
  void capture(std::int64_t tick);
  void physics_tick(std::int64_t tick);
  StopReason check_stop() const;
  void count_glimpse(const CameraFrame& frame);

  ArenaModel model_;
  RobotParams params_;
  SimulationOptions options_;
  FixedRateLoop loop_;
  std::unique_ptr<PhysicsWorld> physics_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  std::unique_ptr<P3at> robot_;
  std::unique_ptr<WheelOdometry> odometry_;
  std::unique_ptr<RgbdCamera> camera_;
  std::unique_ptr<RouteFollower> follower_;
  std::function<void(const CameraFrame&)> on_frame_;
  std::function<FrameNeed(std::int64_t)> frame_need_;
  std::int64_t frames_full_ = 0, frames_depth_ = 0;
  Rng fault_rng_;
  FaultRecord faults_;
  int glimpse_mesh_ = -1;              // the glimpsed victim's own mesh in the renderer
  std::vector<BodyId> victim_bodies_;  // one per victim (add_arena_bodies)
  std::array<double, 4> stall_s_{};    // how long each wheel has lagged its motor
  ModuleTiming timing_;
  std::optional<Twist> override_;
  std::function<Twist(const Pose2&, double)> drive_;
  std::function<bool()> drive_done_;
  bool stop_requested_ = false;
  CameraFrame frame_;
  double distance_m_ = 0.0;
  Eigen::Vector3d last_position_m_;
  std::uint64_t pose_hash_ = 0xCBF29CE484222325ull;  // FNV-1a offset basis (engine/hash.hpp)
};

}  // namespace rescue
