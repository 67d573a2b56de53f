#include "app/det_dataset_cmd.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "app/image_files.hpp"
#include "app/simulation.hpp"
#include "engine/atomic_file.hpp"
#include "engine/log.hpp"
#include "engine/yaml_fields.hpp"
#include "perception/instance_boxes.hpp"
#include "world/arena_file.hpp"
#include "world/arena_model.hpp"

namespace rescue {

namespace {

constexpr double kClearRadius_m = 0.35;  // the P3-AT's footprint with a margin
constexpr double kMaxGround_m = 0.55;    // higher "ground" is a wall top: no place to stand

// The height of the highest solid top under (x, y) up to kMaxGround_m (0: the floor), by a
// 1 cm scan down through the solids.
double ground_height(const ArenaModel& model, double x, double y) {
  for (double z = kMaxGround_m + 0.005; z > 0.0; z -= 0.01) {
    const Eigen::Vector3d p(x, y, z);
    for (const ArenaSolid& solid : model.solids) {
      if (solid.cls == SemanticClass::floor) continue;
      if (solid_contains(solid, p)) return z;
    }
  }
  return 0.0;
}

// A place the robot could stand: inside the arena, flat ground under its footprint, no victim
// within reach. Returns the ground height, or a negative number.
double free_place(const ArenaModel& model, const Eigen::Vector2d& at) {
  const Eigen::Vector2d size = model.arena.size_m;
  if (at.x() < kClearRadius_m || at.y() < kClearRadius_m || at.x() > size.x() - kClearRadius_m ||
      at.y() > size.y() - kClearRadius_m) {
    return -1;
  }
  for (const VictimTruth& v : model.victims) {
    const Eigen::Vector3d centre = v.figure.T_world_figure * v.figure.box_centre_m;
    const double reach = v.figure.box_half_extents_m.head<2>().norm();
    if ((centre.head<2>() - at).norm() < kClearRadius_m + reach) return -1;
  }
  const double ground = ground_height(model, at.x(), at.y());
  if (ground >= kMaxGround_m) return -1;
  for (int k = 0; k < 8; ++k) {
    const double a = k * kPi / 4;
    const Eigen::Vector2d p = at + kClearRadius_m * Eigen::Vector2d(std::cos(a), std::sin(a));
    if (std::abs(ground_height(model, p.x(), p.y()) - ground) > 0.015) return -1;
  }
  return ground;
}

std::vector<float> box_json(const Box2& b) {
  return {b.x0, b.y0, b.x1, b.y1};
}

Box2 scaled(const Box2& b, float s) {
  return {b.x0 * s, b.y0 * s, b.x1 * s, b.y1 * s};
}

}  // namespace

void render_victim_views(const Arena& arena, const RobotParams& robot,
                         const VictimViewOptions& options,
                         const std::function<void(const VictimView&)>& on_view) {
  // The chassis' height over the floor as the simulation rests it at the start.
  SimulationOptions sim_options;
  sim_options.camera_enabled = false;
  const ArenaModel model = compile_arena(arena);
  double body_height_m = 0;
  {
    Simulation sim(arena, robot, sim_options);
    body_height_m = sim.robot().T_world_body().translation().z() -
                    ground_height(model, arena.robot.at_m.x(), arena.robot.at_m.y());
  }
  OffscreenRenderer renderer(robot.camera.width, robot.camera.height);
  renderer.add_mesh(build_arena_mesh(model));
  Rng rng(derive_seed(options.seed, ("victim-views/" + arena.name).c_str()));
  RgbdCamera camera(robot.camera, rng.split());
  const RenderSettings default_light;
  VictimView view;
  for (int k = 0; k < options.views; ++k) {
    Eigen::Vector2d at;
    double ground = -1;
    for (int attempt = 0; attempt < 2000 && ground < 0; ++attempt) {
      at = Eigen::Vector2d(rng.uniform() * arena.size_m.x(), rng.uniform() * arena.size_m.y());
      ground = free_place(model, at);
    }
    if (ground < 0) {
      throw ConfigError(arena.name + ": no free floor place for the camera found in 2000 tries");
    }
    double yaw = (2 * rng.uniform() - 1) * kPi;
    if (rng.uniform() < options.aim_share) {
      std::vector<const VictimTruth*> near;
      for (const VictimTruth& v : model.victims) {
        if ((v.position_m.head<2>() - at).norm() < options.aim_range_m) near.push_back(&v);
      }
      if (!near.empty()) {
        const VictimTruth& v =
            *near[std::min(near.size() - 1, size_t(rng.uniform() * double(near.size())))];
        const Eigen::Vector2d d = v.position_m.head<2>() - at;
        yaw = std::atan2(d.y(), d.x()) + deg_to_rad(50.0 * (rng.uniform() - 0.5));
      }
    }
    const double pitch = deg_to_rad(std::clamp(2.0 * rng.normal(), -5.0, 5.0));
    const double roll = deg_to_rad(std::clamp(1.5 * rng.normal(), -4.0, 4.0));
    RenderSettings light = default_light;
    if (options.vary_light) {
      const double azimuth = 2 * kPi * rng.uniform();
      const double elevation = deg_to_rad(25.0 + 60.0 * rng.uniform());
      light.light_dir_world =
          Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                          std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      light.ambient = float(0.2 + 0.3 * rng.uniform());
    }
    renderer.set_settings(light);
    const Transform T_world_body =
        make_transform(Eigen::Vector3d(at.x(), at.y(), ground + body_height_m), roll, pitch, yaw);
    camera.capture(renderer, T_world_body, 0.0, RenderMode::color_depth_label, view.frame);
    view.truth = {};
    view.instances.clear();
    view.victim_index.clear();
    for (const InstanceBox& b : instance_boxes(view.frame.labels, SemanticClass::victim, 1)) {
      const Box2 box{float(b.u_min), float(b.v_min), float(b.u_max + 1), float(b.v_max + 1)};
      if (b.pixels < options.min_pixels) {
        view.truth.ignored.push_back(box);
        continue;
      }
      view.truth.boxes.push_back(box);
      view.instances.push_back(b.instance);
      const auto it = std::find_if(model.victims.begin(), model.victims.end(),
                                   [&](const VictimTruth& v) { return v.instance == b.instance; });
      view.victim_index.push_back(it != model.victims.end() ? it->victim_index : -1);
    }
    on_view(view);
  }
}

VictimDatasetSummary write_victim_dataset(const VictimDatasetOptions& options) {
  std::vector<Arena> arenas;
  for (const auto& path : options.arenas) arenas.push_back(load_arena_file(path));
  const RobotParams robot = load_robot_params(options.robot_path);
  std::filesystem::create_directories(options.out_dir / "images");
  VictimDatasetSummary summary;
  nlohmann::json images = nlohmann::json::array();
  nlohmann::json per_arena = nlohmann::json::array();
  for (const Arena& arena : arenas) {
    int k = 0;
    size_t boxes = 0;
    render_victim_views(arena, robot, options.views, [&](const VictimView& view) {
      char name[64];
      std::snprintf(name, sizeof name, "%04d.png", k++);
      const std::string file = "images/" + arena.name + "_" + name;
      write_color_png(options.out_dir / file, downscale_half(view.frame.color));
      nlohmann::json b = nlohmann::json::array(), ignored = nlohmann::json::array();
      for (const Box2& box : view.truth.boxes) b.push_back(box_json(scaled(box, 0.5f)));
      for (const Box2& box : view.truth.ignored) ignored.push_back(box_json(scaled(box, 0.5f)));
      images.push_back({{"file", file}, {"arena", arena.name}, {"boxes", b}, {"ignored", ignored}});
      boxes += view.truth.boxes.size();
      summary.boxes += view.truth.boxes.size();
      summary.ignored += view.truth.ignored.size();
      summary.images_with_victims += !view.truth.boxes.empty();
      ++summary.images;
    });
    per_arena.push_back({{"arena", arena.name}, {"images", k}, {"boxes", boxes}});
    log_info("dataset --victims: " + arena.name + ": " + std::to_string(k) + " images, " +
             std::to_string(boxes) + " victim boxes");
    ++summary.arenas;
  }
  const nlohmann::json json = {{"format", "rescue-victims/1"},
                               {"width", robot.camera.width / 2},
                               {"height", robot.camera.height / 2},
                               {"seed", options.views.seed},
                               {"views_per_arena", options.views.views},
                               {"min_pixels_full_resolution", options.views.min_pixels},
                               {"images_with_victims", summary.images_with_victims},
                               {"boxes", summary.boxes},
                               {"ignored", summary.ignored},
                               {"arenas", per_arena},
                               {"images", images}};
  write_file_atomic(options.out_dir / "labels.json", json.dump(1) + "\n");
  return summary;
}

namespace {

Box2 read_box(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4 ||
      !std::all_of(j.begin(), j.end(), [](const nlohmann::json& x) { return x.is_number(); })) {
    throw ConfigError(where + ": expected a box [x0, y0, x1, y1] of numbers");
  }
  const Box2 box{j[0].get<float>(), j[1].get<float>(), j[2].get<float>(), j[3].get<float>()};
  if (!(box.x1 > box.x0 && box.y1 > box.y0))
    throw ConfigError(where + ": expected x1 > x0 and y1 > y0");
  return box;
}

}  // namespace

