#include "perception/instance_boxes.hpp"

#include <algorithm>
#include <map>

namespace rescue {

std::vector<InstanceBox> instance_boxes(const LabelImage& labels, SemanticClass cls,
                                        int min_pixels) {
  std::map<int, InstanceBox> boxes;
  for (int v = 0; v < labels.height; ++v) {
    for (int u = 0; u < labels.width; ++u) {
      const std::int32_t label = labels.at(u, v);
      if (label_class(label) != cls) continue;
      const int id = label_instance(label);
      auto [it, inserted] = boxes.try_emplace(id, InstanceBox{id, u, v, u, v, 0});
      InstanceBox& box = it->second;
      box.u_min = std::min(box.u_min, u);
      box.v_min = std::min(box.v_min, v);
      box.u_max = std::max(box.u_max, u);
      box.v_max = std::max(box.v_max, v);
      ++box.pixels;
    }
  }
  std::vector<InstanceBox> result;
  for (const auto& [id, box] : boxes) {
    if (box.pixels >= min_pixels) result.push_back(box);
  }
  return result;
}

}  // namespace rescue
