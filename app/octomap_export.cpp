#include "app/octomap_export.hpp"

#include <cstdio>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include <octomap/OcTree.h>

#include "engine/atomic_file.hpp"

namespace rescue {

namespace {

// Debian's liboctomap is built with its debug prints on ("Writing N nodes ... done." on
// stderr for every file); this keeps them out of the user's terminal while it is alive.
class SilencedStderr {
 public:
  SilencedStderr() : saved_(::dup(STDERR_FILENO)) {
    std::fflush(stderr);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, STDERR_FILENO);
      ::close(null);
    }
  }
  ~SilencedStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  SilencedStderr(const SilencedStderr&) = delete;
  SilencedStderr& operator=(const SilencedStderr&) = delete;

 private:
  int saved_;
};

}  // namespace

Eigen::Vector3d octree_point_of(const OccupancyGrid& grid, const Eigen::Vector3i& key) {
  return grid.centre_of(key) + Eigen::Vector3d(0, 0, 0.5 * grid.spec().resolution_m);
}

size_t write_octomap_bt(const OccupancyGrid& grid, const std::filesystem::path& path) {
  octomap::OcTree tree(grid.spec().resolution_m);
  size_t occupied = 0;
  const Eigen::Vector3i dims = grid.spec().dims;
  for (int z = 0; z < dims.z(); ++z) {
    for (int y = 0; y < dims.y(); ++y) {
      for (int x = 0; x < dims.x(); ++x) {
        const Eigen::Vector3i key(x, y, z);
        const float lo = grid.log_odds(grid.index(key));
        if (std::isnan(lo)) continue;
        const Eigen::Vector3d c = octree_point_of(grid, key);
        tree.setNodeValue(octomap::point3d(float(c.x()), float(c.y()), float(c.z())), lo);
        occupied += grid.state(grid.index(key)) == VoxelState::occupied;
      }
    }
  }
  tree.updateInnerOccupancy();
  std::ostringstream out;
  bool written = false;
  {
    SilencedStderr quiet;
    written = tree.writeBinaryConst(out);
  }
  if (!written) throw std::runtime_error("cannot encode " + path.string());
  write_file_atomic(path, out.str());
  return occupied;
}

size_t count_occupied_in_bt(const std::filesystem::path& path, const OccupancyGrid& grid,
                            const std::vector<Eigen::Vector3i>& keys) {
  octomap::OcTree tree(grid.spec().resolution_m);
  bool read = false;
  {
    SilencedStderr quiet;
    read = tree.readBinary(path.string());
  }
  if (!read) throw std::runtime_error("cannot read " + path.string());
  size_t occupied = 0;
  for (const Eigen::Vector3i& key : keys) {
    const Eigen::Vector3d c = octree_point_of(grid, key);
    const octomap::OcTreeNode* node =
        tree.search(octomap::point3d(float(c.x()), float(c.y()), float(c.z())));
    occupied += node && tree.isNodeOccupied(node);
  }
  return occupied;
}

}  // namespace rescue
