#pragma once
// Strict readers for YAML configuration files. Every error names the file, the line, the field
// and what was expected; keys that were never read are reported as unknown.

#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

namespace rescue {

// A configuration error: what() reads "file:line: field: what was expected".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a YAML file; throws ConfigError for an unreadable file or a syntax error.
YAML::Node load_yaml_file(const std::filesystem::path& path);
// Parses YAML text; `source_name` stands for the file in error messages.
YAML::Node load_yaml_text(const std::string& text, const std::string& source_name);

// Reads the fields of one YAML map. Call finish() once all fields were read: it rejects the
// keys nobody asked for.
class FieldReader {
 public:
  // `path` names the map in messages (for example "elements[3].wall"); empty for the top level.
  FieldReader(YAML::Node map, std::string source, std::string path);

  bool has(const std::string& key) const;
  YAML::Node node(const std::string& key);  // required, any type
  double number(const std::string& key);    // required finite number
  double number_or(const std::string& key, double fallback);
  double positive(const std::string& key);  // required, > 0
  double positive_or(const std::string& key, double fallback);
  double non_negative_or(const std::string& key, double fallback);
  int integer(const std::string& key);
  int positive_integer_or(const std::string& key, int fallback);
  bool boolean_or(const std::string& key, bool fallback);
  std::string string(const std::string& key);
  std::string string_or(const std::string& key, const std::string& fallback);
  Eigen::Vector2d vec2(const std::string& key);
  Eigen::Vector3d vec3(const std::string& key);
  Eigen::Vector3d vec3_or(const std::string& key, const Eigen::Vector3d& fallback);
  FieldReader map(const std::string& key);  // required nested map
  void finish();

  // Builds the error for `key` (or the map itself when key is empty) at the node's line.
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  const std::string& source() const { return source_; }
  std::string field_path(const std::string& key) const;

 private:
  YAML::Node required(const std::string& key);
  YAML::Node map_;
  std::string source_;
  std::string path_;
  std::set<std::string> read_;
};

// Error text for a node: "source:line: field: expected".
std::string config_error_text(const std::string& source, const YAML::Node& node,
                              const std::string& field, const std::string& expected);

// Reads a node as a finite number; throws ConfigError naming `field` otherwise.
double read_number(const YAML::Node& node, const std::string& source, const std::string& field);
// Reads a node as a sequence of exactly `size` finite numbers.
Eigen::VectorXd read_numbers(const YAML::Node& node, const std::string& source,
                             const std::string& field, int size);

}  // namespace rescue
