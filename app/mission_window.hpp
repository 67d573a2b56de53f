#pragma once
// The optional window (`rescue mission --window`): the mission's view (the camera with the
// detector's boxes beside the growing map, as in the video) in a GLFW window at real-time
// pace. The simulation is unchanged: the window only waits for the wall clock before showing
// a frame, and once the user closes it the mission goes on headless.

#include <chrono>
#include <memory>

#include "engine/image.hpp"

namespace rescue {

class MissionWindow {
 public:
  // Opens a window of width x height pixels; throws std::runtime_error with the reason if
  // there is no display or no OpenGL context.
  MissionWindow(int width, int height);
  ~MissionWindow();
  MissionWindow(const MissionWindow&) = delete;
  MissionWindow& operator=(const MissionWindow&) = delete;

  // Waits until as much wall time has passed since the first frame as simulated time, then
  // shows `view` (the window's size). False once the window has been closed.
  bool show(const ColorImage& view, double sim_time_s);
  int frames_shown() const { return frames_; }
  bool open() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int frames_ = 0;
};

}  // namespace rescue
