// The occupancy grid: exact ray traversal, the frame update, files, and bad input.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "engine/hash.hpp"
#include "mapping/depth_row.hpp"
#include "mapping/occupancy_grid.hpp"

namespace rescue {
namespace {

using Keys = std::vector<Eigen::Vector3i>;

Keys dda(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Keys keys;
  traverse_voxels(a, b, [&](const Eigen::Vector3i& k) {
    keys.push_back(k);
    return true;
  });
  return keys;
}

// Brute force: every voxel in the segment's bounding box whose open interior the segment
// crosses for a positive length, ordered by where the segment enters it.
Keys brute_force(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  std::vector<std::pair<double, Eigen::Vector3i>> hits;
  const Eigen::Vector3i lo = a.cwiseMin(b).array().floor().cast<int>();
  const Eigen::Vector3i hi = a.cwiseMax(b).array().floor().cast<int>();
  const Eigen::Vector3d d = b - a;
  for (int x = lo.x(); x <= hi.x(); ++x) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int z = lo.z(); z <= hi.z(); ++z) {
        double t0 = 0.0, t1 = 1.0;
        const Eigen::Vector3i k(x, y, z);
        bool inside = true;
        for (int axis = 0; axis < 3 && inside; ++axis) {
          const double lo_a = k[axis], hi_a = k[axis] + 1.0;
          if (d[axis] == 0.0) {
            inside = a[axis] >= lo_a && a[axis] < hi_a;
          } else {
            double ta = (lo_a - a[axis]) / d[axis], tb = (hi_a - a[axis]) / d[axis];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
          }
        }
        // A zero-length segment lies in the voxel that holds it.
        const bool holds_start = (a.array().floor().cast<int>() == k.array()).all();
        if (inside && (t1 - t0 > 1e-9 || holds_start)) hits.push_back({holds_start ? -1.0 : t0, k});
      }
    }
  }
  std::sort(hits.begin(), hits.end(),
            [](const auto& p, const auto& q) { return p.first < q.first; });
  Keys keys;
  for (const auto& h : hits) keys.push_back(h.second);
  return keys;
}

TEST(VoxelTraversal, MatchesBruteForceOnRandomRays) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> coord(-6.0, 6.0);
  int compared = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d a(coord(rng), coord(rng), coord(rng));
    const Eigen::Vector3d b(coord(rng), coord(rng), coord(rng));
    ASSERT_EQ(dda(a, b), brute_force(a, b)) << "ray " << i;
    ++compared;
  }
  EXPECT_EQ(compared, 5000);
}

TEST(VoxelTraversal, AxisRaysCornersAndZeroLength) {
  // Along an axis.
  EXPECT_EQ(dda({0.5, 0.5, 0.5}, {3.5, 0.5, 0.5}),
            (Keys{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}));
  EXPECT_EQ(dda({0.5, 2.5, 0.5}, {0.5, -0.5, 0.5}),
            (Keys{{0, 2, 0}, {0, 1, 0}, {0, 0, 0}, {0, -1, 0}}));
  // Through voxel corners: a diagonal steps every axis at once, touching no side voxel.
  EXPECT_EQ(dda({0.5, 0.5, 0.5}, {2.5, 2.5, 2.5}), (Keys{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}));
  EXPECT_EQ(dda({0.5, 0.5, 0.5}, {2.5, 2.5, 2.5}), brute_force({0.5, 0.5, 0.5}, {2.5, 2.5, 2.5}));
  // Through an edge in 2D.
  EXPECT_EQ(dda({0.5, 0.5, 0.2}, {1.5, 1.5, 0.2}), (Keys{{0, 0, 0}, {1, 1, 0}}));
  // Zero length: the voxel that holds it.
  EXPECT_EQ(dda({1.25, -0.5, 3.75}, {1.25, -0.5, 3.75}), (Keys{{1, -1, 3}}));
  // Starting exactly on a boundary belongs to the voxel above it.
  EXPECT_EQ(dda({1.0, 0.5, 0.5}, {2.5, 0.5, 0.5}), (Keys{{1, 0, 0}, {2, 0, 0}}));
}

GridSpec room_spec() {
  GridSpec spec;
  spec.origin_m = {0.0, -2.0, -0.05};
  spec.resolution_m = 0.1;
  spec.dims = {40, 40, 20};
  return spec;
}

