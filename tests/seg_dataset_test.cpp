// Segmentation data: the accumulated cloud, block partition and resampling, the block file.

#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "perception/seg_dataset.hpp"

namespace rescue {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         (name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
}

TEST(SegDataset, RenderedClassesMapToTheStudysOrder) {
  EXPECT_EQ(seg_label_of(SemanticClass::inclined_ramp), 0);
  EXPECT_EQ(seg_label_of(SemanticClass::wall), 1);
  EXPECT_EQ(seg_label_of(SemanticClass::flat_ramp), 2);
  EXPECT_EQ(seg_label_of(SemanticClass::floor), 3);
  EXPECT_EQ(seg_label_of(SemanticClass::victim), kSegIgnore);
  EXPECT_EQ(seg_label_of(SemanticClass::robot), kSegIgnore);
}

TEST(SegDataset, TheCloudKeepsOnePointPerCellAndCountsNonFinitePoints) {
  LabelledCloud cloud(0.02);
  EXPECT_TRUE(cloud.add({0.001f, 0.001f, 0.0f}, 3));
  EXPECT_TRUE(cloud.add({0.015f, 0.005f, 0.01f}, 1));  // same 2 cm cell: not kept
  EXPECT_TRUE(cloud.add({0.025f, 0.005f, 0.0f}, 1));
  EXPECT_TRUE(cloud.add({-0.001f, 0.0f, 0.0f}, 1));  // the cell on the other side of 0
  EXPECT_FALSE(cloud.add({NAN, 0.0f, 0.0f}, 1));
  EXPECT_FALSE(cloud.add({INFINITY, 0.0f, 0.0f}, 1));
  ASSERT_EQ(cloud.points().size(), 3u);
  EXPECT_EQ(cloud.points()[0].label, 3);  // the first point seen in a cell is kept
  EXPECT_EQ(cloud.non_finite(), 2u);
}

TEST(SegDataset, BlocksPartitionAndResampleWithoutLosingOrRepeatingPoints) {
  // Three 1 m columns: 10 000 points (down-sampled), 1000 (up-sampled), 10 (too few: skipped).
  std::vector<LabelledPoint> cloud;
  Rng rng(5);
  auto fill = [&](int count, float x0, std::uint8_t label) {
    for (int i = 0; i < count; ++i) {
      cloud.push_back({{x0 + 0.999f * float(rng.uniform()), 0.999f * float(rng.uniform()),
                        1.2f * float(rng.uniform())},
                       label});
    }
  };
  fill(10000, 0.0f, 0);
  fill(1000, 1.0f, 1);
  fill(10, 2.0f, 2);
  BlockOptions options;
  options.points_per_block = 4096;
  options.min_points = 64;
  const BlockSet set = make_blocks(cloud, options, rng);
  ASSERT_EQ(set.blocks.size(), 2u);
  EXPECT_EQ(set.skipped_columns, 1u);
  const Block& down = set.blocks[0];
  const Block& up = set.blocks[1];
  for (const Block* b : {&down, &up}) {
    ASSERT_EQ(b->sources.size(), 4096u);
    ASSERT_EQ(b->labels.size(), 4096u);
    ASSERT_EQ(b->features.size(), 4096u * kSegFeatures);
  }
  // Down-sampling: 4096 different points, all from the first column.
  const std::set<std::uint32_t> down_sources(down.sources.begin(), down.sources.end());
  EXPECT_EQ(down_sources.size(), 4096u);
  EXPECT_LT(*down_sources.rbegin(), 10000u);
  // Up-sampling: every one of the 1000 points at least once, nothing from elsewhere.
  const std::set<std::uint32_t> up_sources(up.sources.begin(), up.sources.end());
  EXPECT_EQ(up_sources.size(), 1000u);
  EXPECT_EQ(*up_sources.begin(), 10000u);
  EXPECT_EQ(*up_sources.rbegin(), 10999u);
  // Features: block-centred xy and z, then xyz scaled to the cloud's extent; labels follow.
  for (size_t i = 0; i < up.sources.size(); ++i) {
    const LabelledPoint& p = cloud[up.sources[i]];
    const float* f = &up.features[i * kSegFeatures];
    EXPECT_FLOAT_EQ(f[0], p.xyz.x() - up.centre_m.x());
    EXPECT_FLOAT_EQ(f[1], p.xyz.y() - up.centre_m.y());
    EXPECT_FLOAT_EQ(f[2], p.xyz.z());
    EXPECT_LE(std::abs(f[0]), 0.5f);
    for (int a = 3; a < 6; ++a) {
      EXPECT_GE(f[a], 0.0f);
      EXPECT_LE(f[a], 1.0f);
    }
    EXPECT_EQ(up.labels[i], p.label);
  }
}

TEST(SegDataset, BlockFilesRoundTripAndBadFilesAreRefused) {
  std::vector<LabelledPoint> cloud;
  Rng rng(9);
  for (int i = 0; i < 3000; ++i) {
    cloud.push_back({{2.0f * float(rng.uniform()), float(rng.uniform()), 0.0f},
                     std::uint8_t(i % 5 == 4 ? kSegIgnore : i % 4)});
  }
  BlockOptions options;
  options.points_per_block = 256;
  BlockSet set = make_blocks(cloud, options, rng);
  BlockFile file;
  file.points_per_block = 256;
  file.arenas = {"a", "b"};
  for (size_t i = 0; i < set.blocks.size(); ++i) {
    file.arena_of.push_back(std::uint32_t(i % 2));
    file.blocks.push_back(set.blocks[i]);
  }
  const auto path = temp_path("blocks.bin");
  save_block_file(path, file);
  const BlockFile back = load_block_file(path);
  EXPECT_EQ(back.arenas, file.arenas);
  EXPECT_EQ(back.arena_of, file.arena_of);
  ASSERT_EQ(back.blocks.size(), file.blocks.size());
  for (size_t i = 0; i < back.blocks.size(); ++i) {
    EXPECT_EQ(back.blocks[i].features, file.blocks[i].features);
    EXPECT_EQ(back.blocks[i].labels, file.blocks[i].labels);
  }
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto refused = [&](const std::string& content, const std::string& expected) {
    const auto bad = temp_path("bad_blocks.bin");
    std::ofstream(bad, std::ios::binary) << content;
    try {
      load_block_file(bad);
      ADD_FAILURE() << "accepted a file that should say: " << expected;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
    std::filesystem::remove(bad);
  };
  refused(bytes.substr(0, bytes.size() / 2), "truncated");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  refused(flipped, "");  // a damaged value or the checksum: either way refused
  refused("format: rescue-arena/1\n", "not a rescue block file");
  refused(bytes + "x", "unexpected bytes");
  EXPECT_THROW(load_block_file(temp_path("missing.bin")), std::runtime_error);
  // A data set's folder stands for its blocks.bin; a folder without one is refused by name.
  const auto folder = temp_path("block_set");
  std::filesystem::create_directories(folder);
  save_block_file(folder / "blocks.bin", file);
  EXPECT_EQ(load_block_file(folder).blocks.size(), file.blocks.size());
  std::filesystem::remove_all(folder);
  const auto empty = temp_path("no_blocks_here");
  std::filesystem::create_directories(empty);
  try {
    load_block_file(empty);
    ADD_FAILURE() << "accepted a folder without blocks.bin";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("without blocks.bin"), std::string::npos) << e.what();
  }
  std::filesystem::remove(empty);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rescue
