#include "app/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "engine/atomic_file.hpp"
#include "engine/yaml_fields.hpp"
#include "world/arena_file.hpp"
#include "world/arena_gen.hpp"

namespace rescue {

namespace {

constexpr const char* kFormat = "rescue-scenario/1";

std::filesystem::path beside(const std::filesystem::path& file, const std::string& relative) {
  const std::filesystem::path p(relative);
  return p.is_absolute() ? p : file.parent_path() / p;
}

// A module's rate in Hz as a stride over the camera's frames; the rate must divide the
// camera's.
int frames_between(FieldReader& rates, const std::string& key, int camera_hz, int fallback) {
  if (!rates.has(key)) return fallback;
  const double hz = rates.positive(key);
  const double every = double(camera_hz) / hz;
  if (std::abs(every - std::round(every)) > 1e-9 || every < 1.0) {
    std::ostringstream expected;
    expected << "expected a rate that divides the camera's " << camera_hz << " Hz (" << camera_hz
             << ", " << camera_hz / 2.0 << ", " << camera_hz / 3.0 << ", ... Hz), got " << hz;
    rates.fail(key, expected.str());
  }
  return int(std::lround(every));
}

// The error text for a point off the arena's floor, or empty if it is on it.
std::string off_floor(const Arena& arena, const Eigen::Vector2d& p_m) {
  if (p_m.x() >= 0 && p_m.y() >= 0 && p_m.x() <= arena.size_m.x() && p_m.y() <= arena.size_m.y()) {
    return "";
  }
  std::ostringstream expected;
  expected << "expected a point on the arena's floor ([0, " << arena.size_m.x() << "] x [0, "
           << arena.size_m.y() << "] m), got [" << p_m.x() << ", " << p_m.y() << "]";
  return expected.str();
}

Expectation parse_expectation(const YAML::Node& node, const std::string& source,
                              const std::string& field) {
  if (!node.IsScalar()) {
    throw ConfigError(
        config_error_text(source, node, field, "expected a text such as 'victims.found >= 3'"));
  }
  static const std::regex form(R"(^\s*([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z0-9_]+)*)\s*)"
                               R"((==|!=|>=|<=|>|<)\s*(\S.*?)\s*$)");
  std::smatch m;
  const std::string text = node.Scalar();
  if (!std::regex_match(text, m, form)) {
    throw ConfigError(config_error_text(
        source, node, field,
        "expected '<report field> <op> <value>' with op one of == != >= <= > < (for example "
        "'victims.found >= 3'), got '" +
            text + "'"));
  }
  Expectation e;
  e.text = text;
  e.field = m[1];
  e.op = m[2];
  const std::string value = m[3];
  if (value == "true" || value == "false") {
    e.value = value == "true";
  } else {
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (end && *end == '\0' && std::isfinite(number)) {
      e.value = number;
    } else {
      std::string s = value;
      if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
        s = s.substr(1, s.size() - 2);
      }
      e.value = s;
    }
  }
  if (!e.value.is_number() && e.op != "==" && e.op != "!=") {
    throw ConfigError(config_error_text(source, node, field,
                                        "'" + e.op + "' compares numbers; got the value '" + value +
                                            "' (true, false and texts take == or !=)"));
  }
  const std::string section = e.field.substr(0, e.field.find('.'));
  const std::vector<std::string>& known = report_fields();
  if (std::find(known.begin(), known.end(), section) == known.end()) {
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw ConfigError(config_error_text(
        source, node, field, "'" + section + "' is not a field of the report (" + list + ")"));
  }
  e.where = config_error_text(source, node, "", "");
  e.where = e.where.substr(0, e.where.size() - 2);  // "file:line"
  return e;
}

// The report's value at a dotted path (array elements by number), or null.
const nlohmann::json* find_field(const nlohmann::json& report, const std::string& path,
                                 std::string& missing_at) {
  const nlohmann::json* at = &report;
  std::string walked;
  std::istringstream parts(path);
  std::string part;
  while (std::getline(parts, part, '.')) {
    const std::string here = walked.empty() ? part : walked + "." + part;
    if (at->is_object() && at->contains(part)) {
      at = &(*at)[part];
    } else if (at->is_array() && !part.empty() &&
               std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
               std::stoul(part) < at->size()) {
      at = &(*at)[std::stoul(part)];
    } else {
      missing_at = walked.empty() ? "the report" : walked;
      if (at->is_object()) {
        std::string keys;
        for (const auto& [k, v] : at->items()) keys += (keys.empty() ? "" : ", ") + k;
        missing_at += " (which has: " + keys + ")";
      } else if (at->is_array()) {
        missing_at += " (a list of " + std::to_string(at->size()) + ")";
      }
      return nullptr;
    }
    walked = here;
  }
  return at;
}

// A report value for the terminal: numbers to 4 significant digits.
std::string shown_value(const nlohmann::json& value) {
  if (!value.is_number_float()) return value.dump();
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value.get<double>());
  return text;
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& path) {
  const std::string source = path.string();
  FieldReader top(load_yaml_file(path), source, "");
  if (top.string("format") != kFormat) {
    top.fail("format", std::string("expected '") + kFormat + "'");
  }
  Scenario s;
  s.file = path;
  s.name = top.string_or("name", path.stem().string());
  s.description = top.string_or("description", "");
  MissionOptions& m = s.mission;

  // The arena: a file, or one generated by seed.
  Arena arena;
  if (top.has("arena") == top.has("generated_arena")) {
    top.fail("", "expected exactly one of 'arena' (a file) and 'generated_arena' ({seed, size})");
  }
  if (top.has("arena")) {
    m.arena_path = beside(path, top.string("arena"));
    arena = load_arena_file(m.arena_path);
  } else {
    FieldReader gen = top.map("generated_arena");
    ArenaGenOptions g;
    const int seed = gen.integer("seed");
    if (seed < 0) gen.fail("seed", "expected a whole number >= 0");
    g.seed = std::uint64_t(seed);
    const Eigen::Vector2d size = gen.has("size") ? gen.vec2("size") : Eigen::Vector2d(7.2, 6.0);
    if (!(size.x() >= 3 * kArenaCell && size.y() >= 3 * kArenaCell &&
          size.x() <= kArenaGenMaxSide && size.y() <= kArenaGenMaxSide)) {
      gen.fail("size", "expected 3.6 to 200 m a side (at least three 1.2 m cells)");
    }
    g.width_m = size.x();
    g.height_m = size.y();
    gen.finish();
    arena = generate_arena(g);
    m.arena_path = "generated:" + std::to_string(seed);
  }
  const std::string robot_file = top.string_or("robot", "");
  m.robot_path =
      robot_file.empty() ? assets_dir() / "robots" / "p3at.yaml" : beside(path, robot_file);
  RobotParams robot = load_robot_params(m.robot_path);

  const int seed = top.has("seed") ? top.integer("seed") : 1;
  if (seed < 0) top.fail("seed", "expected a whole number >= 0");
  m.seed = std::uint64_t(seed);
  m.max_sim_time_s = top.non_negative_or("max_sim_time_s", 0.0);
  m.map_by_ground_truth = top.boolean_or("map_by_ground_truth", false);
  m.steer_by_ground_truth = top.boolean_or("steer_by_ground_truth", false);
  m.plane_floor = top.boolean_or("plane_floor", m.plane_floor);

  if (top.has("route")) {
    const YAML::Node route = top.node("route");
    if (!route.IsSequence() || route.size() == 0) top.fail("route", "expected a list of [x, y]");
    arena.route_m.clear();
    for (size_t i = 0; i < route.size(); ++i) {
      const std::string field = "route[" + std::to_string(i) + "]";
      const Eigen::Vector2d p = read_numbers(route[i], source, field, 2);
      if (const std::string error = off_floor(arena, p); !error.empty()) {
        throw ConfigError(config_error_text(source, route[i], field, error));
      }
      arena.route_m.push_back(p);
    }
  }
  if (top.has("goal")) {
    arena.goal_m = top.vec2("goal");
    if (const std::string error = off_floor(arena, arena.goal_m); !error.empty()) {
      top.fail("goal", error);
    }
  }

  if (top.has("sensing")) {
    FieldReader sensing = top.map("sensing");
    DepthNoiseParams& noise = robot.camera.noise;
    noise.enabled = sensing.boolean_or("depth_noise", noise.enabled);
    const double scale = sensing.non_negative_or("depth_noise_scale", 1.0);
    noise.a_m *= scale;
    noise.b_per_m *= scale;
    if (sensing.has("odometry")) {
      FieldReader odo = sensing.map("odometry");
      OdometryParams& o = robot.odometry;
      o.linear_noise = odo.non_negative_or("linear_noise", o.linear_noise);
      o.angular_noise = odo.non_negative_or("angular_noise", o.angular_noise);
      o.gyro_noise_radps = odo.non_negative_or("gyro_noise", o.gyro_noise_radps);
      o.gyro_bias_radps = odo.number_or("gyro_bias", o.gyro_bias_radps);
      odo.finish();
    }
    sensing.finish();
  }

  if (top.has("faults")) {
    FieldReader faults = top.map("faults");
    FaultOptions& f = m.faults;
    f.dropped_frames = faults.non_negative_or("dropped_frames", 0.0);
    if (f.dropped_frames >= 1.0)
      faults.fail("dropped_frames", "expected a share below 1 (0.1: 10 %)");
    if (faults.has("stuck_wheel")) {
      FieldReader stuck = faults.map("stuck_wheel");
      const std::string wheel = stuck.string("wheel");
      for (int i = 0; i < 4; ++i) {
        if (wheel == wheel_name(i)) f.stuck_wheel = i;
      }
      if (f.stuck_wheel < 0) {
        stuck.fail("wheel", "expected front_left, rear_left, front_right or rear_right");
      }
      f.stuck_from_s = stuck.non_negative_or("from_s", 0.0);
      f.stuck_for_s = stuck.non_negative_or("for_s", 0.0);
      stuck.finish();
    }
    if (faults.has("victim_glimpse")) {
      FieldReader glimpse = faults.map("victim_glimpse");
      f.glimpse_victim = glimpse.integer("victim");
      if (f.glimpse_victim < 0 || size_t(f.glimpse_victim) >= arena.victims.size()) {
        glimpse.fail("victim", "expected a victim's index, 0 to " +
                                   std::to_string(int(arena.victims.size()) - 1) +
                                   " (the arena's victims in file order)");
      }
      f.glimpse_frames = glimpse.integer("frames");
      if (f.glimpse_frames < 1) glimpse.fail("frames", "expected a whole number >= 1");
      glimpse.finish();
    }
    faults.finish();
  }

  if (top.has("rates")) {
    FieldReader rates = top.map("rates");
    const int cam = robot.camera.rate_hz;
    m.map.every_n_frames = frames_between(rates, "metric_map", cam, m.map.every_n_frames);
    m.semantic.every_n_frames =
        frames_between(rates, "semantic_points", cam, m.semantic.every_n_frames);
    m.victims.every_n_frames =
        frames_between(rates, "victim_detector", cam, m.victims.every_n_frames);
    if (rates.has("segmentation_passes")) {
      m.semantic.segment_every_s = 1.0 / rates.positive("segmentation_passes");
    }
    rates.finish();
  }

  if (top.has("exploration")) {
    // Present (even as {}): explore instead of driving the route (app/explorer.hpp).
    FieldReader exploration = top.map("exploration");
    m.explore = true;
    m.exploration.budget_s = exploration.non_negative_or("budget_s", m.exploration.budget_s);
    if (exploration.has("replan_every_s")) {
      m.exploration.replan_every_s = exploration.positive("replan_every_s");
    }
    m.exploration.path_clearance_m =
        exploration.non_negative_or("path_clearance_m", m.exploration.path_clearance_m);
    m.exploration.frontiers.goal_ramp_clearance_m = exploration.non_negative_or(
        "goal_ramp_clearance_m", m.exploration.frontiers.goal_ramp_clearance_m);
    // The exploration's options, as the mission's flags of the same names.
    TraversabilityParams& t = m.topology.traversability;
    t.fitted_ramp_slopes = exploration.boolean_or("fitted_ramp_slopes", t.fitted_ramp_slopes);
    t.level_ramps_are_floor =
        exploration.boolean_or("level_ramps_are_floor", t.level_ramps_are_floor);
    t.hit_height_surfaces = exploration.boolean_or("hit_heights", t.hit_height_surfaces);
    FrontierParams& f = m.exploration.frontiers;
    f.assumed_is_frontier = exploration.boolean_or("look_at_start", f.assumed_is_frontier);
    f.goals_by_view = exploration.boolean_or("goals_by_view", f.goals_by_view);
    f.turn_cost_m_per_rad = exploration.non_negative_or("turn_cost_m", f.turn_cost_m_per_rad);
    f.unknown_gain = exploration.non_negative_or("unknown_gain", f.unknown_gain);
    f.tour = exploration.boolean_or("tour", f.tour);
    f.level_ramp_goals = exploration.boolean_or("level_ramp_goals", f.level_ramp_goals);
    f.uphill_goals = exploration.boolean_or("uphill_goals", f.uphill_goals);
    f.gain_cap_cells = exploration.positive_integer_or("frontier_gain_cap", f.gain_cap_cells);
    if (exploration.has("near_gain_cap")) {
      const double cap = exploration.number_or("near_gain_cap", 0.0);
      if (!(cap >= 0.0 && cap <= 1e6 && cap == std::floor(cap))) {
        exploration.fail("near_gain_cap", "expected a whole number of cells, 0 (off) or more");
      }
      f.near_gain_cap_cells = int(cap);
    }
    const auto fill_passes = [&](const char* key, int& passes) {
      if (!exploration.has(key)) return;
      const double n = exploration.number_or(key, 0.0);
      if (!(n >= 0.0 && n <= 100.0 && n == std::floor(n))) {
        exploration.fail(key, "expected a whole number from 0 to 100");
      }
      passes = int(n);
    };
    fill_passes("class_fill_passes", m.exploration.class_fill_passes);
    fill_passes("final_class_fill_passes", m.exploration.final_class_fill_passes);
    m.exploration.final_min_cluster_cells =
        exploration.positive_integer_or("final_min_cluster", m.exploration.final_min_cluster_cells);
    m.exploration.narrow_to_finish =
        exploration.boolean_or("narrow_to_finish", m.exploration.narrow_to_finish);
    m.exploration.second_looks = exploration.boolean_or("second_looks", m.exploration.second_looks);
    m.exploration.look_round = exploration.boolean_or("look_round", m.exploration.look_round);
    if (exploration.has("ramp_cost")) {
      m.exploration.ramp_cost_factor =
          exploration.number_or("ramp_cost", m.exploration.ramp_cost_factor);
      if (!(m.exploration.ramp_cost_factor >= 1.0 && m.exploration.ramp_cost_factor <= 100.0)) {
        exploration.fail("ramp_cost", "expected a number from 1 to 100");
      }
    }
    const auto number_in = [&](const char* field, double& value, double low, double high,
                               const char* expected) {
      if (!exploration.has(field)) return;
      value = exploration.number_or(field, value);
      if (!(value >= low && value <= high)) exploration.fail(field, expected);
    };
    number_in("look_faced_deg", m.exploration.look_faced_deg, 0.5, 29.0,
              "expected degrees from 0.5 to 29");
    number_in("turn_in_place_above_deg", m.exploration.turn_in_place_above_deg, 0.0, 90.0,
              "expected degrees from 0 to 90");
    m.exploration.look_hold_s =
        exploration.non_negative_or("look_hold_s", m.exploration.look_hold_s);
    number_in("turn_rate", m.exploration.turn_rate_radps, 0.0, 5.0,
              "expected rad/s from 0 to 5 (0: the robot's controller)");
    m.exploration.pass_progress_m2 =
        exploration.non_negative_or("pass_progress_m2", m.exploration.pass_progress_m2);
    if (exploration.has("frontier_path_power")) {
      f.path_cost_power = exploration.number_or("frontier_path_power", f.path_cost_power);
      if (!(f.path_cost_power >= 1.0 && f.path_cost_power <= 4.0)) {
        exploration.fail("frontier_path_power", "expected a number from 1 to 4");
      }
    }
    exploration.finish();
  }

  if (top.has("localization")) {
    // The odometry corrected while mapping (README "Exploration", "Localization").
    FieldReader localization = top.map("localization");
    m.wall_match = localization.boolean_or("wall_match", m.wall_match);
    m.height_anchor = localization.boolean_or("height_anchor", m.height_anchor);
    m.anchor.level_only = localization.boolean_or("anchor_level_only", m.anchor.level_only);
    localization.finish();
  }

  if (top.has("navigation")) {
    // The drive to the goal after the mapping drive (README "Topological map and navigation").
    FieldReader navigation = top.map("navigation");
    m.navigation.ramp_passages = navigation.boolean_or("ramp_passages", m.navigation.ramp_passages);
    navigation.finish();
  }

  if (top.has("modules")) {
    FieldReader modules = top.map("modules");
    m.semantic_map = modules.boolean_or("semantic_map", true);
    m.victim_search = modules.boolean_or("victim_search", true);
    m.navigate = modules.boolean_or("navigate", true);
    modules.finish();
  }

  const YAML::Node expect = top.node("expect");
  if (!expect.IsSequence() || expect.size() == 0) {
    top.fail("expect", "expected a list of expectations such as 'victims.found >= 3'");
  }
  for (size_t i = 0; i < expect.size(); ++i) {
    s.expectations.push_back(
        parse_expectation(expect[i], source, "expect[" + std::to_string(i) + "]"));
  }
  top.finish();
  m.arena = arena;
  m.robot = robot;
  return s;
}

