#pragma once
// The mission's victim search: the detector on every N-th colour frame, each detection placed
// in the map frame with the depth image and the pose the robot believes, detections merged
// across frames, and the victims found scored against the arena's true ones.

#include <filesystem>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "perception/victim_detector.hpp"
#include "perception/victim_locator.hpp"
#include "robot/rgbd_camera.hpp"
#include "world/arena_model.hpp"

namespace rescue {

struct VictimMapOptions {
  std::filesystem::path model;  // detector weights (the manifest beside them)
  int every_n_frames = 6;       // camera frames between two the detector runs on (5 Hz)
  float min_score = -1;         // detections kept; below 0: the weights' operating threshold
  LocateOptions locate;
  TrackerOptions tracker;
  double match_radius_m = 0.5;  // a found victim this near a true one (horizontally) is it
  // libtorch threads. One: with two, the second contends with the renderer's threads on this
  // 2-core machine and the detector took 13 ms per run instead of 6 (the mission as a whole
  // 4.2x instead of 4.9x real time, small arena).
  int threads = 1;
};

class VictimMapper {
 public:
  // Loads the detector (ModelError before the mission starts if the file is bad).
  explicit VictimMapper(const VictimMapOptions& options);

  // Runs the detector on the frame if it is due, locating its detections from
  // T_world_camera (the estimated pose).
  void observe(const CameraFrame& frame, const CameraIntrinsics& intrinsics,
               const Transform& T_world_camera);
  // Whether the detector runs on this frame (frame.index a multiple of every_n_frames).
  bool due(const CameraFrame& frame) const;
  // Victims found so far (tracks confirmed by enough detections).
  size_t found() const { return tracker_.victims().size(); }
  // Their positions (map frame).
  std::vector<Eigen::Vector3d> found_positions() const;
  // Tracks seen too few times to be reported (a victim glimpsed in one or two frames, or a
  // false detection), away from every reported victim: candidates for a second look.
  std::vector<TrackedVictim> unconfirmed() const;
  // The detections of the last frame the detector ran on (for the video).
  const std::vector<Detection>& last_detections() const { return last_detections_; }

  // The report section `victims`: true_count, found, false_victims, mean and max error, and
  // the list of found victims (position, frames, confidence, the true victim matched).
  nlohmann::json report(const ArenaModel& model) const;
  // victims/victim_<k>.png (a crop of the best view of each found victim) and
  // victims/frame_<n>.png (those frames with every detection's box drawn).
  void write_images(const std::filesystem::path& dir) const;

 private:
  struct SeenFrame {
    ColorImage color;
    std::vector<Detection> detections;
    std::vector<bool> located;
  };
  void keep_best_frames();

  VictimMapOptions options_;
  VictimDetector detector_;
  VictimTracker tracker_;
  std::map<std::int64_t, SeenFrame> frames_;  // frames that hold a track's best view
  std::vector<Detection> last_detections_;
  std::int64_t detector_runs_ = 0, detections_ = 0;
  double detect_ms_ = 0;
};

// The point a victim is scored at: its figure's bounding-box centre (world frame).
Eigen::Vector3d victim_centre(const VictimTruth& victim);

}  // namespace rescue
