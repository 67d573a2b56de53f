#include "app/map_pictures.hpp"

#include <algorithm>
#include <cmath>

#include "app/semantic_mapper.hpp"
#include "engine/offscreen_renderer.hpp"
#include "perception/seg_dataset.hpp"

namespace rescue {

namespace {

Color colour_of(Rgb8 c) {
  return {c.r / 255.0f, c.g / 255.0f, c.b / 255.0f};
}

constexpr Color kOccupied{0.85f, 0.12f, 0.10f};
constexpr Color kFreeFloor{0.30f, 0.70f, 0.30f};
constexpr Color kUnknownFloor{0.55f, 0.55f, 0.55f};
constexpr Color kUnlabelled{0.50f, 0.50f, 0.50f};
constexpr Color kEdge{0.15f, 0.15f, 0.15f};
constexpr Color kPath{0.0f, 0.75f, 0.2f};
constexpr Color kFound{0.9f, 0.1f, 0.8f};
constexpr Color kTrue{1.0f, 1.0f, 1.0f};

// A camera at eye_m looking at target_m with world z up (optical frame: x right, y down,
// z forward).
Transform look_at(const Eigen::Vector3d& eye_m, const Eigen::Vector3d& target_m) {
  const Eigen::Vector3d forward = (target_m - eye_m).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Transform T = Transform::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = down;
  T.linear().col(2) = forward;
  T.translation() = eye_m;
  return T;
}

}  // namespace

Mesh voxel_map_mesh(const OccupancyGrid& grid, const std::vector<std::uint8_t>* classes,
                    double band_m) {
  Mesh mesh;
  const GridSpec& spec = grid.spec();
  const double r = spec.resolution_m;
  // Cubes a little smaller than the voxel, so neighbours' edges stay visible.
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.45 * r);
  const int band = std::max(1, int(std::ceil(band_m / r)));
  for (int y = 0; y < spec.dims.y(); ++y) {
    for (int x = 0; x < spec.dims.x(); ++x) {
      bool free_in_band = false;
      for (int z = 0; z < spec.dims.z(); ++z) {
        const Eigen::Vector3i key(x, y, z);
        const VoxelState state = grid.state(key);
        if (state == VoxelState::free && z < band) free_in_band = true;
        if (state != VoxelState::occupied) continue;
        // Red, darker near the floor, so the floor, ramps and walls read apart.
        const double shade = 0.55 + 0.45 * std::min(1.0, (z + 0.5) * r / 1.2);
        Color c{float(kOccupied.r * shade), float(kOccupied.g * shade), float(kOccupied.b * shade)};
        if (classes) {
          const std::uint8_t cls = (*classes)[grid.index(key)];
          c = cls < kSegClassCount ? colour_of(seg_class_colour(cls)) : kUnlabelled;
        }
        Transform T = Transform::Identity();
        T.translation() = grid.centre_of(key);
        add_box(mesh, T, half, c, 0);
      }
      // The floor tile, just below the lowest voxel's bottom.
      Transform T = Transform::Identity();
      const Eigen::Vector3d corner = spec.origin_m + Eigen::Vector3d(x * r, y * r, 0.0);
      T.translation() = corner + Eigen::Vector3d(0.5 * r, 0.5 * r, -0.01);
      add_box(mesh, T, {0.5 * r, 0.5 * r, 0.005}, free_in_band ? kFreeFloor : kUnknownFloor, 0);
    }
  }
  return mesh;
}

void add_topology_mesh(Mesh& mesh, const Topology& topology, const std::vector<int>& path,
                       double lift_m) {
  const Eigen::Vector3d lift(0, 0, lift_m);
  auto at = [&](int node) { return topology.nodes[size_t(node)].position_m + lift; };
  for (const TopoEdge& e : topology.edges) add_capsule(mesh, at(e.a), at(e.b), 0.03, kEdge, 0, 8);
  for (size_t k = 1; k < path.size(); ++k) {
    add_capsule(mesh, at(path[k - 1]), at(path[k]), 0.06, kPath, 0, 8);
  }
  for (const TopoNode& n : topology.nodes) {
    add_sphere(mesh, n.position_m + lift, 0.12, colour_of(seg_class_colour(n.seg_class)), 0, 10);
  }
}

void add_victim_markers(Mesh& mesh, const std::vector<Eigen::Vector3d>& found_m,
                        const std::vector<Eigen::Vector3d>& true_m) {
  for (const Eigen::Vector3d& p : true_m) {
    Transform T = Transform::Identity();
    T.translation() = Eigen::Vector3d(p.x(), p.y(), 0.02);
    add_cylinder(mesh, T, 0.35, 0.015, kTrue, 0, 20);
  }
  for (const Eigen::Vector3d& p : found_m) {
    const Eigen::Vector3d top(p.x(), p.y(), 1.4);
    add_capsule(mesh, Eigen::Vector3d(p.x(), p.y(), 0.0), top, 0.025, kFound, 0, 8);
    add_sphere(mesh, top, 0.15, kFound, 0, 12);
  }
}

ColorImage render_picture(const Mesh& mesh, const Eigen::Vector2d& size_m, PictureView view,
                          int width) {
  const Eigen::Vector3d centre(0.5 * size_m.x(), 0.5 * size_m.y(), 0.0);
  int height = 0;
  CameraIntrinsics k;
  Transform T_world_camera;
  if (view == PictureView::top_down) {
    // Straight down, north up, a narrow field of view (close to orthographic), the arena
    // filling the width with a margin.
    const double hfov_deg = 20.0;
    const double margin = 1.06;
    height = std::max(64, int(std::lround(width * size_m.y() / size_m.x() / 8.0)) * 8);
    const double half_h = std::tan(0.5 * deg_to_rad(hfov_deg));
    const double vfov_deg = rad_to_deg(2.0 * std::atan(half_h * height / width));
    k = CameraIntrinsics::from_fov(width, height, hfov_deg, vfov_deg);
    const double distance =
        margin * std::max(0.5 * size_m.x() / half_h, 0.5 * size_m.y() / (half_h * height / width));
    T_world_camera = Transform::Identity();
    T_world_camera.linear().col(0) = Eigen::Vector3d::UnitX();
    T_world_camera.linear().col(1) = -Eigen::Vector3d::UnitY();
    T_world_camera.linear().col(2) = -Eigen::Vector3d::UnitZ();
    T_world_camera.translation() = centre + Eigen::Vector3d(0, 0, distance);
  } else {
    // From the south-west, above: far enough that the whole floor is in view.
    height = width * 9 / 16 / 8 * 8;
    const double hfov_deg = 50.0;
    k = CameraIntrinsics::from_fov(
        width, height, hfov_deg,
        rad_to_deg(2.0 * std::atan(std::tan(0.5 * deg_to_rad(hfov_deg)) * height / width)));
    const double extent = std::max(size_m.x(), 1.6 * size_m.y());
    const Eigen::Vector3d eye =
        centre +
        Eigen::Vector3d(-0.15 * size_m.x(), -0.5 * size_m.y() - 0.55 * extent, 0.75 * extent);
    T_world_camera = look_at(eye, centre + Eigen::Vector3d(0, 0.05 * size_m.y(), 0));
  }
  RenderSettings settings;
  settings.background = {235, 238, 242};
  settings.light_dir_world = {-0.3, -0.5, 0.8};
  settings.ambient = 0.45f;
  settings.far_m = 500.0;
  OffscreenRenderer renderer(width, height, settings);
  renderer.add_mesh(mesh);
  RenderOutput out;
  renderer.render(k, T_world_camera, RenderMode::color_depth_label, out);
  return out.color;
}

}  // namespace rescue
