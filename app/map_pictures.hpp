#pragma once
// Pictures of the mission's maps, drawn off-screen by the same OSMesa renderer as the camera
// (the source study's figures): the 3D metric map (occupied voxels red, observed free floor
// green, unobserved floor grey), the 3D semantic map in the study's colours, the topological
// map and the planned path over it, and the victims (found ones magenta, true ones white
// rings), seen obliquely or from straight above.

#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "engine/image.hpp"
#include "engine/mesh.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/topology.hpp"

namespace rescue {

// Occupied voxels as cubes, coloured by `classes` (SegClass per voxel, the study's colours;
// grey where unlabelled) or, without classes, red; below them a floor tile per column, green
// where the robot's height band (up to band_m above the floor) holds a free voxel, grey where
// the column is unobserved.
Mesh voxel_map_mesh(const OccupancyGrid& grid, const std::vector<std::uint8_t>* classes,
                    double band_m = 0.5);

// Adds the graph: nodes as spheres in their class's colour raised `lift_m` above the surface,
// edges dark grey, the planned path (node indices in order) green and thicker.
void add_topology_mesh(Mesh& mesh, const Topology& topology, const std::vector<int>& path,
                       double lift_m = 0.25);

// Adds victims: found ones (map frame) as magenta markers on a pole, true ones as white rings
// on the floor.
void add_victim_markers(Mesh& mesh, const std::vector<Eigen::Vector3d>& found_m,
                        const std::vector<Eigen::Vector3d>& true_m);

enum class PictureView { oblique, top_down };

// Renders `mesh` of an arena of size_m (floor [0, x] x [0, y]) off-screen: oblique from the
// south-west above, or straight down with north up (width fixed, height from the arena's
// aspect). Throws std::runtime_error if no OpenGL context can be made.
ColorImage render_picture(const Mesh& mesh, const Eigen::Vector2d& size_m, PictureView view,
                          int width = 1280);

}  // namespace rescue
