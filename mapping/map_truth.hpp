#pragma once
// Ground truth for the occupancy grid: which voxels hold a true surface or lie inside a solid,
// and the map's scores against them.

#include <cstdint>
#include <functional>
#include <vector>

#include "engine/mesh.hpp"
#include "mapping/occupancy_grid.hpp"

namespace rescue {

struct TruthVoxels {
  static constexpr std::uint8_t kSurface = 1;  // a true surface passes through the voxel
  static constexpr std::uint8_t kSolid = 2;    // the voxel's centre lies strictly inside a solid
  std::vector<std::uint8_t> flags;             // one per voxel of the grid
  size_t surface_count = 0;
};

// A true solid for voxelisation: its axis-aligned bounds (world, m) and a containment test.
struct TruthSolid {
  Eigen::Vector3d min_m, max_m;
  std::function<bool(const Eigen::Vector3d&)> contains;
};

// Marks the voxels the mesh's triangles pass through (sampled at a quarter voxel), and the
// voxels whose centre lies strictly inside the solids' union (not on a face or edge; only
// centres within each solid's bounds are tested).
TruthVoxels voxelise_truth(const Mesh& mesh, const GridSpec& spec,
                           const std::vector<TruthSolid>& solids);

struct MapScore {
  VoxelCounts voxels;
  double occupied_precision = 0;  // occupied voxels that hold a true surface or solid
  double occupied_recall = 0;     // observed true surface voxels called occupied
  // Voxels whose centre lies strictly inside a true solid (more than about half solid), called
  // free.
  size_t occupied_called_free = 0;
  // Voxels a true surface passes through, called free: stricter, since a surface can cut a
  // voxel's corner and leave it mostly air that rays rightly cross.
  size_t surface_called_free = 0;
  double surface_coverage = 0;  // true surface voxels observed (not unknown), of all of them
};

MapScore score_map(const OccupancyGrid& grid, const TruthVoxels& truth);

// Top-down view: a pixel per voxel column (`scale` pixels per voxel; row 0 is the grid's
// largest y), in the study's colours: red where a voxel above the floor layer is occupied
// (walls, ramps, victims), green where the column is known and nothing above the floor is
// occupied, grey where it is unknown. The floor layer (voxel centres below floor_z_m + one
// voxel) is left out, or the whole floor would be red.
ColorImage top_down_view(const OccupancyGrid& grid, int scale, double floor_z_m = 0.0);

}  // namespace rescue
