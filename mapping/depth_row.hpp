#pragma once
// The per-pixel first stage of inserting a depth image: each pixel of one image row becomes the
// index of the voxel its point falls in, or a negative code saying why it has none.

#include <cstdint>

namespace rescue {

constexpr std::int32_t kCodeInvalid = -1;  // zero, negative, infinite or NaN depth
constexpr std::int32_t kCodeOutside = -2;  // outside the grid's bounds
// Farther than the maximum range: kCodeBeyond - i when the point lies in voxel i of the grid
// (pixels whose far points share a voxel share the code, as endpoints do), and
// kCodeBeyond - voxel_count - u for pixel u when it lies outside the grid (each such pixel's
// ray is traced on its own).
constexpr std::int32_t kCodeBeyond = -3;
// The largest voxel count the codes allow for rows up to kMaxRowWidth pixels.
constexpr std::int32_t kMaxRowWidth = 1 << 16;
constexpr std::int64_t kMaxCodedVoxels = (std::int64_t(1) << 31) - kMaxRowWidth - 4;

// One image row's rays in voxel units: the point of pixel u at depth z is
// t + z * (b + u * a); its range squared is z^2 * ((rx0 + u * inv_fx)^2 + ry_sq_plus_1).
struct RowRays {
  float ax, ay, az, bx, by, bz, tx, ty, tz;
  float rx0, inv_fx, ry_sq_plus_1, max_range_sq;
  float dims_x, dims_y, dims_z;
  std::int32_t stride_y, stride_z, voxel_count;
};

struct RowCounts {
  std::int64_t invalid = 0, outside = 0, beyond = 0;
  bool operator==(const RowCounts&) const = default;
};

// Writes codes[u] for u in [0, width): the voxel index x + stride_y y + stride_z z, or one of
// the codes above, and returns how many pixels had each negative code. Vectorised, eight lanes
// where the CPU has AVX2 (checked at run time); gives exactly row_voxel_codes_reference's results.
RowCounts row_voxel_codes(const RowRays& rays, const float* depth, int width, std::int32_t* codes);

// The four-lane version any x86-64 (or other target) runs; row_voxel_codes falls back to it.
RowCounts row_voxel_codes_portable(const RowRays& rays, const float* depth, int width,
                                   std::int32_t* codes);

// The same, one pixel at a time (the definition the vectorised versions are tested against).
RowCounts row_voxel_codes_reference(const RowRays& rays, const float* depth, int width,
                                    std::int32_t* codes);

}  // namespace rescue
