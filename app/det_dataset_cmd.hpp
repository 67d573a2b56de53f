#pragma once
// `rescue dataset --victims`: colour images of arenas seen from random places on their floors,
// with every victim's exact box from the label image (README.md, "Victim data set").

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "perception/detection.hpp"
#include "robot/rgbd_camera.hpp"
#include "world/arena.hpp"

namespace rescue {

struct VictimViewOptions {
  int views = 60;          // images per arena
  std::uint64_t seed = 1;  // places, headings and lighting
  // Victims with fewer visible pixels (full camera resolution) are not demanded of a detector:
  // their boxes go to ImageTruth::ignored.
  int min_pixels = 300;
  double aim_share = 0.75;  // share of views turned towards a victim (the rest: any heading)
  double aim_range_m = 4.5;
  bool vary_light = true;  // light direction and ambient share drawn per view
};

struct VictimView {
  CameraFrame frame;              // colour, depth (noisy, as the robot's) and labels
  ImageTruth truth;               // full-resolution pixels
  std::vector<int> instances;     // victims' instance ids, one per truth.boxes entry
  std::vector<int> victim_index;  // index in the arena's victims, one per truth.boxes entry
};

// Renders `views` camera frames of the arena from random free floor places (flat ground,
// clear of solids and victims within the robot's radius), the camera mounted as on the robot
// with a few degrees of random pitch and roll, and calls `on_view` with each. Victims' boxes
// come from the label image. The same arena and options give the same views.
void render_victim_views(const Arena& arena, const RobotParams& robot,
                         const VictimViewOptions& options,
                         const std::function<void(const VictimView&)>& on_view);

struct VictimDatasetOptions {
  std::vector<std::filesystem::path> arenas;
  std::filesystem::path robot_path;
  std::filesystem::path out_dir;
  VictimViewOptions views;
};

struct VictimDatasetSummary {
  size_t arenas = 0, images = 0, images_with_victims = 0, boxes = 0, ignored = 0;
};

// Writes out_dir/images/<arena>_<k>.png at half the camera's resolution (the detector's input)
// and out_dir/labels.json (rescue-victims/1: per image its file, arena and boxes in the
// written image's pixels), atomically. ConfigError for a bad arena or robot file before
// anything is written.
VictimDatasetSummary write_victim_dataset(const VictimDatasetOptions& options);

struct VictimSample {
  std::filesystem::path image;  // absolute
  std::string arena;
  ImageTruth truth;  // pixels of the stored image
};

// Reads a data set's labels.json; ConfigError naming the file and field when it is not one.
std::vector<VictimSample> load_victim_dataset(const std::filesystem::path& dir);

}  // namespace rescue