std::vector<ExpectationOutcome> check_expectations(const std::vector<Expectation>& expectations,
                                                   const nlohmann::json& report) {
  std::vector<ExpectationOutcome> outcomes;
  for (const Expectation& e : expectations) {
    ExpectationOutcome o;
    o.expectation = &e;
    std::string missing_at;
    const nlohmann::json* actual = find_field(report, e.field, missing_at);
    if (!actual) {
      o.problem =
          "the report has no field " + e.field + ": nothing of that name under " + missing_at;
      outcomes.push_back(o);
      continue;
    }
    o.actual = *actual;
    if (e.value.is_number()) {
      if (!actual->is_number()) {
        o.problem = e.field + " is not a number (it is " + actual->dump() + ")";
      } else {
        const double a = actual->get<double>(), v = e.value.get<double>();
        o.met = e.op == "=="   ? a == v
                : e.op == "!=" ? a != v
                : e.op == ">=" ? a >= v
                : e.op == "<=" ? a <= v
                : e.op == ">"  ? a > v
                               : a < v;
      }
    } else if (actual->type() != e.value.type()) {
      o.problem = e.field + " is " + actual->dump() + ", not comparable with " + e.value.dump();
    } else {
      o.met = (*actual == e.value) == (e.op == "==");
    }
    outcomes.push_back(o);
  }
  return outcomes;
}