// A camera at (0.05, 0.05, 0.95) looking along +x at a wall whose face is at x = 2.05.
// The vectorised per-pixel stage (AVX2 where the CPU has it, and the four-lane fallback)
// against the one-pixel-at-a-time definition: every code and every count identical, on rows of
// widths that are and are not multiples of the vector width, with every kind of bad depth.
TEST(RowVoxelCodes, VectorisedVersionsMatchTheReferenceExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), depth(0.0f, 5.0f);
  const float bad[] = {0.0f, -1.0f, std::nanf(""), INFINITY, -INFINITY, 1e30f, 1e-30f};
  RowCounts total;
  int beyond_in = 0, beyond_out = 0;  // far points inside and outside the grid
  for (int trial = 0; trial < 400; ++trial) {
    const int width = 1 + int(rng() % 700);
    RowRays r;
    r.ax = 0.01f * unit(rng), r.ay = 0.01f * unit(rng), r.az = 0.01f * unit(rng);
    r.bx = 3 * unit(rng), r.by = 3 * unit(rng), r.bz = 3 * unit(rng);
    r.tx = 30 + 10 * unit(rng), r.ty = 20 + 10 * unit(rng), r.tz = 5 + 3 * unit(rng);
    r.rx0 = unit(rng), r.inv_fx = 0.002f, r.ry_sq_plus_1 = 1.0f + 0.3f * std::abs(unit(rng));
    r.max_range_sq = 3.5f * 3.5f;
    r.dims_x = 60, r.dims_y = 40, r.dims_z = 12, r.stride_y = 60, r.stride_z = 60 * 40;
    r.voxel_count = 60 * 40 * 12;
    std::vector<float> row(static_cast<size_t>(width));
    for (float& z : row) z = rng() % 10 == 0 ? bad[rng() % std::size(bad)] : depth(rng);
    std::vector<std::int32_t> expected(row.size()), got(row.size()), portable(row.size());
    const RowCounts expected_counts =
        row_voxel_codes_reference(r, row.data(), width, expected.data());
    EXPECT_EQ(row_voxel_codes(r, row.data(), width, got.data()), expected_counts);
    EXPECT_EQ(row_voxel_codes_portable(r, row.data(), width, portable.data()), expected_counts);
    ASSERT_EQ(got, expected) << "trial " << trial;
    ASSERT_EQ(portable, expected) << "trial " << trial;
    total.invalid += expected_counts.invalid, total.outside += expected_counts.outside;
    total.beyond += expected_counts.beyond;
    for (const std::int32_t code : expected) {
      if (code <= kCodeBeyond) ++(kCodeBeyond - code < r.voxel_count ? beyond_in : beyond_out);
    }
  }
  // The rows exercised every code.
  EXPECT_GT(total.invalid, 1000);
  EXPECT_GT(total.outside, 1000);
  EXPECT_GT(total.beyond, 1000);
  EXPECT_GT(beyond_in, 100);
  EXPECT_GT(beyond_out, 100);
}

TEST(OccupancyGrid, AWallFrameMarksExactlyTheExpectedVoxels) {
  OccupancyGrid grid(room_spec(), OccupancyParams{});
  const CameraIntrinsics k = CameraIntrinsics::from_fov(64, 48, 58, 45);
  Transform T = Transform::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z along world +x
  T.translation() = Eigen::Vector3d(0.05, 0.05, 0.95);
  DepthImage depth(64, 48, 2.0f);  // the face at x = 0.05 + 2.0
  InsertParams params;
  params.free_range_m = 0.0;
  params.surface_margin_m = 0.0;
  params.clear_radius_voxels = 1.0;  // OctoMap's clearing, so the expectation is exact
  const InsertStats stats = grid.insert_depth(depth, k, T, params);
  EXPECT_EQ(stats.points, 64u * 48u);
  EXPECT_EQ(stats.skipped_invalid, 0u);
  // Every endpoint lies in the voxel layer x in [2.0, 2.1): index 20.
  for (int z = 0; z < 20; ++z) {
    for (int y = 0; y < 40; ++y) {
      for (int x = 0; x < 40; ++x) {
        const VoxelState s = grid.state(Eigen::Vector3i(x, y, z));
        if (s == VoxelState::occupied) {
          EXPECT_EQ(x, 20) << y << " " << z;
        }
        if (x >= 20) {
          EXPECT_NE(s, VoxelState::free) << "free at or behind the wall";
        }
      }
    }
  }
  // The occupied patch spans the field of view at 2 m: +-1.109 m across, +-0.828 m up/down.
  const VoxelCounts counts = grid.counts();
  EXPECT_EQ(counts.occupied, stats.endpoint_voxels);
  const Eigen::Vector3i centre = grid.key_of({2.05, 0.05, 0.95});
  EXPECT_EQ(grid.state(centre), VoxelState::occupied);
  EXPECT_EQ(grid.state(grid.key_of({2.05, 0.05 + 1.05, 0.95})), VoxelState::occupied);
  EXPECT_EQ(grid.state(grid.key_of({2.05, 0.05 + 1.25, 0.95})), VoxelState::unknown);
  EXPECT_EQ(grid.state(grid.key_of({2.05, 0.05, 0.95 + 0.75})), VoxelState::occupied);
  EXPECT_EQ(grid.state(grid.key_of({2.05, 0.05, 0.95 + 0.95})), VoxelState::unknown);
  // The space between camera and wall on the optical axis is free, the camera's voxel too.
  for (int x = 0; x < 20; ++x) EXPECT_EQ(grid.state(Eigen::Vector3i(x, 20, 10)), VoxelState::free);
}

