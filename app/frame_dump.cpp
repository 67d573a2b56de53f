#include "app/frame_dump.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

#include "app/image_files.hpp"
#include "app/simulation.hpp"
#include "engine/atomic_file.hpp"
#include "mapping/point_cloud.hpp"
#include "perception/instance_boxes.hpp"
#include "world/arena_file.hpp"

namespace rescue {

namespace {

constexpr int kMinVictimPixels = 50;

std::string numbered(const char* stem, std::int64_t index, const char* extension) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06lld.%s", stem, static_cast<long long>(index), extension);
  return name;
}

nlohmann::json transform_json(const Transform& T) {
  const Eigen::Quaterniond q(T.linear());
  return {{"xyz_m", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"quat_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace

int dump_frames(const FrameDumpOptions& options) {
  if (options.every < 1) throw std::invalid_argument("--every must be at least 1");
  const Arena arena = load_arena_file(options.arena_path);
  const RobotParams robot = load_robot_params(options.robot_path);
  SimulationOptions sim_options;
  sim_options.seed = options.seed;
  Simulation sim(arena, robot, sim_options);

  const std::filesystem::path& dir = options.out_dir;
  const CameraIntrinsics& k = sim.camera().intrinsics();
  nlohmann::json index;
  index["arena"] = arena.name;
  index["seed"] = options.seed;
  index["intrinsics"] = {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
                         {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
  index["depth_png_unit_m"] = 0.001;
  index["label_classes"] = nlohmann::json::array();
  for (int c = 0; c < kSemanticClassCount; ++c) {
    index["label_classes"].push_back(std::string(class_name(static_cast<SemanticClass>(c))));
  }
  index["frames"] = nlohmann::json::array();
  int written = 0;
  bool enough = false;
  PointCloud cloud;
  sim.set_frame_callback([&](const CameraFrame& frame) {
    if (enough || frame.index % options.every != 0) return;
    const std::int64_t n = frame.index;
    write_color_png(dir / numbered("color", n, "png"), frame.color);
    write_depth_png(dir / numbered("depth", n, "png"), frame.depth);
    write_depth_preview_png(dir / numbered("depth_preview", n, "png"), frame.depth,
                            robot.camera.min_range_m, robot.camera.max_range_m);
    write_class_png(dir / numbered("class", n, "png"), frame.labels);
    write_instance_png(dir / numbered("instance", n, "png"), frame.labels);
    nlohmann::json entry = {{"index", n},
                            {"time_s", frame.time_s},
                            {"T_world_camera", transform_json(frame.T_world_camera)},
                            {"victims", nlohmann::json::array()}};
    for (const InstanceBox& box :
         instance_boxes(frame.labels, SemanticClass::victim, kMinVictimPixels)) {
      entry["victims"].push_back({{"instance", box.instance},
                                  {"box_uv", {box.u_min, box.v_min, box.u_max, box.v_max}},
                                  {"pixels", box.pixels}});
    }
    if (options.write_ply) {
      depth_to_world_points(frame.depth, k, frame.T_world_camera, 1, &frame.labels, cloud);
      write_ply(dir / numbered("cloud", n, "ply"), cloud);
    }
    index["frames"].push_back(entry);
    ++written;
    enough = options.max_frames > 0 && written >= options.max_frames;
    if (enough) sim.request_stop();
  });
  sim.run(sim.route_time_budget_s());
  write_file_atomic(dir / "frames.json", index.dump(1) + "\n");
  return written;
}

}  // namespace rescue
