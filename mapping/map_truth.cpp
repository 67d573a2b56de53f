#include "mapping/map_truth.hpp"

#include <algorithm>
#include <cmath>

namespace rescue {

TruthVoxels voxelise_truth(const Mesh& mesh, const GridSpec& spec,
                           const std::vector<TruthSolid>& solids) {
  TruthVoxels truth;
  truth.flags.assign(spec.voxel_count(), 0);
  const double spacing = 0.25 * spec.resolution_m;
  const auto index_of = [&](const Eigen::Vector3d& p, size_t& index) {
    const Eigen::Vector3d v = (p - spec.origin_m) / spec.resolution_m;
    const Eigen::Vector3i k(int(std::floor(v.x())), int(std::floor(v.y())), int(std::floor(v.z())));
    if ((k.array() < 0).any() || (k.array() >= spec.dims.array()).any()) return false;
    index = (size_t(k.z()) * spec.dims.y() + k.y()) * spec.dims.x() + k.x();
    return true;
  };
  for (size_t t = 0; t + 2 < mesh.vertices.size(); t += 3) {
    const auto vec = [&](size_t i) {
      const float* p = mesh.vertices[i].position;
      return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    const Eigen::Vector3d a = vec(t), b = vec(t + 1), c = vec(t + 2);
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, int(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        size_t index = 0;
        if (index_of(p, index) && !(truth.flags[index] & TruthVoxels::kSurface)) {
          truth.flags[index] |= TruthVoxels::kSurface;
          ++truth.surface_count;
        }
      }
    }
  }
  // A voxel is solid when its centre lies strictly inside the solids' union: the centre and the
  // six points 1 mm from it along the axes are all inside (a centre on a face or edge, as in
  // grid-aligned walls, leaves the voxel at most half solid: a surface voxel, not a solid one).
  constexpr double kProbe = 1e-3;
  const Eigen::Vector3d probes[7] = {{0, 0, 0},      {kProbe, 0, 0},  {-kProbe, 0, 0},
                                     {0, kProbe, 0}, {0, -kProbe, 0}, {0, 0, kProbe},
                                     {0, 0, -kProbe}};
  constexpr std::uint8_t kAllProbes = 0x7f;
  std::vector<std::uint8_t> inside(truth.flags.size(), 0);  // probe bits inside some solid
  for (const TruthSolid& solid : solids) {
    // Voxels whose centre can lie in the bounds: centre = origin + res * (k + 0.5).
    const Eigen::Vector3d lo = (solid.min_m - spec.origin_m) / spec.resolution_m;
    const Eigen::Vector3d hi = (solid.max_m - spec.origin_m) / spec.resolution_m;
    Eigen::Vector3i k0, k1;
    for (int a = 0; a < 3; ++a) {
      k0[a] = std::max(0, int(std::ceil(lo[a] - 0.5)));
      k1[a] = std::min(spec.dims[a] - 1, int(std::floor(hi[a] - 0.5)));
    }
    for (int z = k0.z(); z <= k1.z(); ++z) {
      for (int y = k0.y(); y <= k1.y(); ++y) {
        for (int x = k0.x(); x <= k1.x(); ++x) {
          const Eigen::Vector3d centre =
              spec.origin_m + spec.resolution_m * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
          std::uint8_t& bits = inside[(size_t(z) * spec.dims.y() + y) * spec.dims.x() + x];
          for (int p = 0; p < 7; ++p) {
            if (solid.contains(centre + probes[p])) bits |= std::uint8_t(1u << p);
          }
        }
      }
    }
  }
  for (size_t i = 0; i < inside.size(); ++i) {
    if (inside[i] == kAllProbes) truth.flags[i] |= TruthVoxels::kSolid;
  }
  return truth;
}

MapScore score_map(const OccupancyGrid& grid, const TruthVoxels& truth) {
  MapScore score;
  size_t occupied_true = 0, surface_observed = 0, surface_occupied = 0;
  for (size_t i = 0; i < truth.flags.size(); ++i) {
    const VoxelState state = grid.state(i);
    const bool surface = truth.flags[i] & TruthVoxels::kSurface;
    const bool truly_occupied = truth.flags[i] != 0;
    switch (state) {
      case VoxelState::occupied:
        ++score.voxels.occupied;
        occupied_true += truly_occupied;
        break;
      case VoxelState::free:
        ++score.voxels.free;
        score.occupied_called_free += (truth.flags[i] & TruthVoxels::kSolid) != 0;
        score.surface_called_free += surface;
        break;
      case VoxelState::unknown:
        ++score.voxels.unknown;
        break;
    }
    if (surface && state != VoxelState::unknown) {
      ++surface_observed;
      surface_occupied += state == VoxelState::occupied;
    }
  }
  score.occupied_precision =
      score.voxels.occupied ? double(occupied_true) / double(score.voxels.occupied) : 0.0;
  score.occupied_recall =
      surface_observed ? double(surface_occupied) / double(surface_observed) : 0.0;
  score.surface_coverage =
      truth.surface_count ? double(surface_observed) / double(truth.surface_count) : 0.0;
  return score;
}

ColorImage top_down_view(const OccupancyGrid& grid, int scale, double floor_z_m) {
  const Eigen::Vector3i dims = grid.spec().dims;
  ColorImage image(dims.x() * scale, dims.y() * scale, Rgb8{128, 128, 128});
  int first_z = 0;
  while (first_z < dims.z() &&
         grid.centre_of({0, 0, first_z}).z() < floor_z_m + 0.5 * grid.spec().resolution_m) {
    ++first_z;
  }
  for (int y = 0; y < dims.y(); ++y) {
    for (int x = 0; x < dims.x(); ++x) {
      bool known = false, occupied = false;
      for (int z = 0; z < dims.z() && !occupied; ++z) {
        const VoxelState s = grid.state(Eigen::Vector3i(x, y, z));
        known |= s != VoxelState::unknown;
        occupied |= z >= first_z && s == VoxelState::occupied;
      }
      const Rgb8 color = occupied ? Rgb8{210, 40, 40}
                         : known  ? Rgb8{60, 180, 75}
                                  : Rgb8{128, 128, 128};
      for (int dy = 0; dy < scale; ++dy) {
        for (int dx = 0; dx < scale; ++dx) {
          image.at(x * scale + dx, (dims.y() - 1 - y) * scale + dy) = color;
        }
      }
    }
  }
  return image;
}

}  // namespace rescue
