#pragma once
// Off-screen OpenGL renderer (OSMesa, core profile). One pass writes a colour image, metric
// depth along the optical axis and the packed label of every pixel; a depth-only pass is
// cheaper. No window and no display are needed.

#include <memory>
#include <string>

#include "engine/camera_intrinsics.hpp"
#include "engine/image.hpp"
#include "engine/mesh.hpp"
#include "engine/pose.hpp"

namespace rescue {

enum class RenderMode { color_depth_label, depth_only };

struct RenderSettings {
  Eigen::Vector3d light_dir_world{0.35, 0.25, 0.9};  // towards the light; normalised on use
  float ambient = 0.35f;                             // share of light that is not directional
  Rgb8 background{150, 170, 190};
  double near_m = 0.05;
  double far_m = 150.0;
};

struct RenderOutput {
  ColorImage color;   // empty after a depth-only pass
  DepthImage depth;   // metres along the optical axis; 0 where nothing was hit
  LabelImage labels;  // packed labels; 0 where nothing was hit; empty after a depth-only pass
};

class OffscreenRenderer {
 public:
  // Creates the context and targets of width x height pixels; throws std::runtime_error if
  // OSMesa cannot give an OpenGL 3.3 core context.
  OffscreenRenderer(int width, int height, RenderSettings settings = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Uploads a mesh placed at T_world_mesh; returns its id.
  int add_mesh(const Mesh& mesh, const Transform& T_world_mesh = Transform::Identity());
  void set_mesh_pose(int mesh_id, const Transform& T_world_mesh);
  void set_settings(const RenderSettings& settings);

  // Renders the scene seen by a camera at T_world_camera (optical frame: z forward, y down).
  // The intrinsics' size must equal the renderer's. Reuses the buffers in `out`.
  void render(const CameraIntrinsics& intrinsics, const Transform& T_world_camera, RenderMode mode,
              RenderOutput& out);

  int width() const;
  int height() const;
  // The OpenGL renderer and version strings, for logs and benchmarks.
  std::string gl_description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rescue
