#pragma once
// One run of the simulator: the compiled arena in the physics world and the renderer, the
// P3-AT with its odometry, camera and route follower, all driven by the fixed-rate loop. The
// app, the tests and the benchmarks build runs through this one class.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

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

struct SimulationOptions {
  std::uint64_t seed = 1;
  bool camera_enabled = true;
  RenderMode camera_mode = RenderMode::color_depth_label;
  // Which pose the route follower steers by: wheel odometry (as the real robot) or the truth.
  bool steer_by_ground_truth = false;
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