std::vector<VictimSample> load_victim_dataset(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "labels.json";
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open it (not a victim data set folder?)");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!json.is_object() || json.value("format", "") != "rescue-victims/1")
    throw ConfigError(path.string() + ": format: expected rescue-victims/1");
  if (!json.contains("images") || !json["images"].is_array())
    throw ConfigError(path.string() + ": images: expected a list");
  std::vector<VictimSample> samples;
  for (size_t i = 0; i < json["images"].size(); ++i) {
    const nlohmann::json& image = json["images"][i];
    const std::string where = path.string() + ": images[" + std::to_string(i) + "]";
    if (!image.is_object() || !image.contains("file") || !image["file"].is_string())
      throw ConfigError(where + ": expected an object with a file name");
    VictimSample sample;
    sample.image = std::filesystem::absolute(dir / image["file"].get<std::string>());
    sample.arena = image.value("arena", "");
    for (const char* key : {"boxes", "ignored"}) {
      const nlohmann::json list = image.value(key, nlohmann::json::array());
      if (!list.is_array()) throw ConfigError(where + "." + key + ": expected a list of boxes");
      for (size_t b = 0; b < list.size(); ++b) {
        const Box2 box = read_box(list[b], where + "." + key + "[" + std::to_string(b) + "]");
        (std::string(key) == "boxes" ? sample.truth.boxes : sample.truth.ignored).push_back(box);
      }
    }
    samples.push_back(std::move(sample));
  }
  return samples;
}

}  // namespace rescue
