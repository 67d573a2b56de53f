#include "engine/labels.hpp"

#include <array>

namespace rescue {

namespace {
constexpr std::array<std::string_view, kSemanticClassCount> kNames = {
    "none", "floor", "wall", "inclined_ramp", "flat_ramp", "victim", "robot"};
}

std::string_view class_name(SemanticClass cls) {
  const auto index = static_cast<size_t>(cls);
  return index < kNames.size() ? kNames[index] : std::string_view("invalid");
}

std::optional<SemanticClass> class_from_name(std::string_view name) {
  for (size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<SemanticClass>(i);
  }
  return std::nullopt;
}

}  // namespace rescue
