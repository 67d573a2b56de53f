#pragma once
// The occupancy grid as an OctoMap .bt file (octovis, RViz), and reading one back.

#include <filesystem>

#include "mapping/occupancy_grid.hpp"

namespace rescue {

// Where a grid voxel goes in the octree: the centre of the octree voxel it maps to. OctoMap's
// voxel boundaries are at multiples of the resolution on every axis; the grid's z boundaries
// are half a voxel lower (so the floor lies mid-voxel), so in the .bt file every voxel sits
// half a voxel (5 cm at 0.1 m) higher than in the grid.
Eigen::Vector3d octree_point_of(const OccupancyGrid& grid, const Eigen::Vector3i& key);

// Writes every known voxel with its log-odds into an octomap::OcTree of the grid's
// resolution at octree_point_of, atomically. Returns the number of occupied voxels written.
size_t write_octomap_bt(const OccupancyGrid& grid, const std::filesystem::path& path);

// Reads a .bt file and counts the keys whose octree_point_of the octree calls occupied.
size_t count_occupied_in_bt(const std::filesystem::path& path, const OccupancyGrid& grid,
                            const std::vector<Eigen::Vector3i>& keys);

}  // namespace rescue
