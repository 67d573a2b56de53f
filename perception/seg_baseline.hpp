#pragma once
// The geometric baseline the network is measured against: surface normals from local plane
// fits and the arena's known geometry (horizontal floor at z = 0, platforms higher up, ramps
// of 10-20 deg, vertical walls), the way the source study's authors post-processed with planes.

#include <cstdint>
#include <vector>

#include "perception/seg_dataset.hpp"

namespace rescue {

struct BaselineOptions {
  double radius_m = 0.08;           // neighbourhood of a point's plane fit
  double floor_max_z_m = 0.08;      // horizontal surfaces below this are floor, above platform
  double horizontal_max_deg = 6.0;  // tilt of floor and platform tops
  double ramp_max_deg = 28.0;       // ramps: tilt between horizontal_max_deg and this
  double wall_min_deg = 55.0;       // walls: tilt above this
};

// Labels each point of one block (features points x kSegFeatures; the first three are the
// block-centred x, y and the height z).
std::vector<std::uint8_t> baseline_labels(const std::vector<float>& features,
                                          const BaselineOptions& options = {});

}  // namespace rescue
