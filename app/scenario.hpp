#pragma once
// Scripted scenarios (format rescue-scenario/1, README "Scenarios"): an arena file or a
// generated arena, overrides of the route, goal, sensing, rates and modules, and expectations
// on the mission's report such as `victims.found >= 3`. Defined once, run by `rescue scenario`,
// the tests and the benchmarks alike.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/mission.hpp"

namespace rescue {

// One expectation: a report field (dotted path, array elements by number), a comparison and a
// value (number, true/false or a string).
struct Expectation {
  std::string text;   // as written
  std::string field;  // for example "victims.found"
  std::string op;     // ==, !=, >=, <=, >, <
  nlohmann::json value;
  std::string where;  // "file:line" of the expectation, for messages
};

struct Scenario {
  std::string name;  // the file's `name`, else its stem
  std::string description;
  std::filesystem::path file;
  MissionOptions mission;  // arena and robot resolved, overrides applied
  std::vector<Expectation> expectations;
};

// Loads and checks a scenario file: ConfigError ("file:line: field: expected") for anything
// malformed, an unknown key, an arena or robot file that does not load, a rate that does not
// divide the camera's, or an expectation on a report section that does not exist. Paths in
// the file are relative to it.
Scenario load_scenario(const std::filesystem::path& path);

// The outcome of one expectation against a report.
struct ExpectationOutcome {
  const Expectation* expectation = nullptr;
  bool met = false;
  nlohmann::json actual;  // null if the field is missing
  std::string problem;    // why it could not be checked (missing field, type mismatch)
};

// Checks every expectation against `report`. A field the report lacks or a value of the wrong
// type is an outcome with `problem` set (never met, never a silent pass).
std::vector<ExpectationOutcome> check_expectations(const std::vector<Expectation>& expectations,
                                                   const nlohmann::json& report);

struct ScenarioResult {
  MissionResult mission;
  std::vector<ExpectationOutcome> outcomes;
  bool all_met() const;
  bool any_problem() const;  // an expectation could not be checked
};

// Runs the scenario's mission under out_dir/<scenario name>/, checks its expectations and adds
// the `scenario` section (name, file, expectations with actual values) to report.json.
ScenarioResult run_scenario(const Scenario& scenario, const std::filesystem::path& out_dir);

// Golden hashes (format rescue-golden/1, README "Determinism"): per scenario run, the
// report's `determinism` section as a known-good run gave it. The key is the scenario's name,
// with "@<seconds>s" when its simulated time was capped.
std::string golden_key(const Scenario& scenario);
// Reads a golden file (ConfigError naming the file for anything but rescue-golden/1); a
// missing file reads as empty when `missing_ok`.
nlohmann::json load_golden(const std::filesystem::path& path, bool missing_ok);
// The parts of `determinism` that differ from the golden entry `key`, each as
// "part: expected X, got Y"; one line saying so when the file has no such entry.
std::vector<std::string> golden_differences(const nlohmann::json& golden, const std::string& key,
                                            const nlohmann::json& determinism);
// Sets the entry `key` and writes the file atomically.
void update_golden(const std::filesystem::path& path, nlohmann::json& golden,
                   const std::string& key, const nlohmann::json& determinism);

// Lines for the terminal: each expectation, met or not, with the actual value.
std::string scenario_summary(const Scenario& scenario, const ScenarioResult& result);

}  // namespace rescue
