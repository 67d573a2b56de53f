// Fuzz target: grid files (metric_map.grid) through OccupancyGrid::load with a 64 MiB memory
// budget. The first byte picks whether the rest is loaded as it is (even) or with its last 8
// bytes replaced by the FNV-1a checksum of the log-odds its header describes (odd: else the
// checksum stops nearly every input before the voxels are read). Bad input must end in
// GridError.
#include <cstddef>
#include <cstdint>

#include <cstring>
#include <string>

#include "engine/hash.hpp"
#include "mapping/occupancy_grid.hpp"
#include "tests/fuzz/fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::string file(rescue::fuzz::as_text(data + 1, size - 1));
  constexpr std::size_t kHeader = 12 + 4 + 24 + 8 + 12 + 40 + 8;  // README "metric_map.grid"
  if ((data[0] & 1) != 0 && file.size() >= kHeader + 8) {
    const std::size_t voxels_bytes = file.size() - kHeader - 8;
    const std::uint64_t checksum =
        rescue::fnv1a(rescue::kFnvOffset, file.data() + kHeader, voxels_bytes);
    std::memcpy(file.data() + file.size() - 8, &checksum, 8);
  }
  const auto path = rescue::fuzz::write_input("map.grid", file);
  try {
    const rescue::OccupancyGrid grid = rescue::OccupancyGrid::load(path, std::size_t(64) << 20);
    (void)grid.counts();
  } catch (const rescue::GridError&) {
  }
  return 0;
}
