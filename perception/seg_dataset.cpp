#include "perception/seg_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include "engine/atomic_file.hpp"
#include "engine/hash.hpp"

namespace rescue {

namespace {

constexpr char kMagic[12] = {'R', 'E', 'S', 'C', 'U', 'E', 'B', 'L', 'K', '1', '\n', '\0'};
constexpr std::uint32_t kVersion = 1;

}  // namespace

const char* seg_class_name(int seg_class) {
  switch (seg_class) {
    case 0:
      return "inclined_ramp";
    case 1:
      return "wall";
    case 2:
      return "flat_ramp";
    case 3:
      return "floor";
    default:
      return "other";
  }
}

std::uint8_t seg_label_of(SemanticClass cls) {
  switch (cls) {
    case SemanticClass::inclined_ramp:
      return std::uint8_t(SegClass::inclined_ramp);
    case SemanticClass::wall:
      return std::uint8_t(SegClass::wall);
    case SemanticClass::flat_ramp:
      return std::uint8_t(SegClass::flat_ramp);
    case SemanticClass::floor:
      return std::uint8_t(SegClass::floor);
    default:
      return kSegIgnore;
  }
}

LabelledCloud::LabelledCloud(double spacing_m) : spacing_m_(spacing_m) {
  if (!(spacing_m > 0)) throw std::invalid_argument("LabelledCloud: spacing must be positive");
}

bool LabelledCloud::add(const Eigen::Vector3f& xyz, std::uint8_t label) {
  if (!xyz.allFinite() || xyz.cwiseAbs().maxCoeff() > 1e4f) {
    ++non_finite_;
    return false;
  }
  std::uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const auto cell = std::int64_t(std::floor(double(xyz[a]) / spacing_m_)) + (1 << 20);
    key = (key << 21) | (std::uint64_t(std::clamp<std::int64_t>(cell, 0, (1 << 21) - 1)));
  }
  if (cells_.insert(key).second) points_.push_back({xyz, label});
  return true;
}

BlockSet make_blocks(const std::vector<LabelledPoint>& cloud, const BlockOptions& options,
                     Rng& rng) {
  if (!(options.block_size_m > 0) || options.points_per_block <= 0 || options.min_points <= 0) {
    throw std::invalid_argument("make_blocks: expected a positive block size and point counts");
  }
  BlockSet set;
  if (cloud.empty()) return set;
  Eigen::Vector3f lo = cloud.front().xyz, hi = lo;
  for (const LabelledPoint& p : cloud) lo = lo.cwiseMin(p.xyz), hi = hi.cwiseMax(p.xyz);
  const Eigen::Vector3f extent = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-3f));
  // Columns keyed by their (x, y) index, in a fixed order.
  std::map<std::pair<int, int>, std::vector<std::uint32_t>> columns;
  const double b = options.block_size_m;
  for (std::uint32_t i = 0; i < cloud.size(); ++i) {
    const int cx = int(std::floor(double(cloud[i].xyz.x() - lo.x()) / b));
    const int cy = int(std::floor(double(cloud[i].xyz.y() - lo.y()) / b));
    columns[{cx, cy}].push_back(i);
  }
  const int n = options.points_per_block;
  for (auto& [key, members] : columns) {
    if (int(members.size()) < options.min_points) {
      ++set.skipped_columns;
      continue;
    }
    // Fisher-Yates on a copy: the first n of a shuffle (down-sampling), or every point once
    // and then random repeats (up-sampling).
    std::vector<std::uint32_t> order = members;
    for (size_t i = order.size(); i > 1; --i) {
      std::swap(order[i - 1], order[size_t(rng.uniform() * double(i))]);
    }
    Block block;
    block.centre_m = {float(lo.x() + (key.first + 0.5) * b),
                      float(lo.y() + (key.second + 0.5) * b)};
    block.sources.reserve(size_t(n));
    for (int i = 0; i < n; ++i) {
      block.sources.push_back(i < int(order.size())
                                  ? order[size_t(i)]
                                  : members[size_t(rng.uniform() * double(members.size()))]);
    }
    block.features.reserve(size_t(n) * kSegFeatures);
    block.labels.reserve(size_t(n));
    for (std::uint32_t s : block.sources) {
      const Eigen::Vector3f& p = cloud[s].xyz;
      const Eigen::Vector3f norm = (p - lo).cwiseQuotient(extent);
      const float f[kSegFeatures] = {p.x() - block.centre_m.x(),
                                     p.y() - block.centre_m.y(),
                                     p.z(),
                                     norm.x(),
                                     norm.y(),
                                     norm.z()};
      block.features.insert(block.features.end(), f, f + kSegFeatures);
      block.labels.push_back(cloud[s].label);
    }
    set.blocks.push_back(std::move(block));
  }
  return set;
}