TEST(OccupancyGrid, OccupiedWinsWithinAFrameAndLogOddsFollowOctoMap) {
  OccupancyGrid grid(room_spec(), OccupancyParams{});
  InsertParams params;
  params.free_range_m = 0.0;
  params.surface_margin_m = 0.0;
  params.clear_radius_voxels = 1.0;
  const Eigen::Vector3d origin(0.05, 0.05, 1.0);
  // Points at voxel centres (z = 1.0 is a centre; 0.95 would be a boundary). The second
  // point's ray passes through the first point's voxel.
  const std::vector<Eigen::Vector3f> points = {{1.05f, 0.05f, 1.0f}, {2.05f, 0.05f, 1.0f}};
  const InsertStats stats = grid.insert_points(points, origin, params);
  ASSERT_EQ(stats.endpoint_voxels, 2u)
      << stats.points << " " << stats.skipped_beyond_range << " " << stats.skipped_outside_grid;
  const size_t near = grid.index(grid.key_of({1.05, 0.05, 1.0}));
  EXPECT_EQ(grid.state(near), VoxelState::occupied);
  EXPECT_NEAR(grid.log_odds(near), std::log(0.7 / 0.3), 1e-6);
  const size_t between = grid.index(grid.key_of({0.55, 0.05, 1.0}));
  EXPECT_NEAR(grid.log_odds(between), std::log(0.4 / 0.6), 1e-6);
  // Clamping: many misses stop at logodds(0.1192), many hits at logodds(0.971).
  for (int i = 0; i < 30; ++i) grid.insert_points({{1.55f, 0.05f, 1.0f}}, origin, params);
  EXPECT_NEAR(grid.log_odds(between), std::log(0.1192 / 0.8808), 1e-5);
  const size_t hit = grid.index(grid.key_of({1.55, 0.05, 1.0}));
  EXPECT_NEAR(grid.log_odds(hit), std::log(0.971 / 0.029), 1e-5);
}

TEST(OccupancyGrid, BadPointsAreSkippedAndCounted) {
  OccupancyGrid grid(room_spec(), OccupancyParams{});
  InsertParams params;
  params.max_range_m = 3.5;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> points = {{nan, 0, 0},
                                               {1.0f, 0.0f, 0.5f},
                                               {10.0f, 0.0f, 0.5f},
                                               {1.0f, 0.0f, 1e30f},
                                               {1.0f, 2.5f, 0.5f}};
  const InsertStats stats = grid.insert_points(points, {0.05, 0.05, 0.5}, params);
  EXPECT_EQ(stats.skipped_invalid, 1u);
  EXPECT_EQ(stats.skipped_beyond_range, 2u);  // 10 m away, 1e30 m away
  EXPECT_EQ(stats.skipped_outside_grid, 1u);  // y = 5 lies beyond the grid's 2 m
  EXPECT_EQ(stats.endpoint_voxels, 1u);
  // A cut ray still clears space up to the cut (within the free range).
  EXPECT_EQ(grid.state(grid.key_of({1.5, 0.05, 0.5})), VoxelState::free);
  DepthImage depth(4, 4, 0.0f);
  depth.at(1, 1) = nan;
  depth.at(2, 2) = -1.0f;
  depth.at(3, 3) = std::numeric_limits<float>::infinity();
  const InsertStats image_stats = grid.insert_depth(depth, CameraIntrinsics::from_fov(4, 4, 58, 45),
                                                    Transform::Identity(), params);
  EXPECT_EQ(image_stats.skipped_invalid, 16u);
}

