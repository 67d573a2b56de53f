// The DGCNN segmenter: its building blocks against hand-computed cases, training that lowers
// the loss, weights files and their manifest, determinism, and the shipped weights' accuracy.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "engine/random.hpp"
#include "perception/dgcnn.hpp"
#include "perception/model_files.hpp"
#include "test_scenes.hpp"

namespace rescue {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                    "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(Dgcnn, KnnFindsTheNearestPointsNearestFirst) {
  // Five points on the x axis at 0, 1, 3, 7, 8 (channel-major: x row, then y and z rows).
  const std::vector<float> x = {0, 1, 3, 7, 8, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const std::vector<std::int64_t> idx = dgcnn_detail::knn(x, 3, 5, 3);
  const std::vector<std::int64_t> expected = {0, 1, 2,   // 0: itself, 1 (1 away), 3 (3 away)
                                              1, 0, 2,   // 1: itself, 0, 3
                                              2, 1, 0,   // 3: itself, 1 (2), 0 (3)
                                              3, 4, 2,   // 7: itself, 8, 3
                                              4, 3, 2};  // 8: itself, 7, 3
  EXPECT_EQ(idx, expected);
}

TEST(Dgcnn, KnnPicksTheSameNeighboursAsThePublishedMatrixForm) {
  // Random blocks of 3 channels (the xyz neighbourhoods, summed differences) and 32 (the
  // feature neighbourhoods, by matrix product): the same neighbour sets as topk over the
  // N x N matrix (ties have probability zero with random floats).
  Rng rng(3);
  for (int channels : {3, 32}) {
    const int points = 300, k = 16;
    std::vector<float> x(size_t(channels * points));
    for (float& v : x) v = float(rng.normal());
    std::vector<std::int64_t> ours = dgcnn_detail::knn(x, channels, points, k);
    std::vector<std::int64_t> published = dgcnn_detail::knn_by_topk(x, channels, points, k);
    for (int i = 0; i < points; ++i) {
      EXPECT_EQ(ours[size_t(i * k)], i) << "a point is its own nearest neighbour";
      std::sort(ours.begin() + i * k, ours.begin() + (i + 1) * k);
      std::sort(published.begin() + i * k, published.begin() + (i + 1) * k);
    }
    EXPECT_EQ(ours, published) << channels << " channels";
  }
}

TEST(Dgcnn, InferenceComputesTheFirstEdgeLayerPerPointWithTheSameResult) {
  // Per point, W [x_j - x_i; x_i] = W_a x_j + (W_b - W_a) x_i: equal up to float rounding
  // (1e-4 on outputs of order 1).
  EXPECT_LT(dgcnn_detail::edge_layer_forms_difference(6, 32, 200, 16, 1), 1e-4f);
  EXPECT_LT(dgcnn_detail::edge_layer_forms_difference(32, 32, 200, 16, 2), 1e-4f);
}

TEST(Dgcnn, EdgeFeaturesAreNeighbourMinusCentreThenCentre) {
  // Two channels, three points: (0, 0), (1, 0), (5, 2); k = 2.
  const std::vector<float> x = {0, 1, 5, 0, 0, 2};
  const std::vector<float> e = dgcnn_detail::edge_features(x, 2, 3, 2);
  ASSERT_EQ(e.size(), 4u * 3u * 2u);  // 2C x N x k
  auto at = [&](int c, int n, int j) { return e[size_t((c * 3 + n) * 2 + j)]; };
  // Point 0's neighbours: itself, then point 1: differences (0, 0) and (1, 0).
  EXPECT_FLOAT_EQ(at(0, 0, 0), 0);
  EXPECT_FLOAT_EQ(at(0, 0, 1), 1);
  EXPECT_FLOAT_EQ(at(1, 0, 1), 0);
  // Point 2's: itself, then point 1 (distance^2 20 against 29): difference (-4, -2).
  EXPECT_FLOAT_EQ(at(0, 2, 1), -4);
  EXPECT_FLOAT_EQ(at(1, 2, 1), -2);
  // The centre's own coordinates fill the second half, for every neighbour.
  for (int j = 0; j < 2; ++j) {
    EXPECT_FLOAT_EQ(at(2, 2, j), 5);
    EXPECT_FLOAT_EQ(at(3, 2, j), 2);
  }
}

// A tiny data set: blocks of floor (z = 0) and wall (x = 0.3, z up to 1 m) points.
BlockFile tiny_blocks(int blocks, std::uint64_t seed) {
  BlockFile file;
  file.points_per_block = 128;
  file.arenas = {"tiny"};
  Rng rng(seed);
  for (int b = 0; b < blocks; ++b) {
    Block block;
    block.centre_m = {0.5f, 0.5f};
    for (int i = 0; i < 128; ++i) {
      const bool wall = rng.uniform() < 0.5;
      const float u = float(rng.uniform()) - 0.5f, v = float(rng.uniform());
      const float px = wall ? 0.3f : u, py = float(rng.uniform()) - 0.5f, pz = wall ? v : 0.0f;
      const float f[6] = {px, py, pz, px + 0.5f, py + 0.5f, pz};
      block.features.insert(block.features.end(), f, f + 6);
      block.labels.push_back(std::uint8_t(wall ? SegClass::wall : SegClass::floor));
    }
    file.arena_of.push_back(0);
    file.blocks.push_back(block);
  }
  return file;
}

DgcnnConfig tiny_config() {
  DgcnnConfig c = dgcnn_slim();
  c.name = "tiny";
  c.k = 8;
  c.edge = {8, 8, 8, 8, 8};
  c.embedding = 32;
  c.head = {16, 16};
  c.points = 128;
  return c;
}

TEST(Dgcnn, AShortTrainingRunLowersTheLossAndWritesLoadableWeights) {
  const auto dir = temp_dir("dgcnn_train");
  save_block_file(dir / "train.bin", tiny_blocks(16, 1));
  save_block_file(dir / "val.bin", tiny_blocks(4, 2));
  TrainOptions o;
  o.config = tiny_config();
  o.train_path = dir / "train.bin";
  o.val_path = dir / "val.bin";
  o.out = dir / "tiny.pt";
  o.epochs = 6;
  o.batch = 4;
  o.learning_rate = 0.01;
  o.threads = 1;
  const TrainResult r = train_segmenter(o);
  ASSERT_EQ(r.epochs.size(), 6u);
  EXPECT_LT(r.epochs.back().loss, 0.7 * r.epochs.front().loss);
  const Segmenter net = Segmenter::load(o.out);
  EXPECT_EQ(net.config(), o.config);
  EXPECT_EQ(net.manifest()["epoch"].get<int>(), r.best_epoch);
  // Same weights, same input: the same labels.
  const BlockFile val = tiny_blocks(1, 2);
  EXPECT_EQ(net.predict(val.blocks[0].features),
            Segmenter::load(o.out).predict(val.blocks[0].features));
  // Resume continues where the checkpoint left off.
  o.epochs = 7;
  o.resume = true;
  const TrainResult more = train_segmenter(o);
  ASSERT_EQ(more.epochs.size(), 1u);
  EXPECT_EQ(more.epochs[0].epoch, 7);
  std::filesystem::remove_all(dir);
}

TEST(Dgcnn, BadWeightsFilesAreRefusedWithTheirReason) {
  const auto dir = temp_dir("dgcnn_bad");
  save_block_file(dir / "train.bin", tiny_blocks(4, 1));
  TrainOptions o;
  o.config = tiny_config();
  o.train_path = o.val_path = dir / "train.bin";
  o.out = dir / "w.pt";
  o.epochs = 1;
  o.batch = 4;
  o.threads = 1;
  train_segmenter(o);
  auto refused = [&](const std::filesystem::path& path, const std::string& expected) {
    try {
      Segmenter::load(path);
      ADD_FAILURE() << "accepted " << path << ", expected: " << expected;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refused(dir / "missing.pt", "no such weights file");
  // Truncated weights.
  std::filesystem::copy_file(o.out, dir / "t.pt");
  std::filesystem::copy_file(dir / "w.pt.json", dir / "t.pt.json");
  std::filesystem::resize_file(dir / "t.pt", std::filesystem::file_size(o.out) / 2);
  refused(dir / "t.pt", "truncated");
  // No manifest.
  std::filesystem::copy_file(o.out, dir / "n.pt");
  refused(dir / "n.pt", "no manifest");
  // A manifest whose config does not match the weights (five classes).
  std::filesystem::copy_file(o.out, dir / "c.pt");
  {
    std::ifstream in(dir / "w.pt.json");
    nlohmann::json m = nlohmann::json::parse(in);
    m["config"]["classes"] = 5;
    std::ofstream(dir / "c.pt.json") << m.dump();
  }
  refused(dir / "c.pt", "classifier");
  // A manifest with a field out of range.
  std::filesystem::copy_file(o.out, dir / "k.pt");
  {
    std::ifstream in(dir / "w.pt.json");
    nlohmann::json m = nlohmann::json::parse(in);
    m["config"]["k"] = 0;
    std::ofstream(dir / "k.pt.json") << m.dump();
  }
  refused(dir / "k.pt", "k: expected");
  // A pickle string claiming 2 GB (found by fuzzing: libtorch reserved what it claimed). The
  // first opcode after data.pkl's PROTO becomes BINUNICODE of 0x7fffffff bytes; the manifest
  // matches the file, so only the archive check stands in the way.
  {
    std::ifstream in(o.out, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t name = bytes.find("/data.pkl");  // first in the local header
    ASSERT_NE(name, std::string::npos);
    const size_t header = bytes.rfind("PK\x03\x04", name);
    ASSERT_NE(header, std::string::npos);
    const auto u16 = [&](size_t at) {
      return size_t(static_cast<unsigned char>(bytes[at])) |
             size_t(static_cast<unsigned char>(bytes[at + 1])) << 8;
    };
    const size_t data = header + 30 + u16(header + 26) + u16(header + 28);
    ASSERT_EQ(bytes.substr(data, 1), "\x80");  // PROTO 2
    bytes.replace(data + 2, 5, "X\xff\xff\xff\x7f");
    std::ofstream(dir / "p.pt", std::ios::binary) << bytes;
    std::ifstream manifest_in(dir / "w.pt.json");
    nlohmann::json m = nlohmann::json::parse(manifest_in);
    write_manifest(dir / "p.pt", m);  // the crafted file's own size and checksum
  }
  refused(dir / "p.pt", "data.pkl: an argument at byte 7 claims 2147483647 bytes");
  std::filesystem::remove_all(dir);
}

TEST(Dgcnn, SegmentPointsLabelsEveryPointOnceWhateverTheCount) {
  const Segmenter net = Segmenter::untrained(tiny_config(), 3);
  for (int n : {1, 50, 128, 300}) {
    std::vector<float> features(size_t(n) * 6, 0.1f);
    const std::vector<std::uint8_t> labels = segment_points(net, features);
    ASSERT_EQ(labels.size(), size_t(n));
    for (std::uint8_t l : labels) EXPECT_LT(l, kSegClassCount);
  }
}

}  // namespace
}  // namespace rescue
