#pragma once
// `rescue frames`: drive the route and write what the camera sees.

#include <cstdint>
#include <filesystem>

namespace rescue {

struct FrameDumpOptions {
  std::filesystem::path arena_path;
  std::filesystem::path robot_path;
  std::filesystem::path out_dir = "out/frames";
  std::uint64_t seed = 1;
  int every = 10;          // write every N-th camera frame
  int max_frames = 0;      // stop after writing this many (0: the whole route)
  bool write_ply = false;  // also a labelled world-frame point cloud per frame
};

// Writes, for each kept frame k: color_k.png, depth_k.png (16-bit mm), depth_preview_k.png,
// class_k.png, instance_k.png (16-bit), optionally cloud_k.ply, and frames.json describing every
// kept frame (time, camera pose, visible victims' boxes). Returns the number of frames written.
int dump_frames(const FrameDumpOptions& options);

}  // namespace rescue
