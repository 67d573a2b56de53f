#pragma once
// Triangle meshes for the renderer, built from primitives. Each vertex carries its colour and
// its packed label (labels.hpp), so one mesh can hold many elements of a scene.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/image.hpp"
#include "engine/pose.hpp"

namespace rescue {

struct MeshVertex {
  float position[3];  // metres, in the mesh's frame
  float normal[3];    // unit, in the mesh's frame
  float color[3];     // linear RGB in [0, 1]
  std::int32_t label;
};

struct Mesh {
  std::vector<MeshVertex> vertices;  // three per triangle, counter-clockwise seen from outside
  size_t triangle_count() const { return vertices.size() / 3; }
};

struct Color {
  float r = 1, g = 1, b = 1;
};

// Appends one triangle (counter-clockwise seen from outside) with a flat normal.
void add_triangle(Mesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& c, Color color, std::int32_t label);

// Appends a box of half extents (m) placed at T_mesh_box.
void add_box(Mesh& mesh, const Transform& T_mesh_box, const Eigen::Vector3d& half_extents_m,
             Color color, std::int32_t label);

// Appends a closed cylinder along the local z axis (centred, smooth sides).
void add_cylinder(Mesh& mesh, const Transform& T_mesh_cylinder, double radius_m,
                  double half_length_m, Color color, std::int32_t label, int segments = 16);

// Appends a UV sphere.
void add_sphere(Mesh& mesh, const Eigen::Vector3d& centre_m, double radius_m, Color color,
                std::int32_t label, int segments = 12);

// Appends a capsule between two points (a cylinder with spherical ends).
void add_capsule(Mesh& mesh, const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                 double radius_m, Color color, std::int32_t label, int segments = 12);

// Appends the convex hull of a prism given as the bottom polygon `base` (counter-clockwise seen
// from above) and the top polygon `top` (same vertex order, vertex i above base vertex i).
void add_prism(Mesh& mesh, const std::vector<Eigen::Vector3d>& base,
               const std::vector<Eigen::Vector3d>& top, Color color, std::int32_t label);

}  // namespace rescue
