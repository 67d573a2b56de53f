#include "engine/mesh.hpp"

#include <cmath>

namespace rescue {

namespace {

MeshVertex make_vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, Color color,
                       std::int32_t label) {
  return MeshVertex{{float(p.x()), float(p.y()), float(p.z())},
                    {float(n.x()), float(n.y()), float(n.z())},
                    {color.r, color.g, color.b},
                    label};
}

void add_smooth_triangle(Mesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& na,
                         const Eigen::Vector3d& b, const Eigen::Vector3d& nb,
                         const Eigen::Vector3d& c, const Eigen::Vector3d& nc, Color color,
                         std::int32_t label) {
  mesh.vertices.push_back(make_vertex(a, na, color, label));
  mesh.vertices.push_back(make_vertex(b, nb, color, label));
  mesh.vertices.push_back(make_vertex(c, nc, color, label));
}

// Any unit vector perpendicular to `axis`.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d other =
      std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return axis.cross(other).normalized();
}

}  // namespace

void add_triangle(Mesh& mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& c, Color color, std::int32_t label) {
  const Eigen::Vector3d cross = (b - a).cross(c - a);
  if (cross.norm() < 1e-12) return;  // degenerate (for example a wedge's zero-height edge)
  const Eigen::Vector3d n = cross.normalized();
  add_smooth_triangle(mesh, a, n, b, n, c, n, color, label);
}

void add_box(Mesh& mesh, const Transform& T_mesh_box, const Eigen::Vector3d& half_extents_m,
             Color color, std::int32_t label) {
  const Eigen::Vector3d& h = half_extents_m;
  // Bottom ring then top ring, counter-clockwise seen from above.
  std::vector<Eigen::Vector3d> base, top;
  const double xs[4] = {-1, 1, 1, -1}, ys[4] = {-1, -1, 1, 1};
  for (int i = 0; i < 4; ++i) {
    base.push_back(T_mesh_box * Eigen::Vector3d(xs[i] * h.x(), ys[i] * h.y(), -h.z()));
    top.push_back(T_mesh_box * Eigen::Vector3d(xs[i] * h.x(), ys[i] * h.y(), h.z()));
  }
  add_prism(mesh, base, top, color, label);
}

void add_prism(Mesh& mesh, const std::vector<Eigen::Vector3d>& base,
               const std::vector<Eigen::Vector3d>& top, Color color, std::int32_t label) {
  const size_t n = base.size();
  for (size_t i = 1; i + 1 < n; ++i) {
    add_triangle(mesh, base[0], base[i + 1], base[i], color, label);  // faces down
    add_triangle(mesh, top[0], top[i], top[i + 1], color, label);     // faces up
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    add_triangle(mesh, base[i], base[j], top[j], color, label);
    add_triangle(mesh, base[i], top[j], top[i], color, label);
  }
}

void add_cylinder(Mesh& mesh, const Transform& T_mesh_cylinder, double radius_m,
                  double half_length_m, Color color, std::int32_t label, int segments) {
  const Eigen::Matrix3d R = T_mesh_cylinder.linear();
  const Eigen::Vector3d axis = R.col(2);
  const Eigen::Vector3d bottom_c = T_mesh_cylinder * Eigen::Vector3d(0, 0, -half_length_m);
  const Eigen::Vector3d top_c = T_mesh_cylinder * Eigen::Vector3d(0, 0, half_length_m);
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2.0 * kPi * i / segments, a1 = 2.0 * kPi * (i + 1) / segments;
    const Eigen::Vector3d n0 = R * Eigen::Vector3d(std::cos(a0), std::sin(a0), 0);
    const Eigen::Vector3d n1 = R * Eigen::Vector3d(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3d b0 = bottom_c + radius_m * n0, b1 = bottom_c + radius_m * n1;
    const Eigen::Vector3d t0 = top_c + radius_m * n0, t1 = top_c + radius_m * n1;
    add_smooth_triangle(mesh, b0, n0, b1, n1, t1, n1, color, label);
    add_smooth_triangle(mesh, b0, n0, t1, n1, t0, n0, color, label);
    add_smooth_triangle(mesh, top_c, axis, t0, axis, t1, axis, color, label);
    add_smooth_triangle(mesh, bottom_c, -axis, b1, -axis, b0, -axis, color, label);
  }
}

void add_sphere(Mesh& mesh, const Eigen::Vector3d& centre_m, double radius_m, Color color,
                std::int32_t label, int segments) {
  const int rings = segments / 2 + 1;
  auto point = [&](int ring, int seg) {
    const double theta = kPi * ring / rings;  // from the north pole
    const double phi = 2.0 * kPi * seg / segments;
    return Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                           std::cos(theta));
  };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const Eigen::Vector3d n00 = point(r, s), n01 = point(r, s + 1);
      const Eigen::Vector3d n10 = point(r + 1, s), n11 = point(r + 1, s + 1);
      const auto p = [&](const Eigen::Vector3d& n) -> Eigen::Vector3d {
        return centre_m + radius_m * n;
      };
      if (r > 0) add_smooth_triangle(mesh, p(n00), n00, p(n10), n10, p(n01), n01, color, label);
      if (r + 1 < rings) {
        add_smooth_triangle(mesh, p(n01), n01, p(n10), n10, p(n11), n11, color, label);
      }
    }
  }
}

void add_capsule(Mesh& mesh, const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                 double radius_m, Color color, std::int32_t label, int segments) {
  const Eigen::Vector3d d = b_m - a_m;
  const double length = d.norm();
  if (length > 1e-9) {
    Transform T = Transform::Identity();
    const Eigen::Vector3d z = d / length;
    const Eigen::Vector3d x = perpendicular(z);
    T.linear().col(0) = x;
    T.linear().col(1) = z.cross(x);
    T.linear().col(2) = z;
    T.translation() = 0.5 * (a_m + b_m);
    add_cylinder(mesh, T, radius_m, 0.5 * length, color, label, segments);
  }
  add_sphere(mesh, a_m, radius_m, color, label, segments);
  add_sphere(mesh, b_m, radius_m, color, label, segments);
}

}  // namespace rescue