TEST(OccupancyGrid, RefusesAGridOverTheMemoryBudget) {
  GridSpec huge;
  huge.resolution_m = 0.01;
  huge.dims = {5200, 1500, 240};
  try {
    OccupancyGrid grid(huge, OccupancyParams{}, size_t(1) << 30);
    FAIL() << "allocated";
  } catch (const GridError& e) {
    EXPECT_NE(std::string(e.what()).find("over the memory budget of 1024.0 MB"), std::string::npos)
        << e.what();
  }
}

TEST(OccupancyGrid, SaveLoadRoundTripsAndBadFilesAreRefused) {
  OccupancyGrid grid(room_spec(), OccupancyParams{});
  grid.insert_points({{1.05f, 0.05f, 0.95f}, {2.05f, 0.5f, 0.5f}}, {0.05, 0.05, 0.95},
                     InsertParams{});
  const auto dir = std::filesystem::temp_directory_path() / "rescue_grid_test";
  std::filesystem::create_directories(dir);
  grid.save(dir / "g.grid");
  const OccupancyGrid loaded = OccupancyGrid::load(dir / "g.grid");
  EXPECT_EQ(loaded.spec(), grid.spec());
  EXPECT_EQ(loaded.frames_inserted(), 1);
  for (size_t i = 0; i < grid.spec().voxel_count(); ++i) {
    ASSERT_EQ(loaded.state(i), grid.state(i));
    if (!std::isnan(grid.log_odds(i))) {
      ASSERT_EQ(loaded.log_odds(i), grid.log_odds(i));
    }
  }
  // Truncated.
  const auto size = std::filesystem::file_size(dir / "g.grid");
  std::filesystem::copy_file(dir / "g.grid", dir / "short.grid",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(dir / "short.grid", size - 100);
  EXPECT_THROW(
      {
        try {
          OccupancyGrid::load(dir / "short.grid");
        } catch (const GridError& e) {
          EXPECT_NE(std::string(e.what()).find("truncated grid data"), std::string::npos);
          throw;
        }
      },
      GridError);
  // Foreign.
  std::ofstream(dir / "foreign.grid") << "P6 not a grid at all";
  try {
    OccupancyGrid::load(dir / "foreign.grid");
    FAIL() << "loaded a foreign file";
  } catch (const GridError& e) {
    EXPECT_NE(std::string(e.what()).find("not a rescue occupancy grid"), std::string::npos);
  }
  // Damaged.
  {
    std::fstream f(dir / "g.grid", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(size - 20));
    f.put('\x7f');
  }
  EXPECT_THROW(OccupancyGrid::load(dir / "g.grid"), GridError);
  EXPECT_THROW(OccupancyGrid::load(dir / "missing.grid"), GridError);
  std::filesystem::remove_all(dir);
}

// Each voxel keeps the mean height of the points that fell in it (one per frame): a surface's
// height within its layer. A platform top at 0.339 m lies in the 0.25-0.35 m voxel, centre 0.3.
TEST(OccupancyGrid, AVoxelKeepsTheMeanHeightOfItsPoints) {
  OccupancyGrid grid(room_spec(), OccupancyParams{});
  InsertParams params;
  params.surface_margin_m = 0.0;
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.004f);
  double sum = 0.0;
  const int frames = 40;
  for (int f = 0; f < frames; ++f) {
    const float z = 0.339f + std::clamp(noise(rng), -0.008f, 0.008f);
    sum += z;
    grid.insert_points({{1.05f, 1.05f, z}}, {1.05, 1.05, 1.0}, params);
  }
  const size_t v = grid.index(grid.key_of({1.05, 1.05, 0.339}));
  ASSERT_EQ(grid.state(v), VoxelState::occupied);
  EXPECT_NEAR(grid.centre_of(grid.key_of({1.05, 1.05, 0.339})).z(), 0.3, 1e-9);
  EXPECT_EQ(grid.hit_count(v), frames);
  EXPECT_NEAR(grid.hit_height_m(v), sum / frames, 1e-5);
  // A voxel the rays only crossed (free) or never reached has no height.
  const size_t above = grid.index(grid.key_of({1.05, 1.05, 0.7}));
  EXPECT_EQ(grid.state(above), VoxelState::free);
  EXPECT_EQ(grid.hit_count(above), 0);
  EXPECT_TRUE(std::isnan(grid.hit_height_m(above)));
  EXPECT_EQ(grid.hit_count(grid.index(grid.key_of({2.05, 2.05, 0.339}))), 0);
}

