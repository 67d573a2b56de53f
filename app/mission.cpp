#include "app/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>

#include "app/image_files.hpp"
#include "app/map_pictures.hpp"
#include "app/mission_video.hpp"
#include "app/mission_window.hpp"
#include "app/progress_line.hpp"
#include "app/truth_map.hpp"
#include "engine/atomic_file.hpp"
#include "engine/hash.hpp"
#include "engine/interrupt.hpp"
#include "engine/yaml_fields.hpp"
#include "perception/instance_boxes.hpp"
#include "world/arena_file.hpp"

#ifndef RESCUE_SOURCE_ASSETS
#define RESCUE_SOURCE_ASSETS "assets"
#endif

namespace rescue {

std::filesystem::path assets_dir() {
  if (const char* env = std::getenv("RESCUE_ASSETS"); env && *env) return env;
  return RESCUE_SOURCE_ASSETS;
}

namespace {

nlohmann::json pose_json(const Transform& T) {
  return {{"x_m", T.translation().x()},
          {"y_m", T.translation().y()},
          {"z_m", T.translation().z()},
          {"yaw_deg", rad_to_deg(yaw_of(T))}};
}

// The report's `options`: every setting of the mission command that changes what the run does,
// named as its flag (README "The report"), as the run used it (from the command line or a
// scenario). Outputs only (pictures, video, window) are left out.
nlohmann::json options_json(const MissionOptions& o, bool explore, bool depth_noise) {
  const auto ratio = [](double r) {
    return std::isfinite(r) ? nlohmann::json(r) : nlohmann::json("inf");
  };
  const auto model = [](const std::filesystem::path& p) {
    return p.empty() ? nlohmann::json("shipped") : nlohmann::json(p.string());
  };
  const TraversabilityParams& t = o.topology.traversability;
  return {{"max-time", o.max_sim_time_s},
          {"explore", explore},
          {"explore-budget", o.exploration.budget_s},
          {"replan-every", o.exploration.replan_every_s},
          {"pass-progress", o.exploration.pass_progress_m2},
          {"look-faced", o.exploration.look_faced_deg},
          {"look-hold", o.exploration.look_hold_s},
          {"turn-in-place-above", o.exploration.turn_in_place_above_deg},
          {"explore-turn-rate", o.exploration.turn_rate_radps},
          {"path-clearance", o.exploration.path_clearance_m},
          {"class-fill-passes", o.exploration.class_fill_passes},
          {"final-class-fill-passes", o.exploration.final_class_fill_passes},
          {"final-min-cluster", o.exploration.final_min_cluster_cells},
          {"ramp-cost", o.exploration.ramp_cost_factor},
          {"fitted-ramp-slopes", t.fitted_ramp_slopes},
          {"level-ramps-are-floor", t.level_ramps_are_floor},
          {"hit-heights", t.hit_height_surfaces},
          {"look-at-start", o.exploration.frontiers.assumed_is_frontier},
          {"goals-by-view", o.exploration.frontiers.goals_by_view},
          {"turn-cost", o.exploration.frontiers.turn_cost_m_per_rad},
          {"unknown-gain", o.exploration.frontiers.unknown_gain},
          {"frontier-gain-cap", o.exploration.frontiers.gain_cap_cells},
          {"near-gain-cap", o.exploration.frontiers.near_gain_cap_cells},
          {"look-round", o.exploration.look_round},
          {"tour", o.exploration.frontiers.tour},
          {"narrow-to-finish", o.exploration.narrow_to_finish},
          {"frontier-path-power", o.exploration.frontiers.path_cost_power},
          {"goal-ramp-clearance", o.exploration.frontiers.goal_ramp_clearance_m},
          {"level-ramp-goals", o.exploration.frontiers.level_ramp_goals},
          {"uphill-goals", o.exploration.frontiers.uphill_goals},
          {"second-looks", o.exploration.second_looks},
          {"locate-support", o.victims.locate.follow_support},
          {"plane-floor", o.plane_floor},
          {"steer-by-truth", o.steer_by_ground_truth},
          {"no-depth-noise", !depth_noise},
          {"map-by-truth", o.map_by_ground_truth},
          {"height-anchor", o.height_anchor},
          {"anchor-level-only", o.anchor.level_only},
          {"wall-match", o.wall_match},
          {"resolution", o.map.resolution_m},
          {"free-range", o.map.insert.free_range_m},
          {"surface-margin", o.map.insert.surface_margin_m},
          {"clear-radius", o.map.insert.clear_radius_voxels},
          {"occupied-clear-radius", o.map.insert.occupied_clear_radius_voxels},
          {"map-every", o.map.every_n_frames},
          {"map-memory-mb", double(o.map.memory_budget_bytes) / (1024.0 * 1024.0)},
          {"points-every", o.semantic.every_n_frames},
          {"segment-every", o.semantic.segment_every_s},
          {"segment-beside", o.semantic.background},
          {"segment-growth", o.semantic.min_growth},
          {"no-semantic", !o.semantic_map},
          {"no-navigate", !o.navigate},
          {"nav-from-route-end", !o.navigate_from_start},
          {"ramp-passages", o.navigation.ramp_passages},
          {"all-free-edges", o.topology.graph.keep_all_free_edges},
          {"cover-radius", o.topology.graph.floor_cover_radius_m},
          {"detour-ratio", ratio(o.topology.graph.detour_ratio)},
          {"robot-radius", t.robot_radius_m},
          {"seg-model", model(o.semantic.model)},
          {"no-victims", !o.victim_search},
          {"det-model", model(o.victims.model)},
          {"det-threshold", o.victims.min_score < 0 ? nlohmann::json("operating")
                                                    : nlohmann::json(o.victims.min_score)},
          {"det-every", o.victims.every_n_frames},
          {"torch-threads", o.victims.threads}};
}

std::string hex(std::uint64_t value) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(value));
  return buffer;
}

// Which true victims the camera had in view (from the label image, not a detector): a check
// that the route sees every victim, and the yardstick the victim detector will be scored by.
class VictimVisibility {
 public:
  // Frames are checked every `every`-th frame; a victim counts as seen with >= min_pixels.
  VictimVisibility(const ArenaModel& model, int every, int min_pixels)
      : model_(model), every_(every), min_pixels_(min_pixels), seen_(model.victims.size()) {}

  void observe(const CameraFrame& frame) {
    if (frame.index % every_ != 0 || frame.labels.empty()) return;
    for (const InstanceBox& box :
         instance_boxes(frame.labels, SemanticClass::victim, min_pixels_)) {
      for (size_t i = 0; i < model_.victims.size(); ++i) {
        if (model_.victims[i].instance != box.instance) continue;
        Seen& s = seen_[i];
        if (s.frames == 0) s.first_seen_s = frame.time_s;
        ++s.frames;
        s.max_pixels = std::max(s.max_pixels, box.pixels);
      }
    }
  }

  nlohmann::json report() const {
    nlohmann::json list = nlohmann::json::array();
    int seen = 0;
    for (size_t i = 0; i < seen_.size(); ++i) {
      const VictimTruth& v = model_.victims[i];
      nlohmann::json entry = {
          {"index", v.victim_index},
          {"instance", v.instance},
          {"position_m", {v.position_m.x(), v.position_m.y(), v.position_m.z()}},
          {"frames_in_view", seen_[i].frames},
          {"max_pixels", seen_[i].max_pixels}};
      if (seen_[i].frames > 0) {
        entry["first_seen_s"] = seen_[i].first_seen_s;
        ++seen;
      }
      list.push_back(entry);
    }
    return {{"total", seen_.size()},
            {"seen", seen},
            {"checked_every_n_frames", every_},
            {"min_pixels", min_pixels_},
            {"list", list}};
  }

