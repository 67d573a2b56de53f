// The `rescue` program: headless missions, frame dumps, benchmarks and arena checks.

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "app/bench.hpp"
#include "app/det_commands.hpp"
#include "app/det_dataset_cmd.hpp"
#include "app/frame_dump.hpp"
#include "app/map_bench.hpp"
#include "app/mission.hpp"
#include "app/scenario.hpp"
#include "app/seg_commands.hpp"
#include "app/seg_dataset_cmd.hpp"
#include "app/topology_cmd.hpp"
#include "app/traversability_cmd.hpp"
#include "engine/interrupt.hpp"
#include "engine/log.hpp"
#include "engine/yaml_fields.hpp"
#include "mapping/occupancy_grid.hpp"
#include "world/arena_file.hpp"
#include "world/arena_gen.hpp"
#include "world/arena_model.hpp"

// jemalloc's settings (it is linked into this program): keep freed pages instead of returning
// them to the kernel, which libtorch's large short-lived tensors would otherwise pay for.
extern "C" {
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1";
}

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 1;
constexpr int kExitIncomplete = 3;
constexpr int kExitGoldenDiffers = 4;
// Stopped by SIGINT or SIGTERM: 128 + the signal, as a shell reports a process it killed.
int interrupted_exit() {
  return 128 + rescue::interrupt_signal();
}

