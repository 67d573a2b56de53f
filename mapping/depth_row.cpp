#include "mapping/depth_row.hpp"

#include <cstring>

namespace rescue {

namespace {

// One pixel; written so that the vector loop below performs the same operations in the same
// order (no contraction into fused multiply-adds: see CMakeLists.txt).
inline std::int32_t pixel_code(const RowRays& r, float z, int u) {
  const float fu = float(u);
  const float rx = r.rx0 + fu * r.inv_fx;
  const float range_sq = z * z * (rx * rx + r.ry_sq_plus_1);
  const float px = r.tx + z * (r.bx + fu * r.ax);
  const float py = r.ty + z * (r.by + fu * r.ay);
  const float pz = r.tz + z * (r.bz + fu * r.az);
  const bool valid = z > 0.0f && z < 1e30f;  // also false for NaN
  const bool inside =
      px >= 0.0f && py >= 0.0f && pz >= 0.0f && px < r.dims_x && py < r.dims_y && pz < r.dims_z;
  if (!valid) return kCodeInvalid;
  const bool beyond = range_sq > r.max_range_sq;
  if (!inside) return beyond ? kCodeBeyond - r.voxel_count - u : kCodeOutside;
  const std::int32_t index =
      std::int32_t(px) + r.stride_y * std::int32_t(py) + r.stride_z * std::int32_t(pz);
  return beyond ? kCodeBeyond - index : index;
}

inline void count(RowCounts& counts, std::int32_t code) {
  counts.invalid += code == kCodeInvalid;
  counts.outside += code == kCodeOutside;
  counts.beyond += code <= kCodeBeyond;
}

// The vector loop, in GCC and Clang vector extensions: as many floats at a time as F holds,
// lowered to the target's registers. (A plain loop is not vectorised by GCC 12: the
// conditions count as control flow.)
using F4 = float __attribute__((vector_size(16)));
using I4 = std::int32_t __attribute__((vector_size(16)));
using F8 = float __attribute__((vector_size(32)));
using I8 = std::int32_t __attribute__((vector_size(32)));

template <typename F, typename I>
__attribute__((always_inline)) inline RowCounts row_codes_vectorised(const RowRays& r,
                                                                     const float* depth, int width,
                                                                     std::int32_t* codes) {
  constexpr int kLanes = int(sizeof(F) / sizeof(float));
  F lane_f = F{};
  I lane_i = I{};
  for (int i = 0; i < kLanes; ++i) lane_f[i] = float(i), lane_i[i] = i;
  const I invalid = I{} + kCodeInvalid, outside = I{} + kCodeOutside;
  const F zero = F{};
  I n_invalid = I{}, n_outside = I{}, n_beyond = I{};  // minus the counts, per lane
  int u = 0;
  for (; u + kLanes <= width; u += kLanes) {
    F z;
    std::memcpy(&z, depth + u, sizeof z);
    const F fu = lane_f + float(u);
    const F rx = r.rx0 + fu * r.inv_fx;
    const F range_sq = z * z * (rx * rx + r.ry_sq_plus_1);
    const F px = r.tx + z * (r.bx + fu * r.ax);
    const F py = r.ty + z * (r.by + fu * r.ay);
    const F pz = r.tz + z * (r.bz + fu * r.az);
    const I valid = (z > 0.0f) & (z < 1e30f);
    const I beyond = valid & (range_sq > r.max_range_sq);
    const I inside = (px >= 0.0f) & (py >= 0.0f) & (pz >= 0.0f) & (px < r.dims_x) &
                     (py < r.dims_y) & (pz < r.dims_z);
    const I ix = __builtin_convertvector(inside ? px : zero, I);
    const I iy = __builtin_convertvector(inside ? py : zero, I);
    const I iz = __builtin_convertvector(inside ? pz : zero, I);
    const I index = ix + r.stride_y * iy + r.stride_z * iz;
    const I beyond_code = inside ? kCodeBeyond - index : (kCodeBeyond - r.voxel_count - u) - lane_i;
    const I code = valid ? (beyond ? beyond_code : (inside ? index : outside)) : invalid;
    n_invalid += ~valid;
    n_beyond += beyond;
    n_outside += valid & ~beyond & ~inside;
    std::memcpy(codes + u, &code, sizeof code);
  }
  RowCounts counts;
  for (int i = 0; i < kLanes; ++i) {
    counts.invalid -= n_invalid[i], counts.outside -= n_outside[i], counts.beyond -= n_beyond[i];
  }
  for (; u < width; ++u) count(counts, codes[u] = pixel_code(r, depth[u], u));
  return counts;
}

#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2"))) RowCounts row_codes_avx2(const RowRays& r, const float* depth,
                                                         int width, std::int32_t* codes) {
  return row_codes_vectorised<F8, I8>(r, depth, width, codes);
}
const bool kHaveAvx2 = __builtin_cpu_supports("avx2");
#endif

}  // namespace

RowCounts row_voxel_codes_reference(const RowRays& rays, const float* depth, int width,
                                    std::int32_t* codes) {
  RowCounts counts;
  for (int u = 0; u < width; ++u) count(counts, codes[u] = pixel_code(rays, depth[u], u));
  return counts;
}

RowCounts row_voxel_codes_portable(const RowRays& r, const float* depth, int width,
                                   std::int32_t* codes) {
  return row_codes_vectorised<F4, I4>(r, depth, width, codes);
}

RowCounts row_voxel_codes(const RowRays& r, const float* depth, int width, std::int32_t* codes) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHaveAvx2) return row_codes_avx2(r, depth, width, codes);
#endif
  return row_voxel_codes_portable(r, depth, width, codes);
}

}  // namespace rescue