bool ScenarioResult::all_met() const {
  return std::all_of(outcomes.begin(), outcomes.end(), [](const auto& o) { return o.met; });
}

bool ScenarioResult::any_problem() const {
  return std::any_of(outcomes.begin(), outcomes.end(),
                     [](const auto& o) { return !o.problem.empty(); });
}

ScenarioResult run_scenario(const Scenario& scenario, const std::filesystem::path& out_dir) {
  MissionOptions options = scenario.mission;
  options.out_dir = out_dir / scenario.name;
  ScenarioResult result;
  result.mission = run_mission(options);
  result.outcomes = check_expectations(scenario.expectations, result.mission.report);
  nlohmann::json list = nlohmann::json::array();
  for (const ExpectationOutcome& o : result.outcomes) {
    nlohmann::json entry = {{"expect", o.expectation->text},
                            {"where", o.expectation->where},
                            {"actual", o.actual},
                            {"met", o.met}};
    if (!o.problem.empty()) entry["problem"] = o.problem;
    list.push_back(entry);
  }
  result.mission.report["scenario"] = {{"name", scenario.name},
                                       {"file", scenario.file.string()},
                                       {"description", scenario.description},
                                       {"all_met", result.all_met()},
                                       {"expectations", list}};
  if (!result.mission.report_path.empty()) {
    write_file_atomic(result.mission.report_path, result.mission.report.dump(2) + "\n");
  }
  return result;
}

