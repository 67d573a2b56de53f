#include "engine/yaml_fields.hpp"

#include <cmath>
#include <utility>

#include "engine/read_file.hpp"

namespace rescue {

namespace {

std::string shown(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  return "a map";
}

int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

}  // namespace

std::string config_error_text(const std::string& source, const YAML::Node& node,
                              const std::string& field, const std::string& expected) {
  std::string text = source;
  const int line = node.IsDefined() ? line_of(node) : 0;
  if (line > 0) text += ":" + std::to_string(line);
  text += ": ";
  if (!field.empty()) text += field + ": ";
  return text + expected;
}

YAML::Node load_yaml_text(const std::string& text, const std::string& source_name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) +
                      ": not valid YAML: " + e.msg);
  }
}

YAML::Node load_yaml_file(const std::filesystem::path& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const std::runtime_error&) {
    throw ConfigError(path.string() + ": cannot read the file");
  }
  return load_yaml_text(text, path.string());
}

double read_number(const YAML::Node& node, const std::string& source, const std::string& field) {
  if (node.IsScalar()) {
    double value = 0.0;
    if (YAML::convert<double>::decode(node, value) && std::isfinite(value)) return value;
  }
  throw ConfigError(
      config_error_text(source, node, field, "expected a finite number, got " + shown(node)));
}

Eigen::VectorXd read_numbers(const YAML::Node& node, const std::string& source,
                             const std::string& field, int size) {
  if (!node.IsSequence() || static_cast<int>(node.size()) != size) {
    throw ConfigError(config_error_text(
        source, node, field,
        "expected a list of " + std::to_string(size) + " numbers, got " + shown(node)));
  }
  Eigen::VectorXd values(size);
  for (int i = 0; i < size; ++i) {
    values[i] = read_number(node[i], source, field + "[" + std::to_string(i) + "]");
  }
  return values;
}

FieldReader::FieldReader(YAML::Node map, std::string source, std::string path)
    : map_(std::move(map)), source_(std::move(source)), path_(std::move(path)) {
  if (!map_.IsMap()) fail("", "expected a map of fields, got " + shown(map_));
}

std::string FieldReader::field_path(const std::string& key) const {
  if (key.empty()) return path_;
  return path_.empty() ? key : path_ + "." + key;
}

void FieldReader::fail(const std::string& key, const std::string& expected) const {
  const YAML::Node at = key.empty() || !map_[key] ? map_ : map_[key];
  throw ConfigError(config_error_text(source_, at, field_path(key), expected));
}

bool FieldReader::has(const std::string& key) const {
  return static_cast<bool>(map_[key]);
}

YAML::Node FieldReader::required(const std::string& key) {
  read_.insert(key);
  // Const lookup: yaml-cpp's non-const operator[] may add the key to the map.
  YAML::Node value = std::as_const(map_)[key];
  if (!value) fail("", "missing required field '" + field_path(key) + "'");
  return value;
}

YAML::Node FieldReader::node(const std::string& key) {
  return required(key);
}

double FieldReader::number(const std::string& key) {
  return read_number(required(key), source_, field_path(key));
}

double FieldReader::number_or(const std::string& key, double fallback) {
  return has(key) ? number(key) : (read_.insert(key), fallback);
}

double FieldReader::positive(const std::string& key) {
  const double value = number(key);
  if (!(value > 0.0))
    fail(key, "expected a positive number, got " + shown(std::as_const(map_)[key]));
  return value;
}

double FieldReader::positive_or(const std::string& key, double fallback) {
  return has(key) ? positive(key) : (read_.insert(key), fallback);
}

double FieldReader::non_negative_or(const std::string& key, double fallback) {
  if (!has(key)) return read_.insert(key), fallback;
  const double value = number(key);
  if (value < 0.0) fail(key, "expected a number >= 0, got " + shown(std::as_const(map_)[key]));
  return value;
}

int FieldReader::integer(const std::string& key) {
  const YAML::Node value = required(key);
  int result = 0;
  if (!value.IsScalar() || !YAML::convert<int>::decode(value, result)) {
    fail(key, "expected a whole number, got " + shown(value));
  }
  return result;
}

int FieldReader::positive_integer_or(const std::string& key, int fallback) {
  if (!has(key)) return read_.insert(key), fallback;
  const int value = integer(key);
  if (value <= 0) fail(key, "expected a whole number > 0, got " + shown(std::as_const(map_)[key]));
  return value;
}

bool FieldReader::boolean_or(const std::string& key, bool fallback) {
  if (!has(key)) return read_.insert(key), fallback;
  const YAML::Node value = required(key);
  bool result = false;
  if (!value.IsScalar() || !YAML::convert<bool>::decode(value, result)) {
    fail(key, "expected true or false, got " + shown(value));
  }
  return result;
}

std::string FieldReader::string(const std::string& key) {
  const YAML::Node value = required(key);
  if (!value.IsScalar() || value.Scalar().empty()) {
    fail(key, "expected a non-empty text, got " + shown(value));
  }
  return value.Scalar();
}

std::string FieldReader::string_or(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : (read_.insert(key), fallback);
}

Eigen::Vector2d FieldReader::vec2(const std::string& key) {
  return read_numbers(required(key), source_, field_path(key), 2);
}

Eigen::Vector3d FieldReader::vec3(const std::string& key) {
  return read_numbers(required(key), source_, field_path(key), 3);
}

Eigen::Vector3d FieldReader::vec3_or(const std::string& key, const Eigen::Vector3d& fallback) {
  return has(key) ? vec3(key) : (read_.insert(key), fallback);
}

FieldReader FieldReader::map(const std::string& key) {
  return FieldReader(required(key), source_, field_path(key));
}

void FieldReader::finish() {
  for (const auto& entry : map_) {
    const std::string key = entry.first.Scalar();
    if (!read_.contains(key)) {
      throw ConfigError(config_error_text(source_, entry.first, field_path(key),
                                          "unknown field (misspelt, or not in this format)"));
    }
  }
}

}  // namespace rescue