 private:
  struct Seen {
    int frames = 0;
    int max_pixels = 0;
    double first_seen_s = 0.0;
  };
  const ArenaModel& model_;
  int every_;
  int min_pixels_;
  std::vector<Seen> seen_;
};

// The progress line's text: phase, simulated time, real-time factor and what the maps hold.
std::string progress_text(std::string_view phase, double sim_s, double wall_s,
                          const MetricMapper* mapper, size_t nodes, const VictimMapper* victims) {
  char text[200];
  int n = std::snprintf(text, sizeof text, "%-10s sim %7.1f s  %5.1fx", std::string(phase).c_str(),
                        sim_s, wall_s > 0 ? sim_s / wall_s : 0.0);
  if (mapper && n > 0 && size_t(n) < sizeof text) {
    n += std::snprintf(text + n, sizeof text - size_t(n), "  occupied voxels %zu",
                       mapper->grid().counts().occupied);
  }
  if (n > 0 && size_t(n) < sizeof text) {
    n += std::snprintf(text + n, sizeof text - size_t(n), "  nodes %zu", nodes);
  }
  if (victims && n > 0 && size_t(n) < sizeof text) {
    std::snprintf(text + n, sizeof text - size_t(n), "  victims %zu", victims->found());
  }
  return text;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

nlohmann::json timing_report(const ModuleTiming& timing, double wall_s) {
  nlohmann::json t = nlohmann::json::object();
  const double wall_ms = wall_s * 1000.0;
  const auto entry = [&](std::int64_t calls, double ms) {
    return nlohmann::json{{"calls", calls},
                          {"ms_total", ms},
                          {"ms_per_call", calls > 0 ? ms / double(calls) : 0.0},
                          {"share_of_wall", wall_ms > 0 ? ms / wall_ms : 0.0}};
  };
  for (const ModuleTiming::Entry& e : timing.entries()) {
    t[e.module] = entry(e.calls, e.ms_total);
    t[e.module]["thread"] = e.background ? "second" : "main";
  }
  // What no module accounts for: the loop itself, the progress line, allocation.
  t["other"] = entry(1, std::max(0.0, wall_ms - timing.ms_total()));
  t["other"]["thread"] = "main";
  return t;
}

namespace {

// The report's `determinism` section: FNV-1a hashes of what a run produced (README
// "Determinism"); the same scenario and seed give the same hashes.
nlohmann::json determinism_hashes(std::uint64_t pose_hash, const MetricMapper* mapper,
                                  SemanticMapper* semantic, std::vector<std::uint8_t>& classes,
                                  const Topology* topology, const VictimMapper* victims) {
  nlohmann::json j = {{"poses", hex(pose_hash)}};
  std::uint64_t all = fnv1a(kFnvOffset, &pose_hash, sizeof pose_hash);
  const auto add = [&](const char* part, std::uint64_t h) {
    j[part] = hex(h);
    all = fnv1a(all, &h, sizeof h);
  };
  if (mapper) {
    const OccupancyGrid& grid = mapper->grid();
    std::uint64_t h = kFnvOffset;
    for (size_t i = 0; i < grid.spec().voxel_count(); ++i) {
      if (grid.state(i) == VoxelState::occupied) h = fnv1a(h, &i, sizeof i);
    }
    add("occupied_voxels", h);
    if (semantic) {
      if (classes.empty()) classes = semantic->voxel_classes(grid);
      add("voxel_labels", fnv1a(kFnvOffset, classes.data(), classes.size()));
    }
  }
  if (topology) {
    std::uint64_t h = kFnvOffset;
    for (const TopoNode& n : topology->nodes) {
      h = fnv1a(h, n.position_m.data(), 3 * sizeof(double));
      h = fnv1a(h, &n.seg_class, sizeof n.seg_class);
    }
    for (const TopoEdge& e : topology->edges) {
      const int ends[2] = {e.a, e.b};
      h = fnv1a(h, ends, sizeof ends);
    }
    add("graph", h);
  }
  if (victims) {
    std::uint64_t h = kFnvOffset;
    for (const Eigen::Vector3d& p : victims->found_positions())
      h = fnv1a(h, p.data(), 3 * sizeof(double));
    add("victims", h);
  }
  j["all"] = hex(all);
  return j;
}

// The report's `faults` section: what was injected and what it did.
nlohmann::json fault_report(const FaultOptions& f, const FaultRecord& done, std::int64_t frames) {
  nlohmann::json j = nlohmann::json::object();
  if (f.dropped_frames > 0) {
    j["dropped_frames"] = {{"share", f.dropped_frames},
                           {"frames_dropped", done.frames_dropped},
                           {"of_frames", frames}};
  }
  if (f.stuck_wheel >= 0) {
    j["stuck_wheel"] = {{"wheel", wheel_name(f.stuck_wheel)},
                        {"from_s", f.stuck_from_s},
                        {"for_s", f.stuck_for_s},
                        {"stuck_s", done.stuck_wheel_s}};
  }
  if (f.glimpse_victim >= 0) {
    j["victim_glimpse"] = {{"victim", f.glimpse_victim},
                           {"frames", f.glimpse_frames},
                           {"frames_seen", done.glimpse_frames_seen},
                           {"hidden_at_s", done.glimpse_hidden_at_s}};
  }
  return j;
}

}  // namespace

MissionResult run_mission(const MissionOptions& options) {
  const Arena arena = options.arena ? *options.arena : load_arena_file(options.arena_path);
  RobotParams robot = options.robot ? *options.robot : load_robot_params(options.robot_path);
  if (!options.depth_noise) robot.camera.noise.enabled = false;
  const bool explore = options.explore || arena.route_m.empty();
  if (explore && !(options.metric_map && options.semantic_map)) {
    throw ConfigError(
        std::string(arena.route_m.empty() ? "arena " + arena.name + " has no route" : "--explore") +
        ": exploration plans on the metric and semantic maps; turn them on (or "
        "give the arena a route)");
  }
  SimulationOptions sim_options;
  sim_options.seed = options.seed;
  sim_options.steer_by_ground_truth = options.steer_by_ground_truth;
  sim_options.plane_floor = options.plane_floor;
  sim_options.faults = options.faults;
  sim_options.faults.glimpse_every_n_frames = std::max(1, options.victims.every_n_frames);

  const auto wall_start = std::chrono::steady_clock::now();
  Simulation sim(arena, robot, sim_options);
  ModuleTiming& timing = sim.timing();
  ProgressLine progress;
  // The truth's view of the victims, on the frames the detector sees (the yardstick it is
  // scored by).
  const int visibility_every = std::max(1, options.victims.every_n_frames);
  VictimVisibility visibility(sim.model(), visibility_every, 200);
  std::unique_ptr<MetricMapper> mapper;
  std::unique_ptr<SemanticMapper> semantic;
  if (options.metric_map) {
    mapper = std::make_unique<MetricMapper>(sim.model(), robot.camera, options.map);
    if (options.semantic_map) {
      SemanticMapOptions semantic_options = options.semantic;
      if (semantic_options.model.empty()) {
        semantic_options.model = assets_dir() / "models" / "dgcnn_slim.pt";
      }
      semantic = std::make_unique<SemanticMapper>(semantic_options, mapper->grid().spec());
    }
  }
  std::unique_ptr<VictimMapper> victims;
  if (options.victim_search) {
    VictimMapOptions victim_options = options.victims;
    if (victim_options.model.empty())
      victim_options.model = assets_dir() / "models" / "victim_detector.pt";
    victims = std::make_unique<VictimMapper>(victim_options);
  }
  // The window first: without a display the mission stops before anything is written.
  double window_ms = 0.0;  // showing and waiting for the wall clock
  std::unique_ptr<MissionWindow> window;
  if (options.window && mapper) window = std::make_unique<MissionWindow>(1280, 480);
  std::unique_ptr<MissionVideo> video;
  const std::filesystem::path video_path = options.out_dir / arena.name / "mission.avi";
  if (options.video && options.write_files && mapper) {
    std::filesystem::create_directories(video_path.parent_path());
    video = std::make_unique<MissionVideo>(video_path, options.video_fps);
  }
  const int video_every = std::max(1, options.victims.every_n_frames);
  const auto viewing = [&] { return video || (window && window->open()); };
  // Loading the arena into physics and the renderer, voxelising the truth, loading networks.
  timing.add("setup", ms_since(wall_start));
  // The topological map as it grows during the mapping drive (the study's figure 18).
  nlohmann::json topology_history = nlohmann::json::array();
  double next_history_s = options.topology.history_every_s;
  size_t nodes_so_far = 0;
  const bool navigate = options.navigate && semantic;
  // Where the robot believes it has driven (x, y and the ground's z), on every frame read.
  std::vector<Eigen::Vector3d> track;
  bool mapping_phase = true;
  const double chassis_z = robot.chassis.clearance_m + 0.5 * robot.chassis.size_m.z();
  const auto ground_point = [&] {
    const Transform T =
        options.steer_by_ground_truth ? sim.robot().T_world_body() : sim.odometry().T_world_body();
    return Eigen::Vector3d(T.translation().x(), T.translation().y(),
                           T.translation().z() - chassis_z);
  };
  // The metric map in 3D at a quarter, half and three quarters of the route (and at its end).
  const bool pictures = options.pictures && options.write_files && mapper;
  std::vector<std::pair<int, ColorImage>> map_steps;  // per cent of the route, picture
  size_t next_step = 1;
  const size_t waypoint_count = sim.follower().waypoint_count();
  // Exploration: the coverage of the true reachable floor, sampled at each map rebuild (the
  // yardstick; the explorer never sees it).
  std::optional<ReachableFloor> reachable;
  if (mapper && semantic) {
    const ModuleTiming::Scope timed(timing, "truth_scoring");
    TraversabilityParams body = options.topology.traversability;
    body.robot_radius_m = body.body_radius_m;
    body.level_ramps_are_floor = false;  // the truth's labels are right
    const Pose2 s = sim.robot().pose2();
    reachable.emplace(sim.model(), cells_of(mapper->grid().spec()), body,
                      Eigen::Vector2d(s.x_m, s.y_m));
  }
  struct Coverage {
    double share = 0.0, last_sample_s = -1e9;
    double t90_s = -1, t99_s = -1, d90_m = -1, d99_m = -1;
    nlohmann::json timeline = nlohmann::json::array();  // [time_s, distance_m, share]
  } coverage;
  const auto record_coverage = [&](const TraversabilityMap& map, double t, double d) {
    coverage.share = reachable->observed_share(map);
    if (coverage.share >= 0.9 && coverage.t90_s < 0) coverage.t90_s = t, coverage.d90_m = d;
    if (coverage.share >= 0.99 && coverage.t99_s < 0) coverage.t99_s = t, coverage.d99_m = d;
    if (t - coverage.last_sample_s >= 10.0) {
      coverage.timeline.push_back({t, d, coverage.share});
      coverage.last_sample_s = t;
    }
  };
  // The odometry's drift against the truth through the mapping drive, at every camera frame:
  // mean and largest, and every 10 s [time_s, position error m, yaw error deg, x error m, y
  // error m, height error m] (where a drive lost its pose: a turn, a ramp, a wall it brushed;
  // x, y and height signed, odometry less truth, world frame: which way the map and the
  // victims are shifted).
  struct Drift {
    double sum_m = 0.0, max_m = 0.0, last_sample_s = -1e9;
    std::int64_t samples = 0;
    nlohmann::json timeline = nlohmann::json::array();
    void sample(double t, const Pose2& odom, const Pose2& truth, double height_error_m) {
      const double e = std::hypot(odom.x_m - truth.x_m, odom.y_m - truth.y_m);
      sum_m += e, max_m = std::max(max_m, e), ++samples;
      if (t - last_sample_s >= 10.0) {
        const double yaw = rad_to_deg(std::abs(wrap_angle_rad(odom.yaw_rad - truth.yaw_rad)));
        timeline.push_back({t, e, yaw, odom.x_m - truth.x_m, odom.y_m - truth.y_m, height_error_m});
        last_sample_s = t;
      }
    }
  } drift;
  // Share of the mapping drive done, for the pictures at its quarters.
  const auto drive_share = [&] {
    if (explore) return coverage.share;
    return waypoint_count ? double(sim.follower().waypoints_reached()) / double(waypoint_count)
                          : 0.0;
  };
  const auto every = [](std::int64_t index, int n) { return index % std::max(1, n) == 0; };
  const auto map_due = [&](std::int64_t index) {
    return mapper && every(index, options.map.every_n_frames);
  };
  // Each frame is rendered only as far as its readers need: labels for the truth's view of
  // the victims and the semantic points' scoring, colour for the detector, depth for the map.
  // The navigation phase reads no frames (the maps are the mapping drive's).
  sim.set_frame_need([&](std::int64_t index) {
    if (viewing() && every(index, video_every)) return FrameNeed::full;
    if (!mapping_phase) return FrameNeed::none;
    if (every(index, visibility_every) ||
        (semantic && every(index, options.semantic.every_n_frames)) ||
        (victims && every(index, options.victims.every_n_frames))) {
      return FrameNeed::full;
    }
    return map_due(index) ? FrameNeed::depth : FrameNeed::none;
  });
  // The video's and the window's frame: the camera with this frame's detections beside the
  // map. The window's wait for the wall clock is timed apart (it is the viewer's pace).
  const auto add_view_frame = [&](const CameraFrame& frame, bool detected) {
    ColorImage view;
    {
      const ModuleTiming::Scope timed(timing, "video");
      char caption[96];
      std::snprintf(caption, sizeof caption, "%s  %.1f s  victims %zu",
                    mapping_phase ? "mapping" : "navigation", frame.time_s,
                    victims ? victims->found() : size_t(0));
      static const std::vector<Detection> none;
      view = compose_mission_view(
          frame.color, detected && victims ? victims->last_detections() : none, mapper->grid(),
          sim.steering_pose(),
          victims ? victims->found_positions() : std::vector<Eigen::Vector3d>{}, caption);
      if (video) video->add(view);
    }
    if (window && window->open()) {
      const auto t0 = std::chrono::steady_clock::now();
      window->show(view, frame.time_s);
      window_ms += ms_since(t0);
    }
  };
  // The odometry's height against the ground seen before (HeightAnchor): on the frames the
  // metric map takes, while the robot stands level (on a slope the odometry's x, y error along
  // it reads as a height error); the frame's points anchor while the anchor trusts the height
  // (with HeightAnchorParams::level_only, not after a climb or a tilt until it is measured
  // again).
  std::optional<HeightAnchor> anchor;
  struct AnchorStats {
    size_t frames = 0, corrections = 0, not_anchoring = 0;
    double corrected_m = 0.0, largest_offset_m = 0.0;
  } anchor_stats;
  const auto localizes = [&](bool on) { return on && mapper && !options.map_by_ground_truth; };
  if (localizes(options.height_anchor)) {
    const CellSpec cells = cells_of(mapper->grid().spec());
    HeightAnchorParams params = options.anchor;
    params.resolution_m = cells.resolution_m;
    anchor.emplace(cells.origin_m, cells.dims, params);
  }
  // The odometry's x, y and heading against the walls seen before (WallMatcher), on the same
  // frames, before the height (the anchor's cells are found by x, y).
  std::optional<WallMatcher> walls;
  struct WallStats {
    size_t frames = 0, corrections = 0;
    double corrected_m = 0.0, corrected_deg = 0.0, largest_m = 0.0, largest_deg = 0.0;
  } wall_stats;
  if (localizes(options.wall_match)) {
    const CellSpec cells = cells_of(mapper->grid().spec());
    walls.emplace(cells.origin_m, cells.resolution_m * cells.dims.cast<double>(), options.walls);
  }
  // A mapped frame's depth points up to max_depth_m, every 8th pixel each way (80 x 60 of the
  // 640 x 480), in the world frame as the odometry (with IMU attitude) puts them.
  constexpr int kStride = 8;
  std::vector<Eigen::Vector3f> frame_points;
  std::vector<int> frame_columns;  // each point's pixel column / kStride
  Eigen::Vector3f frame_camera;    // the camera's position (world frame)
  const auto odometry_points = [&](const CameraFrame& frame, float max_depth_m) {
    frame_points.clear();
    frame_columns.clear();
    const CameraIntrinsics& k = sim.camera().intrinsics();
    const Transform T = sim.odometry().T_world_body() * sim.camera().T_body_camera();
    const Eigen::Matrix3f R = T.linear().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    frame_camera = t;
    if (frame.depth.pixels.size() != size_t(k.width) * size_t(k.height)) return;
    for (int v = kStride / 2; v < k.height; v += kStride) {
      for (int u = kStride / 2; u < k.width; u += kStride) {
        const float z = frame.depth.pixels[size_t(v) * size_t(k.width) + size_t(u)];
        if (!(z > 0.0f) || z > max_depth_m) continue;
        const Eigen::Vector3f ray(float((u + 0.5 - k.cx) / k.fx), float((v + 0.5 - k.cy) / k.fy),
                                  1.0f);
        frame_points.push_back(R * (ray * z) + t);
        frame_columns.push_back(u / kStride);
      }
    }
  };
  std::vector<Eigen::Vector2f> wall_points, ray_ends;
  const auto match_walls = [&](const CameraFrame& frame) {
    odometry_points(frame, std::numeric_limits<float>::infinity());
    walls->wall_points(frame_points, wall_points);
    std::vector<Eigen::Vector2f> camera{frame_camera.head<2>()};
    ++wall_stats.frames;
    const Pose2 odom = sim.odometry().pose();
    const Eigen::Vector2d pivot(odom.x_m, odom.y_m);
    const WallMatch c = walls->match(wall_points, pivot, camera.front().cast<double>());
    if (c.accepted) {
      const double g = options.wall_match_gain;
      sim.odometry().correct_pose(g * c.dx_m, g * c.dy_m, g * c.dyaw_rad);
      ++wall_stats.corrections;
      wall_stats.corrected_m += g * std::hypot(c.dx_m, c.dy_m);
      wall_stats.corrected_deg += g * rad_to_deg(std::abs(c.dyaw_rad));
      wall_stats.largest_m = std::max(wall_stats.largest_m, std::hypot(c.dx_m, c.dy_m));
      wall_stats.largest_deg = std::max(wall_stats.largest_deg, rad_to_deg(std::abs(c.dyaw_rad)));
    }
    // The frame's walls join the map where the match puts them: when they agree with the
    // walls known, or saw too few of them to say (new walls).
    if (walls->joins(c)) {
      WallMatcher::move(c, pivot, wall_points);
      walls->add(wall_points);
      // The space seen: a ray to the farthest point of each pixel column (the rays of a
      // column's pixels differ in length, hardly in direction).
      ray_ends.assign(size_t(sim.camera().intrinsics().width / kStride), camera.front());
      for (size_t i = 0; i < frame_points.size(); ++i) {
        Eigen::Vector2f& end = ray_ends[size_t(frame_columns[i])];
        const Eigen::Vector2f p = frame_points[i].head<2>();
        if ((p - camera.front()).squaredNorm() > (end - camera.front()).squaredNorm()) end = p;
      }
      WallMatcher::move(c, pivot, ray_ends);
      WallMatcher::move(c, pivot, camera);
      walls->observe(camera.front().cast<double>(), ray_ends);
    }
  };
  const auto anchor_height = [&](const CameraFrame& frame) {
    constexpr float kMaxDepthM = 2.5f;  // depth noise 1 cm there (robot file)
    odometry_points(frame, kMaxDepthM);
    std::vector<Eigen::Vector3f>& anchor_points = frame_points;
    ++anchor_stats.frames;
    // The IMU's attitude (exact here, as the odometry reads it).
    const double limit = deg_to_rad(options.anchor_level_deg);
    const bool level =
        std::abs(sim.robot().pitch_rad()) <= limit && std::abs(sim.robot().roll_rad()) <= limit;
    const std::optional<double> off =
        level ? anchor->offset_m(anchor_points) : std::optional<double>{};
    if (off) {
      const double dz = -options.anchor_gain * *off;
      sim.odometry().correct_height(dz);
      for (Eigen::Vector3f& p : anchor_points) p.z() += float(dz);
      ++anchor_stats.corrections;
      anchor_stats.corrected_m += std::abs(dz);
      anchor_stats.largest_offset_m = std::max(anchor_stats.largest_offset_m, std::abs(*off));
    }
    if (anchor->trusts(level, off, frame.time_s)) {
      anchor->add(anchor_points);
    } else {
      ++anchor_stats.not_anchoring;
    }
  };
  sim.set_frame_callback([&](const CameraFrame& frame) {
    if (!mapping_phase) {
      if (viewing() && every(frame.index, video_every)) add_view_frame(frame, false);
      return;
    }
    if (!frame.labels.empty()) {
      const ModuleTiming::Scope timed(timing, "victims_in_view");
      visibility.observe(frame);
    }
    track.push_back(ground_point());
    drift.sample(frame.time_s, sim.odometry().pose(), sim.robot().pose2(),
                 sim.odometry().z_m() - sim.robot().T_world_body().translation().z());
    if (navigate && options.topology.history_every_s > 0 && frame.time_s >= next_history_s) {
      const ModuleTiming::Scope timed(timing, "topology");
      next_history_s += options.topology.history_every_s;
      semantic->wait();
      const TopologyBuild b = build_mission_topology(
          mapper->grid(), semantic->voxel_classes(mapper->grid()), track, options.topology);
      nodes_so_far = b.topology.nodes.size();
      topology_history.push_back({{"time_s", frame.time_s},
                                  {"nodes", b.topology.nodes.size()},
                                  {"edges", b.topology.edges.size()},
                                  {"nodes_by_class", nodes_by_class(b.topology)}});
    }
    if (walls && map_due(frame.index)) {
      const ModuleTiming::Scope timed(timing, "wall_match");
      match_walls(frame);
    }
    if (anchor && map_due(frame.index)) {
      const ModuleTiming::Scope timed(timing, "height_anchor");
      anchor_height(frame);
    }
    // The camera pose the robot believes: odometry (with IMU attitude) and the mount.
    const Transform T_world_camera =
        options.map_by_ground_truth ? frame.T_world_camera
                                    : sim.odometry().T_world_body() * sim.camera().T_body_camera();
    const CameraIntrinsics& k = sim.camera().intrinsics();
    if (map_due(frame.index)) {
      const ModuleTiming::Scope timed(timing, "metric_map");
      mapper->insert(frame, k, T_world_camera);
    }
    if (semantic && semantic->points_due(frame)) {
      const ModuleTiming::Scope timed(timing, "semantic_points");
      semantic->add_points(frame, k, T_world_camera);
    }
    if (semantic && semantic->segmentation_due(frame.time_s)) {
      // Cutting the blocks and waiting for the previous pass here; the network runs on the
      // second thread (segmentation_network). One call per block.
      const auto t0 = std::chrono::steady_clock::now();
      const int blocks = semantic->segment_grown(frame.time_s);
      timing.add("segmentation", ms_since(t0), blocks);
    }
    const bool detected = victims && victims->due(frame);
    if (detected) {
      const ModuleTiming::Scope timed(timing, "victim_detector");
      victims->observe(frame, k, T_world_camera);
    }
    if (viewing() && every(frame.index, video_every)) add_view_frame(frame, detected);
    if (pictures && next_step < 4 && drive_share() * 4 >= double(next_step)) {
      const ModuleTiming::Scope timed(timing, "pictures");
      map_steps.emplace_back(int(25 * next_step),
                             render_picture(voxel_map_mesh(mapper->grid(), nullptr), arena.size_m,
                                            PictureView::oblique));
      ++next_step;
    }
    if (progress.due()) {
      progress.show(progress_text(explore ? "exploring" : "mapping", frame.time_s,
                                  ms_since(wall_start) / 1000.0, mapper.get(), nodes_so_far,
                                  victims.get()));
    }
  });
  // Exploration drives the mapping phase in the route's place.
  std::unique_ptr<Explorer> explorer;
  // From the explorer's first final check on, its maps take the final class fill.
  bool final_fill = false;
  if (explore) {
    const Eigen::Vector3d start_ground = ground_point();
    std::optional<std::vector<size_t>> start_floor;
    explorer = std::make_unique<Explorer>(
        robot.controller, options.exploration,
        [&, start_ground, start_floor](bool final_check) mutable {
          const ModuleTiming::Scope timed(timing, "exploration");
          // Before ending for want of frontiers, every point gets its class.
          if (final_check) {
            semantic->finish();
          } else {
            semantic->wait();
          }
          std::vector<std::uint8_t> classes = semantic->voxel_classes(mapper->grid());
          final_fill = final_fill || final_check;
          fill_unclassified(mapper->grid(), classes,
                            final_fill ? options.exploration.final_class_fill_passes
                                       : options.exploration.class_fill_passes);
          TraversabilityMap map = TraversabilityMap::from_maps(
              mapper->grid(), classes,
              explorer_traversability(options.topology.traversability, options.exploration));
          // What the camera has seen, before what the robot assumes.
          record_coverage(map, sim.loop().sim_time_s(), sim.distance_m());
          map.mark_driven(track, options.topology.track_radius_m);
          // The ground round the start, as the first look round (the first map) shows it.
          if (!start_floor) {
            start_floor = map.floor_round(start_ground, options.exploration.start_radius_m);
          }
          map.assume_floor(*start_floor, start_ground.z());
          // A victim found is not driven over: where the map takes its body for ground (the
          // segmentation labels one lying down an inclined ramp, with sides a wheel climbs),
          // not where it holds it already (a sitting one stands as high as a wall).
          if (victims) {
            std::vector<Eigen::Vector2d> found;
            for (const Eigen::Vector3d& v : victims->found_positions())
              found.push_back(v.head<2>());
            mark_found_victims(map, found, options.exploration);
          }
          return map;
        });
    if (victims) {
      explorer->set_leads([&] {
        std::vector<Eigen::Vector2d> leads;
        for (const TrackedVictim& t : victims->unconfirmed())
          leads.push_back(t.position_m.head<2>());
        return leads;
      });
    }
    sim.set_driver(
        [&](const Pose2& pose, double t_s) {
          return explorer->update(pose, t_s, sim.robot().pitch_rad(), sim.robot().roll_rad());
        },
        [&] { return explorer->done(); });
  }
  const double exploration_budget_s = options.exploration.budget_s > 0
                                          ? options.exploration.budget_s
                                          : 300.0 + 2.0 * arena.size_m.x() * arena.size_m.y();
  const double budget_s = options.max_sim_time_s > 0 ? options.max_sim_time_s
                          : explore                  ? exploration_budget_s
                                                     : sim.route_time_budget_s();
  MissionResult result;
  result.stop_reason = sim.run(budget_s);
  result.interrupted = result.stop_reason == StopReason::interrupted;
  const double mapping_sim_s = sim.loop().sim_time_s();
  const double mapping_distance_m = sim.distance_m();
  // How far the odometry (the pose the maps were built from) has drifted when the drive ends.
  const Pose2 mapping_odom = sim.odometry().pose(), mapping_truth = sim.robot().pose2();
  const nlohmann::json mapping_odometry = {
      {"position_error_m",
       std::hypot(mapping_odom.x_m - mapping_truth.x_m, mapping_odom.y_m - mapping_truth.y_m)},
      {"yaw_error_deg",
       rad_to_deg(std::abs(wrap_angle_rad(mapping_odom.yaw_rad - mapping_truth.yaw_rad)))},
      {"mean_position_error_m", drift.samples ? drift.sum_m / double(drift.samples) : 0.0},
      {"max_position_error_m", drift.max_m},
      {"error_timeline", drift.timeline},
      // The height integrated from the wheels on slopes: a slide down a ramp's side or off a
      // platform's edge turns no wheel, and every surface seen after it is mapped that much off.
      {"height_error_m",
       std::abs(sim.odometry().z_m() - sim.robot().T_world_body().translation().z())},
      {"height_anchor", anchor
                            ? nlohmann::json{{"frames", anchor_stats.frames},
                                             {"corrections", anchor_stats.corrections},
                                             {"frames_not_anchoring", anchor_stats.not_anchoring},
                                             {"corrected_m", anchor_stats.corrected_m},
                                             {"largest_offset_m", anchor_stats.largest_offset_m},
                                             {"anchors", anchor->anchors()}}
                            : nlohmann::json(nullptr)},
      {"wall_match", walls ? nlohmann::json{{"frames", wall_stats.frames},
                                            {"corrections", wall_stats.corrections},
                                            {"corrected_m", wall_stats.corrected_m},
                                            {"corrected_deg", wall_stats.corrected_deg},
                                            {"largest_m", wall_stats.largest_m},
                                            {"largest_deg", wall_stats.largest_deg},
                                            {"wall_cells", walls->walls()}}
                           : nlohmann::json(nullptr)}};
  // Why the mapping drive ended, in the report's words.
  std::string mapping_stop(stop_reason_name(result.stop_reason));
  if (explore) {
    // --max-sim-time caps the whole run (timed_out, no navigation); the exploration's own
    // budget ends the exploration only (time_budget).
    const bool own_budget = options.max_sim_time_s <= 0;
    mapping_stop = result.stop_reason == StopReason::driver_done ? explorer->end_reason()
                   : result.stop_reason == StopReason::timed_out && own_budget ? "time_budget"
                                                                               : mapping_stop;
  }
  result.mapping_complete =
      explore ? mapping_stop == "explored" : result.stop_reason == StopReason::route_completed;
  // Navigation follows a finished drive, and an exploration that ran out of time or ended
  // stuck (targets failed in a row: the map it built still holds most of the arena, and a user
  // wants to know whether the goal can be reached over it).
  const bool mapped = result.mapping_complete ||
                      (explore && (mapping_stop == "time_budget" || mapping_stop == "stuck"));

  // Planning and navigation to the goal over the maps the drive built.
  std::optional<TopologyBuild> topology;
  std::optional<TraversabilityMap> truth_map;
  nlohmann::json navigation;
  // The semantic map's class per voxel once the drive is over (the maps no longer change):
  // the topology's input and the pictures'.
  std::vector<std::uint8_t> classes;
  if (navigate && mapped) {
    {
      const auto t0 = std::chrono::steady_clock::now();
      const int blocks = semantic->finish();
      timing.add("segmentation", ms_since(t0), blocks);
    }
    {
      const ModuleTiming::Scope timed(timing, "topology");
      classes = semantic->voxel_classes(mapper->grid());
    }
    mapping_phase = false;
    if (options.navigate_from_start) sim.return_to_start();
    const Pose2 start = sim.steering_pose();
    track.push_back(ground_point());
    {
      const ModuleTiming::Scope timed(timing, "topology");
      topology = build_mission_topology(mapper->grid(), classes, track, options.topology);
    }
    nodes_so_far = topology->topology.nodes.size();
    // The yardstick: the shortest path the true arena allows the robot's body (no margin),
    // from the true start.
    double shortest_m = 0.0;
    {
      const ModuleTiming::Scope timed(timing, "truth_scoring");
      TraversabilityParams body = options.topology.traversability;
      body.robot_radius_m = body.body_radius_m;
      body.level_ramps_are_floor = false;
      truth_map.emplace(true_traversability(sim.model(), topology->map.spec(), body));
      const Pose2 true_start = sim.robot().pose2();
      shortest_m = truth_map->shortest_path_m({true_start.x_m, true_start.y_m}, arena.goal_m);
    }
    std::optional<Navigator> navigator_storage;
    {
      const ModuleTiming::Scope timed(timing, "planning");
      navigator_storage.emplace(robot.controller, options.navigation, topology->topology,
                                topology->map, arena.goal_m);
    }
    Navigator& navigator = *navigator_storage;
    sim.set_driver(
        [&](const Pose2& pose, double t_s) {
          if (progress.due()) {
            progress.show(progress_text("navigation", t_s, ms_since(wall_start) / 1000.0,
                                        mapper.get(), nodes_so_far, victims.get()));
          }
          return navigator.update(pose, t_s);
        },
        [&] { return navigator.done(); });
    const double distance_before = sim.distance_m();
    const double nav_budget_s =
        options.navigation.slack_s * 4 +
        3.0 * std::max(shortest_m, (arena.goal_m - Eigen::Vector2d(start.x_m, start.y_m)).norm()) /
            robot.controller.speed_mps;
    const StopReason nav_stop = sim.run(nav_budget_s);
    if (nav_stop == StopReason::interrupted) result.interrupted = true;
    const double driven_m = sim.distance_m() - distance_before;
    const Pose2 end = sim.robot().pose2();
    navigation = navigator.report();
    navigation["stop_reason"] = nav_stop == StopReason::driver_done
                                    ? navigator.end_reason()
                                    : std::string(stop_reason_name(nav_stop));
    navigation["path_length_m"] = driven_m;
    navigation["time_s"] = sim.loop().sim_time_s() - mapping_sim_s;
    navigation["shortest_true_path_m"] = shortest_m;
    navigation["path_ratio"] = shortest_m > 0 ? driven_m / shortest_m : 0.0;
    navigation["final_goal_error_m"] = (Eigen::Vector2d(end.x_m, end.y_m) - arena.goal_m).norm();
    navigation["graph"] =
        options.topology.graph.keep_all_free_edges ? "all_free_edges" : "spanning_tree";
    result.navigated = true;
    result.goal_reached = navigator.goal_reached();
    navigation["goal_reached"] = result.goal_reached;
  }
  progress.clear();

  const double sim_s = sim.loop().sim_time_s();
  const Transform T_true = sim.robot().T_world_body();
  const Pose2 odom = sim.odometry().pose();
  const Pose2 truth = sim.robot().pose2();
  nlohmann::json& r = result.report;
  r["arena"] = arena.name;
  r["arena_file"] = options.arena_path.string();
  r["robot_file"] = options.robot_path.string();
  r["seed"] = options.seed;
  r["sim_time_s"] = sim_s;
  r["frames"] = sim.frames();
  r["frames_rendered"] = {
      {"full", sim.frames_rendered_full()},
      {"depth_only", sim.frames_rendered_depth()},
      {"skipped", sim.frames() - sim.frames_rendered_full() - sim.frames_rendered_depth()}};
  r["distance_m"] = sim.distance_m();
  r["route_completed"] = result.stop_reason == StopReason::route_completed;
  r["stop_reason"] = mapping_stop;
  r["mapping_drive"] = explore ? "exploration" : "route";
  r["mapping_odometry"] = mapping_odometry;
  r["waypoints_reached"] = sim.follower().waypoints_reached();
  r["waypoints"] = sim.follower().waypoint_count();
  r["final_pose"] = pose_json(T_true);
  r["steered_by"] = options.steer_by_ground_truth ? "ground_truth" : "odometry";
  r["floor_physics"] = options.plane_floor ? "plane" : "box";
  r["options"] = options_json(options, explore, robot.camera.noise.enabled);
  r["depth_noise"] = robot.camera.noise.enabled;
  r["mapped_by"] = options.map_by_ground_truth ? "ground_truth" : "odometry";
  r["odometry"] = {
      {"final_pose", {{"x_m", odom.x_m}, {"y_m", odom.y_m}, {"yaw_deg", rad_to_deg(odom.yaw_rad)}}},
      {"position_error_m", std::hypot(odom.x_m - truth.x_m, odom.y_m - truth.y_m)},
      {"yaw_error_deg", rad_to_deg(std::abs(wrap_angle_rad(odom.yaw_rad - truth.yaw_rad)))},
      {"distance_m", sim.odometry().distance_m()},
      {"longest_wheel_stall_s", sim.faults().longest_stall_s},
      {"stalled_wheel", sim.faults().stalled_wheel >= 0
                            ? nlohmann::json(wheel_name(sim.faults().stalled_wheel))
                            : nlohmann::json()}};
  // Each module's rate during the mapping drive (the camera's rate over its frame stride).
  const double camera_hz = robot.camera.rate_hz;
  const auto module_hz = [&](int every_n_frames) {
    return camera_hz / std::max(1, every_n_frames);
  };
  r["rates_hz"] = {{"physics", robot.tick_hz},
                   {"controller", robot.controller.rate_hz},
                   {"camera", robot.camera.rate_hz},
                   {"victims_in_view", module_hz(visibility_every)}};
  if (mapper) r["rates_hz"]["metric_map"] = module_hz(options.map.every_n_frames);
  if (semantic) {
    r["rates_hz"]["semantic_points"] = module_hz(options.semantic.every_n_frames);
    r["rates_hz"]["segmentation_passes"] = 1.0 / options.semantic.segment_every_s;
  }
  if (victims) r["rates_hz"]["victim_detector"] = module_hz(options.victims.every_n_frames);
  r["victims_in_view"] = visibility.report();
  if (semantic) {
    const auto t0 = std::chrono::steady_clock::now();
    const int blocks = semantic->finish();
    timing.add("segmentation", ms_since(t0), blocks);
    // With the network on the second thread, its own time (it overlaps the main thread's).
    if (options.semantic.background) {
      timing.set_background("segmentation_network", semantic->network_ms(),
                            std::int64_t(semantic->segmentations()));
    }
  }
  {
    const ModuleTiming::Scope timed(timing, "truth_scoring");
    if (mapper) r["metric_map"] = mapper->report();
    if (semantic) r["semantic"] = semantic->report(mapper->grid());
    if (victims) r["victims"] = victims->report(sim.model());
    if (reachable) {
      // The final maps' coverage (with every point classified), as the exploration measures it.
      std::vector<std::uint8_t> filled =
          classes.empty() ? semantic->voxel_classes(mapper->grid()) : classes;
      fill_unclassified(mapper->grid(), filled);
      const TraversabilityMap seen =
          TraversabilityMap::from_maps(mapper->grid(), filled, options.topology.traversability);
      size_t unknown = 0, obstacle = 0;
      reachable->missing(seen, unknown, obstacle);
      // Where the unseen floor lies: the ten largest patches (cells, world centroid and bounds).
      nlohmann::json regions = nlohmann::json::array();
      for (const ReachableFloor::MissingRegion& g : reachable->missing_regions(seen)) {
        if (regions.size() == 10) break;
        regions.push_back({{"cells", g.cells},
                           {"unknown", g.unknown},
                           {"obstacle", g.obstacle},
                           {"centroid_m", {g.centroid_m.x(), g.centroid_m.y()}},
                           {"min_m", {g.min_m.x(), g.min_m.y()}},
                           {"max_m", {g.max_m.x(), g.max_m.y()}}});
      }
      r["coverage"] = {{"reachable_floor_m2", reachable->area_m2()},
                       {"observed_share", reachable->observed_share(seen)},
                       {"missing_cells", {{"unknown", unknown}, {"obstacle", obstacle}}},
                       {"missing_regions", regions},
                       {"mapping_distance_m", mapping_distance_m},
                       {"mapping_time_s", mapping_sim_s}};
      if (explore) record_coverage(seen, mapping_sim_s, mapping_distance_m);
    }
    if (explorer) {
      nlohmann::json& e = r["exploration"] = explorer->report();
      const auto or_null = [](double v) { return v >= 0 ? nlohmann::json(v) : nlohmann::json(); };
      e["stop_reason"] = mapping_stop;
      e["budget_s"] = budget_s;
      e["time_s"] = mapping_sim_s;
      e["distance_m"] = mapping_distance_m;
      e["coverage"] = coverage.share;
      e["time_to_90_s"] = or_null(coverage.t90_s);
      e["time_to_99_s"] = or_null(coverage.t99_s);
      e["distance_to_90_m"] = or_null(coverage.d90_m);
      e["distance_to_99_m"] = or_null(coverage.d99_m);
      e["coverage_timeline"] = coverage.timeline;
    }
    if (topology) {
      r["topology"] = topology_report(*topology, sim.model(), *truth_map);
      r["topology"]["history"] = topology_history;
      r["navigation"] = navigation;
    }
  }
  r["determinism"] = determinism_hashes(sim.pose_hash(), mapper.get(), semantic.get(), classes,
                                        topology ? &topology->topology : nullptr, victims.get());
  if (options.faults.any()) r["faults"] = fault_report(options.faults, sim.faults(), sim.frames());
  r["interrupted"] = result.interrupted;
  if (result.interrupted) {
    r["interrupt"] = {{"signal", std::string(interrupt_signal_name())},
                      {"phase", mapping_phase ? "mapping" : "navigation"},
                      {"sim_time_s", sim_s},
                      {"pictures_skipped", pictures}};
  }
  r["pose_hash"] = hex(sim.pose_hash());
  if (sim.renderer()) r["renderer"] = sim.renderer()->gl_description();

  std::vector<int> path;
  if (options.write_files) {
    const ModuleTiming::Scope timed(timing, "exports");
    result.report_path = options.out_dir / arena.name / "report.json";
    if (mapper) mapper->write_exports(result.report_path.parent_path());
    if (semantic) semantic->write_exports(mapper->grid(), result.report_path.parent_path());
    if (victims) victims->write_images(result.report_path.parent_path());
    if (explorer && explorer->map()) {
      write_exploration_map(result.report_path.parent_path() / "exploration_map.png", *explorer);
    }
    if (topology && !topology->topology.nodes.empty()) {
      for (const auto& n : navigation["planned_path"]) path.push_back(n.get<int>());
      write_topology_exports(result.report_path.parent_path(), *topology, mapper->grid(), path);
    } else if (semantic && mapper && !track.empty()) {
      // No graph (the drive did not do its job, or the mission stopped after it): the classes
      // as they are and the track, so that `rescue topology` and `rescue traversability` can
      // rebuild the maps of a run that ended stuck.
      if (classes.empty()) classes = semantic->voxel_classes(mapper->grid());
      save_voxel_classes(result.report_path.parent_path() / "semantic_classes.bin", classes);
      write_file_atomic(result.report_path.parent_path() / "topology.json",
                        nlohmann::json{{"nodes", nlohmann::json::array()},
                                       {"edges", nlohmann::json::array()},
                                       {"path", nlohmann::json::array()},
                                       {"track_m", track_json(track)}}
                                .dump(2) +
                            "\n");
    }
    if (video) {
      const int frames = video->finish();
      r["video"] = {{"file", video_path.filename().string()},
                    {"frames", frames},
                    {"fps", options.video_fps},
                    {"every_n_camera_frames", video_every}};
    }
  }
  {
    if (pictures && !result.interrupted) {
      const ModuleTiming::Scope timed_pictures(timing, "pictures");
      const std::filesystem::path dir = result.report_path.parent_path() / "pictures";
      std::filesystem::create_directories(dir);
      map_steps.emplace_back(100, render_picture(voxel_map_mesh(mapper->grid(), nullptr),
                                                 arena.size_m, PictureView::oblique));
      for (const auto& [percent, image] : map_steps) {
        write_color_png(dir / ("metric_map_3d_" + std::to_string(percent) + ".png"), image);
      }
      if (semantic) {
        if (classes.empty()) classes = semantic->voxel_classes(mapper->grid());
        Mesh scene = voxel_map_mesh(mapper->grid(), &classes);
        write_color_png(dir / "semantic_map_3d.png",
                        render_picture(scene, arena.size_m, PictureView::oblique));
        if (topology) add_topology_mesh(scene, topology->topology, path);
        std::vector<Eigen::Vector3d> found, true_victims;
        if (victims) {
          for (const auto& v : r["victims"]["list"]) {
            const auto& p = v["position_m"];
            found.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
          }
        }
        for (const VictimTruth& v : sim.model().victims) true_victims.push_back(victim_centre(v));
        add_victim_markers(scene, found, true_victims);
        write_color_png(dir / "topology_3d.png",
                        render_picture(scene, arena.size_m, PictureView::oblique));
        write_color_png(dir / "overview_top.png",
                        render_picture(scene, arena.size_m, PictureView::top_down, 1600));
      }
    }
  }
  if (window) {
    r["window"] = {{"frames_shown", window->frames_shown()},
                   {"closed_by_user", !window->open()},
                   {"ms_showing_and_waiting", window_ms}};
    timing.add("window", window_ms, window->frames_shown());
  }
  // The whole run's wall time: set-up, the drive, planning, navigation, scoring and the exports
  // (all but writing report.json itself).
  const double wall_s = ms_since(wall_start) / 1000.0;
  r["wall_time_s"] = wall_s;
  r["real_time_factor"] = wall_s > 0 ? sim_s / wall_s : 0.0;
  r["timing"] = timing_report(timing, wall_s);
  r["peak_memory_mb"] = double(peak_resident_bytes()) / (1024.0 * 1024.0);
  if (options.write_files) write_file_atomic(result.report_path, r.dump(2) + "\n");
  return result;
}

const std::vector<std::string>& report_fields() {
  // clang-format off
  static const std::vector<std::string> fields = {
      "arena",           "arena_file",   "robot_file",       "seed",
      "sim_time_s",      "frames",       "frames_rendered",  "distance_m",
      "route_completed", "stop_reason",  "mapping_drive",    "mapping_odometry",
      "waypoints_reached", "waypoints",  "final_pose",       "steered_by",
      "floor_physics",   "options",
      "depth_noise",     "mapped_by",    "odometry",         "rates_hz",
      "victims_in_view", "metric_map",   "semantic",         "victims",
      "topology",        "navigation",   "coverage",         "exploration",
      "pose_hash",       "determinism",  "faults",           "interrupted",
      "interrupt",       "peak_memory_mb", "renderer",       "wall_time_s",
      "real_time_factor", "timing",      "scenario",         "video",
      "window"};
  // clang-format on
  return fields;
}

std::string mission_summary(const nlohmann::json& r) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << "arena " << r["arena"].get<std::string>() << ", seed " << r["seed"].get<std::uint64_t>()
    << "\n";
  if (r.contains("exploration")) {
    const auto& e = r["exploration"];
    const auto time_or_not = [](const nlohmann::json& t) {
      if (t.is_null()) return std::string("not reached");
      char text[32];
      std::snprintf(text, sizeof text, "%.0f s", t.get<double>());
      return std::string(text);
    };
    s << "  exploration: " << e["stop_reason"].get<std::string>() << " after "
      << e["time_s"].get<double>() << " s, " << e["distance_m"].get<double>() << " m, "
      << e["frontiers_visited"].get<int>() << " frontiers visited; coverage of the reachable floor "
      << e["coverage"].get<double>() << " (90 % at " << time_or_not(e["time_to_90_s"])
      << ", 99 % at " << time_or_not(e["time_to_99_s"]) << ")\n";
  } else {
    s << "  route: " << r["waypoints_reached"].get<size_t>() << " of "
      << r["waypoints"].get<size_t>() << " waypoints, " << r["stop_reason"].get<std::string>()
      << ", " << r["distance_m"].get<double>() << " m driven\n";
  }
  const auto& p = r["final_pose"];
  s << "  final pose: x " << p["x_m"].get<double>() << " m, y " << p["y_m"].get<double>()
    << " m, yaw " << p["yaw_deg"].get<double>() << " deg; odometry error "
    << r["odometry"]["position_error_m"].get<double>() << " m, "
    << r["odometry"]["yaw_error_deg"].get<double>() << " deg\n";
  if (r.contains("metric_map")) {
    const auto& m = r["metric_map"];
    s << "  metric map " << m["resolution_m"].get<double>()
      << " m: " << m["voxels"]["occupied"].get<size_t>() << " occupied, "
      << m["voxels"]["free"].get<size_t>() << " free; precision "
      << m["occupied_precision"].get<double>() << ", recall " << m["occupied_recall"].get<double>()
      << ", " << m["occupied_called_free"].get<size_t>()
      << " true voxels called free, surface coverage " << m["surface_coverage"].get<double>()
      << ", " << m["ms_per_frame"].get<double>() << " ms/frame\n";
  }
  if (r.contains("semantic")) {
    const auto& m = r["semantic"];
    s << "  semantic map (DGCNN " << m["network"].get<std::string>() << "): mean IoU "
      << m["mean_iou"].get<double>() << ", accuracy " << m["overall_accuracy"].get<double>()
      << "; IoU";
    for (const char* c : {"floor", "wall", "inclined_ramp", "flat_ramp"}) {
      s << " " << c << " " << m["iou"][c].get<double>();
    }
    s << "; " << m["segmentations"].get<size_t>() << " blocks, "
      << m["ms_per_segmentation"].get<double>() << " ms each\n";
  }
  if (r.contains("victims")) {
    const auto& v = r["victims"];
    s << "  victims: " << v["found"].get<int>() << " of " << v["true_count"].get<int>()
      << " found, " << v["false_victims"].get<int>() << " false; position error mean "
      << v["mean_error_m"].get<double>() << " m, max " << v["max_error_m"].get<double>()
      << " m; detector " << v["detector"]["ms_per_run"].get<double>() << " ms per frame\n";
  }
  if (r.contains("topology")) {
    const auto& t = r["topology"];
    s << "  topology: " << t["nodes"].get<size_t>() << " nodes (";
    bool first = true;
    for (const auto& [name, count] : t["nodes_by_class"].items()) {
      s << (first ? "" : ", ") << name << " " << count.get<int>();
      first = false;
    }
    s << "), " << t["edges"].get<size_t>() << " edges, " << t["edges_crossing_walls"].get<size_t>()
      << " crossing true walls\n";
  }
  if (r.contains("navigation")) {
    const auto& n = r["navigation"];
    s << "  navigation: " << (n["goal_reached"].get<bool>() ? "goal reached" : "goal NOT reached")
      << " (" << n["stop_reason"].get<std::string>() << "), " << n["path_nodes"].get<size_t>()
      << " nodes planned, " << n["path_length_m"].get<double>() << " m driven in "
      << n["time_s"].get<double>() << " s, path ratio " << n["path_ratio"].get<double>()
      << " (shortest true path " << n["shortest_true_path_m"].get<double>() << " m)\n";
  }
  s << "  victims in view of the camera (ground truth): " << r["victims_in_view"]["seen"].get<int>()
    << " of " << r["victims_in_view"]["total"].get<size_t>() << "\n";
  if (r.contains("timing")) {
    // The main thread's modules by time; those under 1 % of the wall time together.
    std::vector<std::pair<double, std::string>> modules;
    double rest_s = 0.0;
    for (const auto& [name, t] : r["timing"].items()) {
      if (t["thread"] != "main") continue;
      const double seconds = t["ms_total"].get<double>() / 1000.0;
      if (t["share_of_wall"].get<double>() >= 0.01) {
        modules.emplace_back(seconds, name);
      } else {
        rest_s += seconds;
      }
    }
    std::sort(modules.rbegin(), modules.rend());
    s << "  wall time by module:";
    s.precision(1);
    for (size_t i = 0; i < modules.size(); ++i) {
      s << (i ? ", " : " ") << modules[i].second << " " << modules[i].first << " s";
    }
    s << ", the rest " << rest_s << " s\n";
    s.precision(2);
  }
  s << "  " << r["frames"].get<std::int64_t>() << " camera frames, "
    << r["sim_time_s"].get<double>() << " s simulated in " << r["wall_time_s"].get<double>()
    << " s: " << r["real_time_factor"].get<double>() << "x real time\n";
  return s.str();
}

}  // namespace rescue