// The topological map's settings, for `mission` and `topology` alike.
void add_graph_options(CLI::App& cmd, rescue::TopologyOptions& topology) {
  cmd.add_flag("--all-free-edges", topology.graph.keep_all_free_edges,
               "Plan over every collision-free edge instead of the spanning tree");
  cmd.add_option("--cover-radius", topology.graph.floor_cover_radius_m,
                 "Every reachable floor cell lies within this of a node (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_option("--detour-ratio", topology.graph.detour_ratio,
                 "Near nodes whose free-cell path is this many times shorter than the graph's "
                 "way get connectors along it (inf: none)")
      ->check(CLI::Range(1.0, std::numeric_limits<double>::infinity()))
      ->capture_default_str();
  cmd.add_option("--robot-radius", topology.traversability.robot_radius_m,
                 "Obstacles and drops are inflated by this (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

// The training settings both networks share (TrainOptions, DetectorTrainOptions).
template <typename Options>
void add_training_options(CLI::App& cmd, Options& o, const char* batch_help) {
  cmd.add_option("--epochs", o.epochs, "Epochs")->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--batch", o.batch, batch_help)->check(CLI::PositiveNumber)->capture_default_str();
  cmd.add_option("--lr", o.learning_rate, "Adam's learning rate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_option("--lr-drop-epoch", o.lr_drop_epoch,
                 "From this epoch on the learning rate is a tenth (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd.add_option("--seed", o.seed, "Seed")->capture_default_str();
  cmd.add_option("--threads", o.threads, "libtorch threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd.add_flag("--resume", o.resume, "Continue from OUT.ckpt");
}

// OpenBLAS picks its kernels for the CPU as it loads, before main, and the networks' float sums
// (segmentation, victims, and with them the golden hashes) then differ in the last bits
// between CPUs: an AVX-512 machine of this kind gave other victims' hashes than the golden
// file's, and the Haswell kernels gave the file's again. Unless the caller chose
// (OPENBLAS_CORETYPE set), the program pins OpenBLAS's Haswell kernels (AVX2 and FMA, which the
// CPU must have) and starts itself again (about 0.5 s: the libraries load twice); if that
// fails it goes on with the kernels it has.
void pin_blas_kernels(char** argv) {
  if (std::getenv("OPENBLAS_CORETYPE") != nullptr) return;
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return;
  if (setenv("OPENBLAS_CORETYPE", "Haswell", 1) != 0) return;
  execv("/proc/self/exe", argv);
  std::cerr << "rescue: could not restart with OPENBLAS_CORETYPE=Haswell (" << std::strerror(errno)
            << "); the networks' outputs may differ in the last bits from other CPUs'\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rescue;
  pin_blas_kernels(argv);
  CLI::App app{"rescue: a search-and-rescue robot simulator and autonomy stack (headless)"};
  app.require_subcommand(1);
  const std::filesystem::path assets = assets_dir();
  const std::string default_arena = (assets / "arenas" / "small_6x4.yaml").string();
  const std::string default_robot = (assets / "robots" / "p3at.yaml").string();

  MissionOptions mission;
  mission.arena_path = default_arena;
  mission.robot_path = default_robot;
  CLI::App* mission_cmd =
      app.add_subcommand("mission", "Drive the arena's route headless and write report.json");
  mission_cmd->add_option("--arena", mission.arena_path, "Arena file (rescue-arena/1 YAML)")
      ->capture_default_str();
  mission_cmd->add_option("--robot", mission.robot_path, "Robot file (rescue-robot/1 YAML)")
      ->capture_default_str();
  mission_cmd
      ->add_option("--out", mission.out_dir, "Output folder; the report goes to OUT/<arena>/")
      ->capture_default_str();
  mission_cmd->add_option("--seed", mission.seed, "Seed for sensor and odometry noise")
      ->capture_default_str();
  mission_cmd
      ->add_option("--max-time", mission.max_sim_time_s,
                   "Simulated seconds before giving up (0: from the route's length)")
      ->check(CLI::NonNegativeNumber);
  mission_cmd->add_flag("--explore", mission.explore,
                        "Explore frontiers instead of driving the arena's route (an arena "
                        "without a route always explores)");
  mission_cmd
      ->add_option("--explore-budget", mission.exploration.budget_s,
                   "Simulated seconds the exploration may take (0: 300 s + 2 s per m^2)")
      ->check(CLI::NonNegativeNumber);
  mission_cmd->add_flag("--fitted-ramp-slopes,!--no-fitted-ramp-slopes",
                        mission.topology.traversability.fitted_ramp_slopes,
                        "Ramps' slopes from a plane fitted to their cells (default; "
                        "TraversabilityParams)");
  mission_cmd->add_flag("--hit-heights,!--no-hit-heights",
                        mission.topology.traversability.hit_height_surfaces,
                        "Surfaces at the mean height of the points in their voxel, not the "
                        "voxel's centre (default: on; TraversabilityParams)");
  mission_cmd->add_flag("--level-ramps-are-floor,!--no-level-ramps-are-floor",
                        mission.topology.traversability.level_ramps_are_floor,
                        "Ramp cells on level ground at the floor's height are floor (default; "
                        "TraversabilityParams)");
  mission_cmd->add_flag("--look-at-start,!--no-look-at-start",
                        mission.exploration.frontiers.assumed_is_frontier,
                        "The ground round the start the camera has not seen is a frontier too "
                        "(default; FrontierParams)");
  mission_cmd->add_flag("--goals-by-view,!--no-goals-by-view",
                        mission.exploration.frontiers.goals_by_view,
                        "A frontier's goal is the one whose look sees the most of it per metre "
                        "of path, heights and the camera's view taken in (default; off: the "
                        "nearest goal; FrontierParams)");
  mission_cmd->add_flag("--narrow-to-finish", mission.exploration.narrow_to_finish,
                        "With no frontier left in reach, plan to one the body's margins reach "
                        "(ExplorationOptions)");
  mission_cmd
      ->add_option(
          "--frontier-path-power", mission.exploration.frontiers.path_cost_power,
          "A frontier's score is its gain over (path + 1 m) to this power (FrontierParams)")
      ->check(CLI::Range(1.0, 4.0))
      ->capture_default_str();
  mission_cmd
      ->add_option("--turn-cost", mission.exploration.frontiers.turn_cost_m_per_rad,
                   "A target's turns in place count as this much path per radian in its "
                   "frontier's score (m; 0: the path alone; FrontierParams)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--frontier-gain-cap", mission.exploration.frontiers.gain_cap_cells,
                   "A frontier's cells count in its gain up to this many (FrontierParams)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--class-fill-passes", mission.exploration.class_fill_passes,
                   "Exploring, occupied voxels with no class get their neighbours' this many "
                   "voxels deep before the explorer's map is made (ExplorationOptions)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  mission_cmd
      ->add_option("--final-class-fill-passes", mission.exploration.final_class_fill_passes,
                   "The class fill's passes from the explorer's first check for frontiers "
                   "before ending on (ExplorationOptions)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  mission_cmd
      ->add_option("--final-min-cluster", mission.exploration.final_min_cluster_cells,
                   "Frontier clusters of this many cells count from the explorer's first check "
                   "for frontiers before ending on (ExplorationOptions; 8 before it)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  mission_cmd
      ->add_option("--near-gain-cap", mission.exploration.frontiers.near_gain_cap_cells,
                   "A frontier whose path costs at most 4 m counts its cells up to this many "
                   "(0: off; FrontierParams)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--unknown-gain", mission.exploration.frontiers.unknown_gain,
                   "Each unknown cell a target's look would see adds this much to its "
                   "frontier's gain (0: the frontier's cells alone; FrontierParams)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--goal-ramp-clearance", mission.exploration.frontiers.goal_ramp_clearance_m,
                   "No exploration goal within this of an inclined ramp's rising cells (m, in "
                   "whole cells; 0: off the ramp only; FrontierParams)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--ramp-cost", mission.exploration.ramp_cost_factor,
                   "Exploration paths count a move onto an inclined ramp as this many times its "
                   "length (the time it takes there; 1: as the floor; ExplorationOptions)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  mission_cmd
      ->add_option("--path-clearance", mission.exploration.path_clearance_m,
                   "Exploration paths keep this far from obstacles and drops where they can "
                   "(m; 0: shortest paths; ExplorationOptions)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option(
          "--replan-every", mission.exploration.replan_every_s,
          "Simulated seconds between two map rebuilds while exploring (ExplorationOptions)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--pass-progress", mission.exploration.pass_progress_m2,
                   "Given-up frontiers are tried again at each end after which the map knows "
                   "this much more ground than at the last such pass (m^2; 0: once; "
                   "ExplorationOptions)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--look-faced", mission.exploration.look_faced_deg,
                   "At a goal, facing the frontier within this ends the turn (deg; "
                   "ExplorationOptions)")
      ->check(CLI::Range(0.5, 29.0))
      ->capture_default_str();
  mission_cmd
      ->add_option("--look-hold", mission.exploration.look_hold_s,
                   "Seconds the robot stands at a goal facing its frontier (ExplorationOptions)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--explore-turn-rate", mission.exploration.turn_rate_radps,
                   "Exploring, turn at up to this yaw rate command, the heading gain raised in "
                   "step (rad/s; default 1.2; 0: the robot file's controller; ExplorationOptions)")
      ->check(CLI::Range(0.0, 5.0))
      ->capture_default_str();
  mission_cmd
      ->add_option("--turn-in-place-above", mission.exploration.turn_in_place_above_deg,
                   "Exploring off inclined ramps, turn in place above this heading error (deg; "
                   "0: the robot file's controller; ExplorationOptions)")
      ->check(CLI::Range(0.0, 90.0))
      ->capture_default_str();
  mission_cmd->add_flag("--level-ramp-goals,!--no-level-ramp-goals",
                        mission.exploration.frontiers.level_ramp_goals,
                        "Goals on inclined-ramp cells that do not rise (a platform's top "
                        "labelled ramp; FrontierParams)");
  mission_cmd->add_flag("--uphill-goals,!--no-uphill-goals",
                        mission.exploration.frontiers.uphill_goals,
                        "Goals on a rising ramp that face straight up its slope, a look "
                        "there ending backing down off it (FrontierParams)");
  mission_cmd->add_flag("--tour,!--no-tour", mission.exploration.frontiers.tour,
                        "Take the frontiers in the order of the cheapest tour through them, "
                        "not the best scored first (FrontierParams)");
  mission_cmd->add_flag("--look-round", mission.exploration.look_round,
                        "Turn round where that sees more unknown ground than the best "
                        "frontier is worth (needs --unknown-gain above 0; ExplorationOptions)");
  mission_cmd->add_flag("--second-looks", mission.exploration.second_looks,
                        "Look again at a victim glimpsed too few times to report "
                        "(ExplorationOptions)");
  mission_cmd->add_flag("--locate-support", mission.victims.locate.follow_support,
                        "Victims placed without the surface they are seen over (LocateOptions)");
  mission_cmd->add_flag(
      "--plane-floor,!--box-floor", mission.plane_floor,
      "The floor as a plane in the physics (default); --box-floor: a box, on which a turn in "
      "place away from the arena's centre slides (SimulationOptions)");
  mission_cmd->add_flag("--steer-by-truth", mission.steer_by_ground_truth,
                        "Steer by the true pose instead of wheel odometry");
  bool no_depth_noise = false;
  double map_memory_mb = 1024.0;
  mission_cmd->add_flag("--no-depth-noise", no_depth_noise, "Exact depth (no sensor noise)");
  mission_cmd->add_flag("--map-by-truth", mission.map_by_ground_truth,
                        "Build the metric map from the true camera pose instead of odometry");
  mission_cmd->add_flag("--height-anchor,!--no-height-anchor", mission.height_anchor,
                        "Correct the odometry's height against the ground seen before "
                        "(default; HeightAnchor)");
  mission_cmd->add_flag("--anchor-level-only,!--no-anchor-level-only", mission.anchor.level_only,
                        "The height anchor on level cells only, laid while the robot stands "
                        "level and its height is trusted (default; HeightAnchorParams)");
  mission_cmd->add_flag("--wall-match,!--no-wall-match", mission.wall_match,
                        "Correct the odometry's x, y and heading against the walls seen before "
                        "(default; WallMatcher)");
  mission_cmd->add_option("--resolution", mission.map.resolution_m, "Metric map voxel size (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--free-range", mission.map.insert.free_range_m,
                   "Rays clear free space up to this range (m; 0: to the endpoint)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--surface-margin", mission.map.insert.surface_margin_m,
                   "Rays stop clearing this far short of their endpoint (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();

  mission_cmd
      ->add_option("--clear-radius", mission.map.insert.clear_radius_voxels,
                   "Rays clear voxels whose centre is within this many voxels of them")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--occupied-clear-radius", mission.map.insert.occupied_clear_radius_voxels,
                   "The same for voxels the map calls occupied")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--map-every", mission.map.every_n_frames,
                   "Insert every N-th camera frame into the metric map")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--points-every", mission.semantic.every_n_frames,
                   "Add every N-th camera frame's points to the semantic map")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mission_cmd
      ->add_option("--segment-every", mission.semantic.segment_every_s,
                   "Simulated seconds between two segmentation passes")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mission_cmd->add_flag("--segment-beside", mission.semantic.background,
                        "Run the DGCNN on a second thread beside the loop (same map; slower on "
                        "2 cores, for machines with more)");
  mission_cmd
      ->add_option("--segment-growth", mission.semantic.min_growth,
                   "A column is segmented again once its points grew by this share")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mission_cmd->add_flag("--video", mission.video,
                        "Also write mission.avi: the camera with detections beside the map");
  mission_cmd->add_flag("--window", mission.window,
                        "Show the camera and the growing map in a window, at real-time pace");
  bool no_pictures = false;
  mission_cmd->add_flag("--no-pictures", no_pictures, "Leave out the 3D pictures of the maps");
  bool no_semantic = false;
  mission_cmd->add_flag("--no-semantic", no_semantic, "Leave out the semantic map (DGCNN)");
  bool no_navigate = false;
  mission_cmd->add_flag("--no-navigate", no_navigate,
                        "Stop after the mapping drive (no topological map or navigation)");
  bool from_route_end = false;
  mission_cmd->add_flag("--nav-from-route-end", from_route_end,
                        "Drive to the goal from where the route ended (default: from the start)");
  mission_cmd->add_flag("--ramp-passages,!--no-ramp-passages", mission.navigation.ramp_passages,
                        "Navigating, drive a leg that would turn on (or cut across) an inclined "
                        "ramp's slope as the map's path up or down it, to the first node past "
                        "the ramp (default: on; NavigationOptions)");
  add_graph_options(*mission_cmd, mission.topology);
  mission_cmd->add_option("--seg-model", mission.semantic.model,
                          "Segmentation weights (default: assets/models/dgcnn_slim.pt)");
  bool no_victims = false;
  mission_cmd->add_flag("--no-victims", no_victims, "Leave out the victim search (detector)");
  mission_cmd->add_option("--det-model", mission.victims.model,
                          "Victim detector weights (default: assets/models/victim_detector.pt)");
  mission_cmd
      ->add_option("--det-threshold", mission.victims.min_score,
                   "Detections kept (default: the weights' operating threshold)")
      ->check(CLI::Range(0.0, 1.0));
  mission_cmd
      ->add_option("--det-every", mission.victims.every_n_frames,
                   "Run the detector on every N-th camera frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  int torch_threads = mission.victims.threads;
  mission_cmd
      ->add_option("--torch-threads", torch_threads,
                   "libtorch threads for the networks (DGCNN and the detector)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();

  FrameDumpOptions frames;
  frames.arena_path = default_arena;
  frames.robot_path = default_robot;
  CLI::App* frames_cmd = app.add_subcommand(
      "frames", "Drive the route and write camera frames (colour, depth, labels) as PNG");
  frames_cmd->add_option("--arena", frames.arena_path, "Arena file")->capture_default_str();
  frames_cmd->add_option("--robot", frames.robot_path, "Robot file")->capture_default_str();
  frames_cmd->add_option("--out", frames.out_dir, "Output folder")->capture_default_str();
  frames_cmd->add_option("--every", frames.every, "Keep every N-th camera frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  frames_cmd->add_option("--max-frames", frames.max_frames, "Stop after writing N frames (0: all)")
      ->check(CLI::NonNegativeNumber);
  frames_cmd->add_option("--seed", frames.seed, "Seed for sensor noise")->capture_default_str();
  frames_cmd->add_flag("--ply", frames.write_ply, "Also write a labelled point cloud per frame");

  BenchOptions bench;
  bench.arena_path = default_arena;
  bench.robot_path = default_robot;
  CLI::App* bench_cmd =
      app.add_subcommand("bench", "Measure render frames/s, physics steps/s, mission speed");
  bench_cmd->add_option("--arena", bench.arena_path, "Arena file")->capture_default_str();
  bench_cmd->add_option("--robot", bench.robot_path, "Robot file")->capture_default_str();
  bench_cmd->add_option("--frames", bench.render_frames, "Frames per render mode")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bench_cmd->add_option("--mission-seconds", bench.mission_sim_s, "Simulated seconds of mission")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bool bench_skip_full = false;
  bench_cmd->add_flag("--skip-full-mission", bench_skip_full,
                      "Leave out the full mission (every module on) and its per-module split");

  MapBenchOptions map_bench;
  map_bench.arena_path = default_arena;
  map_bench.robot_path = default_robot;
  CLI::App* map_bench_cmd = app.add_subcommand(
      "bench-map", "Occupancy grid against OctoMap on identical recorded depth frames");
  map_bench_cmd->add_option("--arena", map_bench.arena_path, "Arena file")->capture_default_str();
  map_bench_cmd->add_option("--robot", map_bench.robot_path, "Robot file")->capture_default_str();
  map_bench_cmd->add_option("--frames", map_bench.frames, "Frames to record")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  map_bench_cmd->add_option("--every", map_bench.every, "Record every N-th camera frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bool skip_octomap_default = false;
  map_bench_cmd->add_flag("--skip-octomap-default", skip_octomap_default,
                          "Leave out OctoMap's slow default mode");

  ArenaGenOptions gen;
  std::string gen_size = "7.2x6";
  std::filesystem::path gen_out;
  CLI::App* gen_cmd = app.add_subcommand(
      "arena-gen", "Write a random NIST-style arena (the same seed gives the same file)");
  gen_cmd->add_option("--seed", gen.seed, "Seed")->capture_default_str();
  gen_cmd->add_option("--size", gen_size, "Size WxH in metres (rounded down to 1.2 m cells)")
      ->capture_default_str();
  gen_cmd->add_option("--out", gen_out, "Arena file to write")->required();

  DatasetOptions dataset;
  dataset.robot_path = assets_dir() / "robots" / "p3at.yaml";
  CLI::App* dataset_cmd = app.add_subcommand(
      "dataset", "Drive arenas and write labelled point-cloud blocks for the segmentation network");
  dataset_cmd->add_option("--arenas", dataset.arenas, "Arena files")->required()->expected(1, -1);
  dataset_cmd->add_option("--robot", dataset.robot_path, "Robot file")->capture_default_str();
  dataset_cmd->add_option("--out", dataset.out_dir, "Output folder")->required();
  dataset_cmd->add_option("--seed", dataset.seed, "Seed (noise, resampling)")
      ->capture_default_str();
  dataset_cmd->add_option("--every", dataset.every_n_frames, "Sample every N-th camera frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bool victims_dataset = false;
  VictimDatasetOptions victim_data;
  dataset_cmd->add_flag("--victims", victims_dataset,
                        "Write colour images with victims' boxes (the detector's data) instead");
  dataset_cmd->add_option("--views", victim_data.views.views, "--victims: images per arena")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  dataset_cmd
      ->add_option("--points-per-block", dataset.blocks.points_per_block,
                   "Points per 1 m x 1 m block")
      ->check(CLI::Range(16, 65536))
      ->capture_default_str();

  TrainOptions train;
  std::string train_config = "slim";
  std::filesystem::path train_data;
  CLI::App* train_cmd = app.add_subcommand(
      "train-seg", "Train the DGCNN segmentation network on block files (rescue dataset)");
  train_cmd
      ->add_option("--data", train_data, "Data folder with train/blocks.bin and val/blocks.bin")
      ->required();
  train_cmd->add_option("--out", train.out, "Weights file to write (its manifest: FILE.json)")
      ->required();
  train_cmd->add_option("--config", train_config, "slim (the mission's) or published")
      ->check(CLI::IsMember({"slim", "published"}))
      ->capture_default_str();
  add_training_options(*train_cmd, train, "Blocks per step");

  EvalSegOptions eval_seg;
  CLI::App* eval_cmd = app.add_subcommand(
      "eval-seg", "Score the segmentation network and the geometric baseline on block files");
  eval_cmd->add_option("--model", eval_seg.model, "Weights file (omit: the baseline only)");
  eval_cmd->add_option("--data", eval_seg.data, "Block files")->required()->expected(1, -1);
  eval_cmd->add_option("--threads", eval_seg.threads, "libtorch threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  int bench_seg_repeats = 3;
  CLI::App* bench_seg_cmd =
      app.add_subcommand("bench-seg", "Milliseconds per block of the published and the slim DGCNN");
  bench_seg_cmd->add_option("--repeats", bench_seg_repeats, "Runs per figure (best kept)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  TrainDetCommand train_det;
  CLI::App* train_det_cmd = app.add_subcommand(
      "train-det", "Train the victim detector on images of rescue dataset --victims");
  train_det_cmd->add_option("--data", train_det.data, "Data folder with train/ and val/")
      ->required()
      ->check(CLI::ExistingDirectory);
  train_det_cmd
      ->add_option("--out", train_det.train.out, "Weights file to write (its manifest: FILE.json)")
      ->required();
  add_training_options(*train_det_cmd, train_det.train, "Images per step");

  EvalDetOptions eval_det;
  bool eval_det_no_hog = false;
  CLI::App* eval_det_cmd = app.add_subcommand(
      "eval-det", "Score the victim detector and OpenCV's HOG person detector on data sets");
  eval_det_cmd->add_option("--model", eval_det.model, "Weights file (omit: HOG only)");
  eval_det_cmd->add_option("--data", eval_det.data, "Data set folders (rescue dataset --victims)")
      ->required()
      ->expected(1, -1);
  eval_det_cmd->add_flag("--no-hog", eval_det_no_hog, "Leave out the HOG baseline");
  eval_det_cmd->add_option("--threads", eval_det.threads, "libtorch threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  std::filesystem::path bench_det_model;
  int bench_det_frames = 100;
  CLI::App* bench_det_cmd =
      app.add_subcommand("bench-det", "Milliseconds per camera frame of the victim detector");
  bench_det_cmd->add_option("--model", bench_det_model,
                            "Weights file (omit: the default network, random weights)");
  bench_det_cmd->add_option("--frames", bench_det_frames, "Frames timed per thread count")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  std::filesystem::path check_path;
  CLI::App* check_cmd = app.add_subcommand("check", "Validate an arena file and summarise it");
  check_cmd->add_option("arena", check_path, "Arena file")->required();

  std::filesystem::path grid_info_path;
  CLI::App* grid_info_cmd =
      app.add_subcommand("grid-info", "Load a grid file (metric_map.grid) and summarise it");
  grid_info_cmd->add_option("grid", grid_info_path, "Grid file (rescue-grid)")->required();

  std::vector<std::filesystem::path> scenario_paths;
  std::filesystem::path scenario_out = "out/scenarios";
  bool scenario_check_only = false;
  CLI::App* scenario_cmd = app.add_subcommand(
      "scenario", "Run scenario files (arena, overrides, expectations) and check the reports");
  scenario_cmd->add_option("files", scenario_paths, "Scenario files (rescue-scenario/1)")
      ->required();
  scenario_cmd->add_option("--out", scenario_out, "Output folder (one sub-folder per scenario)")
      ->capture_default_str();
  scenario_cmd->add_flag("--check", scenario_check_only, "Only load and check the files");
  std::filesystem::path golden_path;
  bool golden_update = false;
  double scenario_max_sim_s = 0.0;
  scenario_cmd->add_option(
      "--golden", golden_path,
      "Compare each run's determinism hashes with this file (rescue-golden/1)");
  scenario_cmd->add_flag("--update-golden", golden_update,
                         "Write each run's hashes into the --golden file instead of comparing");
  scenario_cmd
      ->add_option("--max-sim-time", scenario_max_sim_s,
                   "Stop every scenario after this many simulated seconds")
      ->check(CLI::PositiveNumber);
  bool golden_only = false;
  scenario_cmd->add_flag("--hashes-only", golden_only,
                         "Exit status by the --golden comparison alone (for capped runs, whose "
                         "expectations do not apply)");

  TopologyCommandOptions topo_cmd_options;
  std::vector<double> topo_goal;
  CLI::App* topo_cmd = app.add_subcommand(
      "topology", "Rebuild the topological map from a finished mission's maps and plan over it");
  topo_cmd->add_option("from", topo_cmd_options.from, "A mission's output folder (OUT/<arena>)")
      ->required()
      ->check(CLI::ExistingDirectory);
  topo_cmd->add_option("--out", topo_cmd_options.out, "Exports folder (default: FROM/rebuilt)");
  topo_cmd->add_option("--goal", topo_goal, "Goal x y (m; default: the mission's goal)")
      ->expected(2);
  add_graph_options(*topo_cmd, topo_cmd_options.topology);

  TraversabilityCommandOptions trav_options;
  std::vector<double> trav_region, trav_from;
  CLI::App* trav_cmd = app.add_subcommand(
      "traversability",
      "Print the explorer's traversability map cell by cell from a finished mission's maps");
  trav_cmd->add_option("from", trav_options.from, "A mission's output folder (OUT/<arena>)")
      ->required()
      ->check(CLI::ExistingDirectory);
  trav_cmd->add_option("--region", trav_region, "x0 x1 y0 y1 (m; default: the whole map)")
      ->expected(4);
  trav_cmd->add_option("--at", trav_from, "Reachability from x y (m; default: the track's end)")
      ->expected(2);
  // Each rule not given here is the run's own (its report's options).
  CLI::Option* trav_fitted = trav_cmd->add_flag(
      "--fitted-ramp-slopes,!--no-fitted-ramp-slopes", trav_options.params.fitted_ramp_slopes,
      "Ramps' slopes from a plane fitted to their cells (default: as the run had it; "
      "TraversabilityParams)");
  CLI::Option* trav_hit_heights = trav_cmd->add_flag(
      "--hit-heights,!--no-hit-heights", trav_options.params.hit_height_surfaces,
      "Surfaces at the mean height of the points in their voxel (default: as the run had it; "
      "TraversabilityParams)");
  CLI::Option* trav_level = trav_cmd->add_flag(
      "--level-ramps-are-floor,!--no-level-ramps-are-floor",
      trav_options.params.level_ramps_are_floor,
      "Ramp cells on level ground at the floor's height are floor (default: as the run had it; "
      "TraversabilityParams)");
  CLI::Option* trav_radius =
      trav_cmd
          ->add_option("--robot-radius", trav_options.params.robot_radius_m,
                       "Obstacles and drops are inflated by this (m; default: as the run had it)")
          ->check(CLI::PositiveNumber);
  trav_cmd->add_flag("--heights", trav_options.heights,
                     "Every walkable cell's surface height, free or blocked, reached or not");
  trav_cmd
      ->add_flag("--drops", trav_options.drops,
                 "With --heights: 'v' on the cells beside a drop (their margins block)")
      ->needs("--heights");
  trav_cmd->add_flag("--frontiers", trav_options.frontiers,
                     "List the frontier clusters in the region: the goal the explorer would "
                     "take for each from the reachability's point, or why none");
  bool trav_level_goals = false;
  CLI::Option* trav_level_goals_flag =
      trav_cmd->add_flag("--level-ramp-goals,!--no-level-ramp-goals", trav_level_goals,
                         "With --frontiers: goals on ramp cells that do not rise (default: as "
                         "the run had it; FrontierParams)");
  bool trav_uphill_goals = false;
  CLI::Option* trav_uphill_goals_flag =
      trav_cmd->add_flag("--uphill-goals,!--no-uphill-goals", trav_uphill_goals,
                         "With --frontiers: goals on a rising ramp facing up it (default: as "
                         "the run had it; FrontierParams)");
  bool trav_no_victims = false;
  trav_cmd->add_flag("--no-victims", trav_no_victims,
                     "Leave the found victims out (the explorer marks them as obstacles)");

  CLI11_PARSE(app, argc, argv);

  try {
    if (*mission_cmd) {
      mission.depth_noise = !no_depth_noise;
      mission.semantic_map = !no_semantic;
      mission.pictures = !no_pictures;
      mission.navigate = !no_navigate;
      mission.victim_search = !no_victims;
      mission.semantic.threads = mission.victims.threads = torch_threads;
      mission.navigate_from_start = !from_route_end;
      mission.map.memory_budget_bytes = static_cast<size_t>(map_memory_mb * 1024.0 * 1024.0);
      install_interrupt_handlers();
      const MissionResult result = run_mission(mission);
      std::cout << mission_summary(result.report);
      if (!result.report_path.empty())
        std::cout << "  report: " << result.report_path.string() << "\n";
      if (result.interrupted) return interrupted_exit();
      const bool complete = result.mapping_complete && (!result.navigated || result.goal_reached);
      return complete ? 0 : kExitIncomplete;
    }
    if (*frames_cmd) {
      install_interrupt_handlers();
      const int written = dump_frames(frames);
      std::cout << "wrote " << written << " frames to " << frames.out_dir.string() << "\n";
      if (interrupt_requested()) return interrupted_exit();
      return 0;
    }
    if (*bench_cmd) {
      bench.full_mission = !bench_skip_full;
      run_bench(bench);
      return 0;
    }
    if (*map_bench_cmd) {
      map_bench.octomap_default = !skip_octomap_default;
      run_map_bench(map_bench);
      return 0;
    }
    if (*gen_cmd) {
      const auto x = gen_size.find('x');
      char* end = nullptr;
      const double w = std::strtod(gen_size.c_str(), &end);
      const bool w_ok = x != std::string::npos && end == gen_size.c_str() + x;
      const double h = w_ok ? std::strtod(gen_size.c_str() + x + 1, &end) : 0.0;
      if (!w_ok || *end != '\0' || !(w >= 3.6 && w <= 200 && h >= 3.6 && h <= 200)) {
        log_error("arena-gen: --size: expected WxH in metres, each 3.6 to 200 (got \"" + gen_size +
                  "\")");
        return kExitBadInput;
      }
      gen.width_m = w, gen.height_m = h;
      const Arena arena = generate_arena(gen);
      // Checked as any arena file is before it is written.
      parse_arena(arena_to_yaml(arena), gen_out.string());
      save_arena_file(gen_out, arena);
      const ArenaModel model = compile_arena(arena);
      std::cout << gen_out.string() << ": arena " << arena.name << ", " << arena.size_m.x() << " x "
                << arena.size_m.y() << " m, " << arena.elements.size() << " elements, "
                << model.victims.size() << " victims, route of " << arena.route_m.size()
                << " waypoints\n";
      return 0;
    }
    if (*dataset_cmd && victims_dataset) {
      victim_data.arenas = dataset.arenas;
      victim_data.robot_path = dataset.robot_path;
      victim_data.out_dir = dataset.out_dir;
      victim_data.views.seed = dataset.seed;
      const VictimDatasetSummary summary = write_victim_dataset(victim_data);
      std::cout << "wrote " << summary.images << " images from " << summary.arenas << " arenas ("
                << summary.images_with_victims << " with victims, " << summary.boxes
                << " victim boxes, " << summary.ignored << " too little visible) to "
                << dataset.out_dir.string() << "\n";
      return 0;
    }
    if (*dataset_cmd) {
      const DatasetSummary summary = write_dataset(dataset);
      std::cout << "wrote " << summary.blocks << " blocks of " << dataset.blocks.points_per_block
                << " points from " << summary.arenas << " arenas (" << summary.frames << " frames, "
                << summary.points << " points) to " << dataset.out_dir.string() << "\n";
      for (int c = 0; c <= kSegClassCount; ++c) {
        std::cout << "  " << seg_class_name(c) << ": " << summary.points_per_class[c] << " points";
        if (c < kSegClassCount) std::cout << ", in " << summary.blocks_with_class[c] << " blocks";
        std::cout << "\n";
      }
      return 0;
    }
    if (*train_cmd) {
      train.config = train_config == "slim" ? dgcnn_slim() : dgcnn_published();
      train.train_path = train_data / "train" / "blocks.bin";
      train.val_path = train_data / "val" / "blocks.bin";
      run_train_seg(train);
      return 0;
    }
    if (*eval_cmd) {
      run_eval_seg(eval_seg);
      return 0;
    }
    if (*bench_seg_cmd) {
      run_bench_seg(bench_seg_repeats);
      return 0;
    }
    if (*train_det_cmd) {
      run_train_det(std::move(train_det));
      return 0;
    }
    if (*eval_det_cmd) {
      eval_det.hog = !eval_det_no_hog;
      run_eval_det(eval_det);
      return 0;
    }
    if (*bench_det_cmd) {
      run_bench_det(bench_det_model, bench_det_frames);
      return 0;
    }
    if (*trav_cmd) {
      if (trav_region.size() == 4)
        trav_options.region_m = {trav_region[0], trav_region[1], trav_region[2], trav_region[3]};
      if (trav_from.size() == 2) trav_options.from_m = Eigen::Vector2d(trav_from[0], trav_from[1]);
      trav_options.with_victims = !trav_no_victims;
      trav_options.fitted_ramp_slopes_given = trav_fitted->count() > 0;
      trav_options.level_ramps_given = trav_level->count() > 0;
      trav_options.hit_heights_given = trav_hit_heights->count() > 0;
      trav_options.robot_radius_given = trav_radius->count() > 0;
      if (trav_level_goals_flag->count() > 0) trav_options.level_ramp_goals = trav_level_goals;
      if (trav_uphill_goals_flag->count() > 0) trav_options.uphill_goals = trav_uphill_goals;
      return run_traversability_command(trav_options);
    }
    if (*topo_cmd) {
      if (topo_goal.size() == 2)
        topo_cmd_options.goal_m = Eigen::Vector2d(topo_goal[0], topo_goal[1]);
      return run_topology_command(topo_cmd_options);
    }
    if (*scenario_cmd) {
      // Every file is checked before anything runs: a typo costs no mission.
      std::vector<Scenario> scenarios;
      for (const auto& path : scenario_paths) {
        scenarios.push_back(load_scenario(path));
        if (scenario_max_sim_s > 0) scenarios.back().mission.max_sim_time_s = scenario_max_sim_s;
      }
      if ((golden_update || golden_only) && golden_path.empty()) {
        throw ConfigError(std::string(golden_update ? "--update-golden" : "--hashes-only") +
                          ": expected --golden FILE");
      }
      nlohmann::json golden;
      if (!golden_path.empty()) golden = load_golden(golden_path, golden_update);
      if (scenario_check_only) {
        for (const Scenario& sc : scenarios) {
          std::cout << sc.file.string() << ": scenario " << sc.name << ", "
                    << sc.expectations.size() << " expectations: valid\n";
        }
        return 0;
      }
      install_interrupt_handlers();
      int met = 0, golden_differs = 0;
      bool problem = false;
      for (const Scenario& sc : scenarios) {
        const ScenarioResult result = run_scenario(sc, scenario_out);
        std::cout << mission_summary(result.mission.report) << scenario_summary(sc, result);
        if (!result.mission.report_path.empty())
          std::cout << "  report: " << result.mission.report_path.string() << "\n";
        if (result.mission.interrupted) return interrupted_exit();
        met += result.all_met() ? 1 : 0;
        problem = problem || result.any_problem();
        if (golden_path.empty()) continue;
        const std::string key = golden_key(sc);
        const nlohmann::json& hashes = result.mission.report["determinism"];
        if (golden_update) {
          update_golden(golden_path, golden, key, hashes);
          std::cout << "  golden: " << key << " written to " << golden_path.string() << "\n";
          continue;
        }
        const std::vector<std::string> differences = golden_differences(golden, key, hashes);
        std::cout << "  golden " << key << ": " << (differences.empty() ? "same hashes" : "DIFFERS")
                  << "\n";
        for (const std::string& d : differences) std::cout << "    " << d << "\n";
        golden_differs += differences.empty() ? 0 : 1;
      }
      std::cout << met << " of " << scenarios.size() << " scenarios met their expectations\n";
      if (golden_differs > 0) return kExitGoldenDiffers;
      if (golden_only) return 0;
      if (problem) return kExitBadInput;  // an expectation named a field the report lacks
      return met == int(scenarios.size()) ? 0 : kExitIncomplete;
    }
    if (*grid_info_cmd) {
      const OccupancyGrid grid = OccupancyGrid::load(grid_info_path);
      const GridSpec& spec = grid.spec();
      const VoxelCounts c = grid.counts();
      std::cout << grid_info_path.string() << ": " << spec.dims.x() << " x " << spec.dims.y()
                << " x " << spec.dims.z() << " voxels of " << spec.resolution_m << " m from ("
                << spec.origin_m.x() << ", " << spec.origin_m.y() << ", " << spec.origin_m.z()
                << "), " << grid.frames_inserted() << " frames: " << c.occupied << " occupied, "
                << c.free << " free, " << c.unknown << " unknown\n";
      return 0;
    }
    if (*check_cmd) {
      const Arena arena = load_arena_file(check_path);
      const ArenaModel model = compile_arena(arena);
      std::cout << check_path.string() << ": arena " << arena.name << ", " << arena.size_m.x()
                << " x " << arena.size_m.y() << " m, " << arena.elements.size() << " elements, "
                << model.victims.size() << " victims, route of " << arena.route_m.size()
                << " waypoints: valid\n";
      return 0;
    }
  } catch (const ConfigError& e) {
    log_error(e.what());
    return kExitBadInput;
  } catch (const ModelError& e) {  // a missing, damaged or mismatched weights file
    log_error(e.what());
    return kExitBadInput;
  } catch (const GridError& e) {  // a map that does not fit its memory budget, a bad grid file
    log_error(e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    log_error(e.what());
    return kExitFailed;
  }
  return 0;
}
