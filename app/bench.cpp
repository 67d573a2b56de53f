#include "app/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "app/mission.hpp"
#include "app/simulation.hpp"
#include "world/arena_file.hpp"

namespace rescue {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void print_row(const char* what, double value, const char* unit, double target) {
  if (target > 0) {
    std::printf("%-44s %10.1f %-9s target >= %.0f  (%.2fx target)\n", what, value, unit, target,
                value / target);
  } else {
    std::printf("%-44s %10.1f %s\n", what, value, unit);
  }
}

// Renders `frames` views along a circle through the arena so the views differ.
double render_rate(Simulation& sim, RenderMode mode, int frames) {
  OffscreenRenderer& renderer = *sim.renderer();
  const CameraIntrinsics& k = sim.camera().intrinsics();
  const Transform T_body = sim.robot().T_world_body();
  RenderOutput out;
  renderer.render(k, T_body * sim.camera().T_body_camera(), mode, out);  // warm-up
  const auto start = Clock::now();
  for (int i = 0; i < frames; ++i) {
    const Transform T_turn = make_transform(Eigen::Vector3d::Zero(), 0, 0, 2.0 * kPi * i / frames);
    Transform T_world_body = T_body;
    T_world_body.linear() = T_turn.linear() * T_body.linear();
    renderer.render(k, T_world_body * sim.camera().T_body_camera(), mode, out);
  }
  return frames / seconds_since(start);
}

}  // namespace

void run_bench(const BenchOptions& options) {
  const Arena arena = load_arena_file(options.arena_path);
  const RobotParams robot = load_robot_params(options.robot_path);
  std::printf("rescue bench: arena %s, camera %dx%d\n", arena.name.c_str(), robot.camera.width,
              robot.camera.height);
  {
    SimulationOptions sim_options;
    Simulation sim(arena, robot, sim_options);
    std::printf("renderer: %s\n", sim.renderer()->gl_description().c_str());
    print_row("render colour+depth+label (frames/s)",
              render_rate(sim, RenderMode::color_depth_label, options.render_frames), "frames/s",
              200);
    print_row("render depth only (frames/s)",
              render_rate(sim, RenderMode::depth_only, options.render_frames), "frames/s", 0);
  }
  {
    SimulationOptions sim_options;
    sim_options.camera_enabled = false;
    Simulation sim(arena, robot, sim_options);
    sim.set_command_override(Twist{0.2, 0.3});  // a slow circle: wheels and contacts busy
    const auto start = Clock::now();
    for (int i = 0; i < options.physics_steps; ++i) sim.step();
    const double rate = options.physics_steps / seconds_since(start);
    print_row("physics steps/s (robot driving, no camera)", rate, "steps/s", 0);
    print_row("physics alone, real-time factor", rate / robot.tick_hz, "x", 0);
  }
  {
    SimulationOptions sim_options;
    Simulation sim(arena, robot, sim_options);
    const auto start = Clock::now();
    sim.run(options.mission_sim_s);
    const double wall = seconds_since(start);
    char what[96];
    std::snprintf(what, sizeof what, "skeleton mission, %.0f s simulated (x real time)",
                  sim.loop().sim_time_s());
    print_row(what, sim.loop().sim_time_s() / wall, "x", 7);
    std::printf("  (%lld camera frames at %d Hz, physics at %d Hz, controller at %d Hz)\n",
                static_cast<long long>(sim.frames()), robot.camera.rate_hz, robot.tick_hz,
                robot.controller.rate_hz);
  }
  if (options.full_mission) {
    MissionOptions mission;
    mission.arena_path = options.arena_path;
    mission.robot_path = options.robot_path;
    mission.write_files = false;
    const nlohmann::json r = run_mission(mission).report;
    char what[96];
    std::snprintf(what, sizeof what, "full mission, %.0f s simulated (x real time)",
                  r["sim_time_s"].get<double>());
    print_row(what, r["real_time_factor"].get<double>(), "x", 10);
    std::printf("  %.1f s wall; module rates (Hz):", r["wall_time_s"].get<double>());
    for (const auto& [module, hz] : r["rates_hz"].items()) {
      std::printf(" %s %g", module.c_str(), hz.get<double>());
    }
    std::printf("\n  %-22s %8s %10s %12s %8s\n", "module", "calls", "ms total", "ms per call",
                "share");
    std::vector<std::pair<double, std::string>> order;
    for (const auto& [module, t] : r["timing"].items()) {
      order.emplace_back(t["ms_total"].get<double>(), module);
    }
    std::sort(order.rbegin(), order.rend());
    for (const auto& [ms, module] : order) {
      const nlohmann::json& t = r["timing"][module];
      std::printf("  %-22s %8lld %10.0f %12.3f %7.1f%%%s\n", module.c_str(),
                  static_cast<long long>(t["calls"].get<std::int64_t>()), ms,
                  t["ms_per_call"].get<double>(), 100.0 * t["share_of_wall"].get<double>(),
                  t["thread"] == "second" ? "  (second thread)" : "");
    }
  }
}

}  // namespace rescue
