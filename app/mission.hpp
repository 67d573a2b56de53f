#pragma once
// The headless mission: drive the arena's route with the camera on, then report.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/explorer.hpp"
#include "app/metric_mapper.hpp"
#include "app/navigator.hpp"
#include "app/semantic_mapper.hpp"
#include "app/simulation.hpp"
#include "app/topology_mapper.hpp"
#include "app/victim_mapper.hpp"
#include "mapping/height_anchor.hpp"
#include "mapping/wall_match.hpp"

namespace rescue {

struct MissionOptions {
  std::filesystem::path arena_path;
  std::filesystem::path robot_path;
  // Set (by a scenario): used instead of loading the files; the paths are still reported.
  std::optional<Arena> arena;
  std::optional<RobotParams> robot;
  std::filesystem::path out_dir = "out";  // the report goes to out_dir/<arena name>/
  std::uint64_t seed = 1;
  FaultOptions faults;          // injected faults (scenario `faults`)
  double max_sim_time_s = 0.0;  // 0: the route's own time budget
  bool steer_by_ground_truth = false;
  // SimulationOptions::plane_floor. On by default since session 24, with the localization and
  // the level-ramp and look-at-start rules: the small arena's exploration met both targets in
  // 10 of 12 seeds with them, 8 of 12 without (README "Exploration"). The dataset commands keep
  // the box, so that the shipped networks' data reproduce.
  bool plane_floor = true;
  // Explore instead of driving the arena's route (an arena without a route always explores):
  // frontiers on the maps as they grow (app/explorer.hpp). Needs the semantic map.
  bool explore = false;
  ExplorationOptions exploration;
  bool write_files = true;
  bool metric_map = true;            // build, score and export the occupancy grid
  bool map_by_ground_truth = false;  // map from the true camera pose instead of odometry
  // Localization while mapping, on the frames inserted into the metric map: the odometry's
  // x, y and heading corrected against the walls seen before (WallMatcher), its height against
  // the ground seen before while the robot stands level (HeightAnchor). Both on by default since
  // session 24 (`--no-wall-match`, `--no-height-anchor`: off); measured with the options above
  // in README "Exploration".
  bool wall_match = true;
  WallMatchParams walls;
  double wall_match_gain = 0.5;  // share of the matched correction applied per frame
  bool height_anchor = true;
  HeightAnchorParams anchor;
  double anchor_gain = 0.2;       // share of the measured offset corrected per frame
  double anchor_level_deg = 2.0;  // level: pitch and roll within this
  bool depth_noise = true;        // false: exact depth (overrides the robot file)
  MetricMapOptions map;
  // The semantic map (needs the metric map): the DGCNN's labels fused into occupied voxels.
  bool semantic_map = true;
  SemanticMapOptions semantic;  // semantic.model empty: the shipped assets/models/dgcnn_slim.pt
  // After the mapping drive (needs the semantic map): the topological map, Dijkstra and the
  // autonomous drive to the arena's goal.
  bool navigate = true;
  // The robot is put back at the arena's start for the drive to the goal (the mapping route
  // may end near the goal); false: it sets off from where the route ended.
  bool navigate_from_start = true;
  TopologyOptions topology;
  NavigationOptions navigation;
  // The victim search during the mapping drive: detector, localisation, merge, score.
  // Off-screen pictures of the maps in out_dir/<arena>/pictures/ (README "Pictures").
  bool pictures = true;
  // out_dir/<arena>/mission.avi: the camera with detections beside the map, one frame per
  // detector frame of the whole mission, played at video_fps (15: three times real time).
  bool video = false;
  double video_fps = 15.0;
  // The same view in a GLFW window at real-time pace (the simulation is unchanged).
  bool window = false;
  bool victim_search = true;
  VictimMapOptions victims;  // victims.model empty: the shipped assets/models/victim_detector.pt
};

struct MissionResult {
  nlohmann::json report;
  StopReason stop_reason = StopReason::running;  // of the mapping drive
  // The mapping drive did its job: the route driven to its end, or the exploration out of
  // frontiers (not out of time, not enclosed or stuck).
  bool mapping_complete = false;
  bool navigated = false;  // the navigation phase ran
  bool goal_reached = false;
  // SIGINT or SIGTERM stopped it (install_interrupt_handlers): what was finished is written,
  // the pictures are not, and the report says `interrupted`.
  bool interrupted = false;
  std::filesystem::path report_path;  // empty if nothing was written
};

// Loads the arena and robot (ConfigError on bad input, before anything is written), runs the
// mission and writes report.json atomically.
MissionResult run_mission(const MissionOptions& options);

// The report's `timing` section: per module {calls, ms_total, ms_per_call, share_of_wall},
// and `other` for the wall time no module accounts for.
nlohmann::json timing_report(const ModuleTiming& timing, double wall_s);

// A short human-readable summary of a mission report.
std::string mission_summary(const nlohmann::json& report);

// The top-level fields a mission's report may hold (README, "report.json"); scenario
// expectations must name one of them.
const std::vector<std::string>& report_fields();

// The shipped assets folder: $RESCUE_ASSETS if set, else the source tree's assets/.
std::filesystem::path assets_dir();

}  // namespace rescue
