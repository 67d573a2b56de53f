#pragma once
// The mission's video (`rescue mission --video`): the camera's view with the detector's boxes
// beside the top-down metric map with the robot and the victims found, one frame per detector
// frame (5 Hz of simulated time), MJPEG in an AVI file written under a temporary name and
// renamed when finished.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/image.hpp"
#include "engine/pose.hpp"
#include "mapping/occupancy_grid.hpp"
#include "perception/detection.hpp"

namespace rescue {

// The picture both the video and the window show: `camera` with `detections` drawn (left,
// 640 x 480) beside the top-down metric map with the robot at `robot` (the pose it believes,
// map frame), the victims found (map frame) and a caption (right); 1280 x 480.
ColorImage compose_mission_view(const ColorImage& camera, const std::vector<Detection>& detections,
                                const OccupancyGrid& grid, const Pose2& robot,
                                const std::vector<Eigen::Vector3d>& found,
                                const std::string& caption);

class MissionVideo {
 public:
  // Opens path's temporary sibling for writing at `fps` frames per second of video; throws
  // std::runtime_error if it cannot.
  MissionVideo(const std::filesystem::path& path, double fps);
  ~MissionVideo();  // an unfinished video's temporary file is removed
  MissionVideo(const MissionVideo&) = delete;
  MissionVideo& operator=(const MissionVideo&) = delete;

  // Adds a frame (compose_mission_view's picture).
  void add(const ColorImage& view);
  // Closes the file and renames it to its final name; returns the frames written.
  int finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rescue