// The grid file's version 2 carries the hit heights; version 1 files (no heights) still load,
// every voxel as never hit. A height outside its voxel is refused even with a matching
// checksum.
TEST(OccupancyGrid, TheGridFileKeepsTheHitHeightsAndVersionOneFilesStillLoad) {
  OccupancyGrid grid(room_spec(), OccupancyParams{});
  grid.insert_points({{1.05f, 0.05f, 0.95f}, {2.05f, 0.5f, 0.52f}}, {0.05, 0.05, 0.95},
                     InsertParams{});
  const auto dir = std::filesystem::temp_directory_path() / "rescue_grid_heights_test";
  std::filesystem::create_directories(dir);
  grid.save(dir / "g.grid");
  const OccupancyGrid loaded = OccupancyGrid::load(dir / "g.grid");
  size_t with_heights = 0;
  for (size_t i = 0; i < grid.spec().voxel_count(); ++i) {
    ASSERT_EQ(loaded.hit_count(i), grid.hit_count(i));
    if (grid.hit_count(i) > 0) {
      ++with_heights;
      ASSERT_EQ(loaded.hit_height_m(i), grid.hit_height_m(i));
    }
  }
  EXPECT_EQ(with_heights, 2u);
  // Version 1: the same header and log-odds, no heights, the log-odds' checksum.
  std::ifstream in(dir / "g.grid", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t voxels = grid.spec().voxel_count();
  const size_t header = 12 + 4 + 24 + 8 + 12 + 40 + 8;
  ASSERT_EQ(bytes.size(), header + voxels * (4 + 4 + 2) + 8);
  std::vector<char> v1(bytes.begin(), bytes.begin() + std::ptrdiff_t(header + 4 * voxels));
  const std::uint32_t one = 1;
  std::memcpy(v1.data() + 12, &one, 4);
  const std::uint64_t sum = fnv1a(kFnvOffset, v1.data() + header, 4 * voxels);
  v1.insert(v1.end(), reinterpret_cast<const char*>(&sum), reinterpret_cast<const char*>(&sum) + 8);
  std::ofstream(dir / "v1.grid", std::ios::binary).write(v1.data(), std::streamsize(v1.size()));
  const OccupancyGrid old = OccupancyGrid::load(dir / "v1.grid");
  for (size_t i = 0; i < voxels; ++i) {
    ASSERT_EQ(old.state(i), grid.state(i));
    ASSERT_EQ(old.hit_count(i), 0);
  }
  // A height of 2 voxels, the checksum made to match.
  std::vector<char> bad(bytes.begin(), bytes.end() - 8);
  size_t hit = 0;
  while (grid.hit_count(hit) == 0) ++hit;
  const float two = 2.0f;
  std::memcpy(bad.data() + header + 4 * voxels + 4 * hit, &two, 4);
  std::uint64_t bad_sum = fnv1a(kFnvOffset, bad.data() + header, bad.size() - header);
  bad.insert(bad.end(), reinterpret_cast<const char*>(&bad_sum),
             reinterpret_cast<const char*>(&bad_sum) + 8);
  std::ofstream(dir / "bad.grid", std::ios::binary).write(bad.data(), std::streamsize(bad.size()));
  try {
    OccupancyGrid::load(dir / "bad.grid");
    FAIL() << "loaded a height outside its voxel";
  } catch (const GridError& e) {
    EXPECT_NE(std::string(e.what()).find("hit height 2"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(OccupancyGrid, TheSameFrameDoesTheSameWorkInA64TimesLargerGrid) {
  // The same frame into a small and a 64x larger grid marks the same voxels: per-frame work
  // is bounded by the frame (stamps instead of clearing whole-grid buffers).
  GridSpec small = room_spec(), large = room_spec();
  large.dims = {320, 320, 20};
  OccupancyGrid a(small, OccupancyParams{}), b(large, OccupancyParams{});
  const std::vector<Eigen::Vector3f> points = {{2.05f, 0.05f, 0.95f}, {3.0f, 1.0f, 0.2f}};
  const InsertStats sa = a.insert_points(points, {0.05, 0.05, 0.95}, InsertParams{});
  const InsertStats sb = b.insert_points(points, {0.05, 0.05, 0.95}, InsertParams{});
  EXPECT_EQ(sa.free_voxels, sb.free_voxels);
  EXPECT_EQ(sa.endpoint_voxels, sb.endpoint_voxels);
}

}  // namespace
}  // namespace rescue