std::string golden_key(const Scenario& scenario) {
  if (scenario.mission.max_sim_time_s <= 0) return scenario.name;
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, "@%gs", scenario.mission.max_sim_time_s);
  return scenario.name + suffix;
}

nlohmann::json load_golden(const std::filesystem::path& path, bool missing_ok) {
  constexpr const char* kGoldenFormat = "rescue-golden/1";
  if (!std::filesystem::exists(path)) {
    if (missing_ok) return {{"format", kGoldenFormat}, {"runs", nlohmann::json::object()}};
    throw ConfigError(path.string() + ": no such golden file (write one with --update-golden)");
  }
  std::ifstream in(path);
  nlohmann::json golden = nlohmann::json::parse(in, nullptr, false);
  if (golden.is_discarded() || !golden.is_object() || golden.value("format", "") != kGoldenFormat ||
      !golden.contains("runs") || !golden["runs"].is_object()) {
    throw ConfigError(path.string() + ": expected a JSON object with format '" + kGoldenFormat +
                      "' and a 'runs' object");
  }
  return golden;
}

std::vector<std::string> golden_differences(const nlohmann::json& golden, const std::string& key,
                                            const nlohmann::json& determinism) {
  const nlohmann::json& runs = golden["runs"];
  if (!runs.contains(key))
    return {"no golden hashes for " + key + " (add them with --update-golden)"};
  std::vector<std::string> differences;
  const nlohmann::json& expected = runs[key];
  for (const auto& [part, value] : expected.items()) {
    const nlohmann::json got = determinism.contains(part) ? determinism[part] : nlohmann::json();
    if (got != value) {
      differences.push_back(part + ": expected " + value.dump() + ", got " + got.dump());
    }
  }
  for (const auto& [part, value] : determinism.items()) {
    if (!expected.contains(part)) differences.push_back(part + ": not in the golden entry");
  }
  return differences;
}

void update_golden(const std::filesystem::path& path, nlohmann::json& golden,
                   const std::string& key, const nlohmann::json& determinism) {
  golden["runs"][key] = determinism;
  write_file_atomic(path, golden.dump(2) + "\n");
}

std::string scenario_summary(const Scenario& scenario, const ScenarioResult& result) {
  std::ostringstream s;
  int met = 0;
  for (const ExpectationOutcome& o : result.outcomes) met += o.met ? 1 : 0;
  s << "scenario " << scenario.name << ": " << met << " of " << result.outcomes.size()
    << " expectations met" << (result.all_met() ? "" : " -- FELL SHORT") << "\n";
  for (const ExpectationOutcome& o : result.outcomes) {
    s << "  " << (o.met ? "ok      " : (o.problem.empty() ? "SHORT   " : "ERROR   "))
      << o.expectation->text;
    if (!o.problem.empty()) {
      s << ": " << o.problem << " (" << o.expectation->where << ")";
    } else {
      s << "  (actual " << shown_value(o.actual) << ")";
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace rescue
