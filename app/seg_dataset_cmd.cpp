#include "app/seg_dataset_cmd.hpp"

#include <nlohmann/json.hpp>

#include "app/simulation.hpp"
#include "engine/atomic_file.hpp"
#include "engine/log.hpp"
#include "world/arena_file.hpp"

namespace rescue {

void add_frame_points(const CameraFrame& frame, const CameraIntrinsics& k,
                      const Transform& T_world_camera, int stride, LabelledCloud& cloud) {
  if (frame.labels.pixels.empty()) return;
  const Eigen::Matrix3f R = T_world_camera.linear().cast<float>();
  const Eigen::Vector3f t = T_world_camera.translation().cast<float>();
  stride = std::max(1, stride);
  for (int v = stride / 2; v < k.height; v += stride) {
    for (int u = stride / 2; u < k.width; u += stride) {
      const size_t i = size_t(v) * size_t(k.width) + size_t(u);
      const float z = frame.depth.pixels[i];
      if (!(z > 0.0f)) continue;
      const SemanticClass cls = label_class(frame.labels.pixels[i]);
      if (cls == SemanticClass::none) continue;
      const Eigen::Vector3f ray(float((u + 0.5 - k.cx) / k.fx), float((v + 0.5 - k.cy) / k.fy),
                                1.0f);
      cloud.add(R * (ray * z) + t, seg_label_of(cls));
    }
  }
}

LabelledCloud record_labelled_cloud(const std::filesystem::path& arena_path,
                                    const std::filesystem::path& robot_path,
                                    const DatasetOptions& options, size_t* frames_used,
                                    bool* route_completed) {
  const Arena arena = load_arena_file(arena_path);
  const RobotParams robot = load_robot_params(robot_path);
  SimulationOptions sim_options;
  sim_options.seed = derive_seed(options.seed, arena.name.c_str());
  sim_options.steer_by_ground_truth = true;
  Simulation sim(arena, robot, sim_options);
  const CameraIntrinsics& k = sim.camera().intrinsics();
  LabelledCloud cloud(options.spacing_m);
  size_t used = 0;
  sim.set_frame_callback([&](const CameraFrame& frame) {
    if (frame.index % std::max(1, options.every_n_frames) != 0) return;
    ++used;
    add_frame_points(frame, k, frame.T_world_camera, options.pixel_stride, cloud);
  });
  const StopReason stop = sim.run(sim.route_time_budget_s());
  if (frames_used) *frames_used = used;
  if (route_completed) *route_completed = stop == StopReason::route_completed;
  return cloud;
}

DatasetSummary write_dataset(const DatasetOptions& options) {
  // Every input is checked before the first drive.
  for (const auto& path : options.arenas) load_arena_file(path);
  load_robot_params(options.robot_path);
  DatasetSummary summary;
  BlockFile file;
  file.points_per_block = options.blocks.points_per_block;
  nlohmann::json per_arena = nlohmann::json::array();
  Rng rng(derive_seed(options.seed, "dataset-blocks"));
  for (const auto& path : options.arenas) {
    size_t frames = 0;
    bool completed = false;
    const LabelledCloud cloud =
        record_labelled_cloud(path, options.robot_path, options, &frames, &completed);
    BlockSet set = make_blocks(cloud.points(), options.blocks, rng);
    const std::string name = load_arena_file(path).name;
    if (!completed) {
      log_warn("dataset: " + path.string() +
               ": the robot did not reach the route's end; its points up to there are kept");
    }
    log_info("dataset: " + name + ": " + std::to_string(frames) + " frames, " +
             std::to_string(cloud.points().size()) + " points, " +
             std::to_string(set.blocks.size()) + " blocks");
    per_arena.push_back({{"arena", name},
                         {"file", path.filename().string()},
                         {"frames", frames},
                         {"route_completed", completed},
                         {"points", cloud.points().size()},
                         {"blocks", set.blocks.size()},
                         {"skipped_columns", set.skipped_columns}});
    summary.frames += frames;
    summary.points += cloud.points().size();
    summary.skipped_columns += set.skipped_columns;
    summary.non_finite += cloud.non_finite();
    for (const LabelledPoint& p : cloud.points()) {
      ++summary.points_per_class[p.label < kSegClassCount ? p.label : kSegClassCount];
    }
    for (Block& b : set.blocks) {
      bool has[kSegClassCount] = {};
      for (std::uint8_t l : b.labels)
        if (l < kSegClassCount) has[l] = true;
      for (int c = 0; c < kSegClassCount; ++c) summary.blocks_with_class[c] += has[c];
      b.sources.clear();
      file.arena_of.push_back(std::uint32_t(file.arenas.size()));
      file.blocks.push_back(std::move(b));
    }
    file.arenas.push_back(name);
  }
  summary.arenas = file.arenas.size();
  summary.blocks = file.blocks.size();
  std::filesystem::create_directories(options.out_dir);
  save_block_file(options.out_dir / "blocks.bin", file);
  nlohmann::json classes = nlohmann::json::object();
  for (int c = 0; c <= kSegClassCount; ++c) {
    nlohmann::json entry = {{"points", summary.points_per_class[c]}};
    if (c < kSegClassCount) entry["blocks"] = summary.blocks_with_class[c];
    classes[seg_class_name(c)] = entry;
  }
  const nlohmann::json json = {{"format", "rescue-blocks/1"},
                               {"seed", options.seed},
                               {"points_per_block", options.blocks.points_per_block},
                               {"block_size_m", options.blocks.block_size_m},
                               {"min_points", options.blocks.min_points},
                               {"every_n_frames", options.every_n_frames},
                               {"pixel_stride", options.pixel_stride},
                               {"spacing_m", options.spacing_m},
                               {"frames", summary.frames},
                               {"points", summary.points},
                               {"blocks", summary.blocks},
                               {"skipped_columns", summary.skipped_columns},
                               {"non_finite_points", summary.non_finite},
                               {"classes", classes},
                               {"arenas", per_arena}};
  write_file_atomic(options.out_dir / "summary.json", json.dump(2) + "\n");
  return summary;
}

}  // namespace rescue