void save_block_file(const std::filesystem::path& path, const BlockFile& file) {
  std::vector<std::byte> bytes;
  auto put = [&](const void* data, size_t size) {
    const auto* p = static_cast<const std::byte*>(data);
    bytes.insert(bytes.end(), p, p + size);
  };
  auto put_u32 = [&](std::uint32_t v) { put(&v, sizeof v); };
  put(kMagic, sizeof kMagic);
  put_u32(kVersion);
  put_u32(std::uint32_t(file.points_per_block));
  put_u32(kSegFeatures);
  put_u32(std::uint32_t(file.arenas.size()));
  for (const std::string& name : file.arenas) {
    put_u32(std::uint32_t(name.size()));
    put(name.data(), name.size());
  }
  const std::uint64_t count = file.blocks.size();
  put(&count, sizeof count);
  const size_t n = size_t(file.points_per_block);
  for (size_t i = 0; i < file.blocks.size(); ++i) {
    const Block& b = file.blocks[i];
    if (b.labels.size() != n || b.features.size() != n * kSegFeatures) {
      throw std::invalid_argument("save_block_file: a block has the wrong number of points");
    }
    put_u32(i < file.arena_of.size() ? file.arena_of[i] : 0u);
    put(b.centre_m.data(), 2 * sizeof(float));
    put(b.features.data(), b.features.size() * sizeof(float));
    put(b.labels.data(), b.labels.size());
  }
  const std::uint64_t checksum = fnv1a(kFnvOffset, bytes.data(), bytes.size());
  put(&checksum, sizeof checksum);
  write_file_atomic(path, bytes);
}

BlockFile load_block_file(const std::filesystem::path& given) {
  // A data set's folder (what `rescue dataset --out` writes) stands for its blocks.bin.
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(given, ec);
  const std::filesystem::path path = folder ? given / "blocks.bin" : given;
  const auto fail = [&](const std::string& what) {
    return std::runtime_error(path.string() + ": " + what);
  };
  if (folder && !std::filesystem::exists(path, ec)) {
    throw std::runtime_error(
        given.string() +
        ": a folder without blocks.bin (expected a block file or a data set's folder)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw fail("cannot read the file");
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t at = 0;
  auto take = [&](void* out, size_t size, const char* what) {
    if (bytes.size() - at < size + sizeof(std::uint64_t)) {
      throw fail(std::string("truncated (the file ends inside the ") + what + ")");
    }
    std::memcpy(out, bytes.data() + at, size);
    at += size;
  };
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw fail("not a rescue block file (bad magic bytes)");
  }
  at = sizeof kMagic;
  std::uint32_t version = 0, per_block = 0, features = 0, arenas = 0;
  take(&version, 4, "header");
  if (version != kVersion) throw fail("unsupported block file version " + std::to_string(version));
  take(&per_block, 4, "header");
  take(&features, 4, "header");
  take(&arenas, 4, "header");
  if (features != kSegFeatures) {
    throw fail("expected " + std::to_string(kSegFeatures) + " features per point, found " +
               std::to_string(features));
  }
  if (per_block == 0 || per_block > (1u << 20)) throw fail("implausible points per block");
  BlockFile file;
  file.points_per_block = int(per_block);
  for (std::uint32_t i = 0; i < arenas; ++i) {
    std::uint32_t length = 0;
    take(&length, 4, "arena names");
    if (length > 4096) throw fail("implausible arena name length");
    std::string name(length, '\0');
    take(name.data(), length, "arena names");
    file.arenas.push_back(name);
  }
  std::uint64_t count = 0;
  take(&count, 8, "header");
  const size_t block_bytes = 4 + 8 + size_t(per_block) * (kSegFeatures * 4 + 1);
  if (count > (bytes.size() - at) / block_bytes)
    throw fail("truncated (fewer blocks than the header says)");
  for (std::uint64_t i = 0; i < count; ++i) {
    Block b;
    std::uint32_t arena = 0;
    take(&arena, 4, "blocks");
    if (arena >= std::max<std::uint32_t>(arenas, 1)) throw fail("a block names an unknown arena");
    take(b.centre_m.data(), 8, "blocks");
    b.features.resize(size_t(per_block) * kSegFeatures);
    take(b.features.data(), b.features.size() * 4, "blocks");
    b.labels.resize(per_block);
    take(b.labels.data(), per_block, "blocks");
    for (std::uint8_t l : b.labels) {
      if (l >= kSegClassCount && l != kSegIgnore) throw fail("a point's label is not a class");
    }
    file.arena_of.push_back(arena);
    file.blocks.push_back(std::move(b));
  }
  std::uint64_t checksum = 0;
  if (bytes.size() - at != sizeof checksum) throw fail("unexpected bytes after the blocks");
  std::memcpy(&checksum, bytes.data() + at, sizeof checksum);
  if (checksum != fnv1a(kFnvOffset, bytes.data(), at))
    throw fail("checksum mismatch (the file is damaged)");
  return file;
}

void SegScores::add(const std::vector<std::uint8_t>& truth,
                    const std::vector<std::uint8_t>& predicted) {
  if (truth.size() != predicted.size()) {
    throw std::invalid_argument("SegScores::add: label counts differ");
  }
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] >= kSegClassCount) continue;
    if (predicted[i] >= kSegClassCount) {
      throw std::invalid_argument("SegScores::add: a prediction is not a class");
    }
    ++confusion[truth[i]][predicted[i]];
    ++points;
  }
}

void SegScores::finish() {
  std::int64_t correct = 0;
  int present = 0;
  mean_iou = 0;
  for (int c = 0; c < kSegClassCount; ++c) {
    std::int64_t tp = confusion[c][c], fn = 0, fp = 0;
    for (int o = 0; o < kSegClassCount; ++o) {
      if (o == c) continue;
      fn += confusion[c][o];
      fp += confusion[o][c];
    }
    correct += tp;
    const std::int64_t denominator = tp + fn + fp;
    iou[c] = denominator ? double(tp) / double(denominator) : 0.0;
    if (denominator) {
      mean_iou += iou[c];
      ++present;
    }
  }
  mean_iou = present ? mean_iou / present : 0.0;
  overall_accuracy = points ? double(correct) / double(points) : 0.0;
}

}  // namespace rescue
