#pragma once
// Semantic classes and the packed label written by the renderer into the label image.

#include <cstdint>
#include <optional>
#include <string_view>

namespace rescue {

enum class SemanticClass : std::int32_t {
  none = 0,  // background: nothing rendered
  floor = 1,
  wall = 2,
  inclined_ramp = 3,
  flat_ramp = 4,
  victim = 5,
  robot = 6,
};
constexpr int kSemanticClassCount = 7;

// Packs a class and an instance id (0..65535) into one label value.
constexpr std::int32_t pack_label(SemanticClass cls, int instance) {
  return (static_cast<std::int32_t>(cls) << 16) | (instance & 0xFFFF);
}
constexpr SemanticClass label_class(std::int32_t label) {
  return static_cast<SemanticClass>(label >> 16);
}
constexpr int label_instance(std::int32_t label) {
  return label & 0xFFFF;
}

std::string_view class_name(SemanticClass cls);
std::optional<SemanticClass> class_from_name(std::string_view name);

}  // namespace rescue
