#pragma once
// Exact image boxes of labelled instances, taken from the renderer's label image.

#include <vector>

#include "engine/image.hpp"
#include "engine/labels.hpp"

namespace rescue {

struct InstanceBox {
  int instance = 0;
  int u_min = 0, v_min = 0;  // inclusive pixel bounds
  int u_max = 0, v_max = 0;
  int pixels = 0;  // visible pixels of the instance
};

// Boxes of every instance of class `cls` with at least `min_pixels` visible pixels, sorted by
// instance id.
std::vector<InstanceBox> instance_boxes(const LabelImage& labels, SemanticClass cls,
                                        int min_pixels);

}  // namespace rescue
