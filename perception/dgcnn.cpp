// The only source file that includes libtorch.
#include "perception/dgcnn.hpp"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "engine/random.hpp"
#include "perception/torch_weights.hpp"

namespace rescue {

namespace {

namespace nn = torch::nn;

// The k smallest of each of `rows` rows of n distances, nearest first (ties keep the lower
// index): a running sorted top-k that a candidate enters only if it beats the k-th.
void k_smallest(const float* dist, std::int64_t rows, std::int64_t n, int k, std::int64_t* out) {
  std::vector<float> best_d(static_cast<size_t>(k));
  std::vector<std::int64_t> best_j(static_cast<size_t>(k));
  for (std::int64_t i = 0; i < rows; ++i) {
    const float* row = dist + i * n;
    int count = 0;
    for (std::int64_t j = 0; j < n; ++j) {
      const float d = row[j];
      if (count == k && !(d < best_d[size_t(k - 1)])) continue;
      int at = count < k ? count++ : k - 1;
      while (at > 0 && d < best_d[size_t(at - 1)]) {
        best_d[size_t(at)] = best_d[size_t(at - 1)];
        best_j[size_t(at)] = best_j[size_t(at - 1)];
        --at;
      }
      best_d[size_t(at)] = d;
      best_j[size_t(at)] = j;
    }
    std::copy(best_j.begin(), best_j.end(), out + i * k);
  }
}

// Squared distances from point i to every point of one block (x: C x N, channel-major).
void distances_from(const float* __restrict x, std::int64_t C, std::int64_t N, std::int64_t i,
                    float* __restrict dist) {
  std::fill(dist, dist + N, 0.0f);
  for (std::int64_t c = 0; c < C; ++c) {
    const float* __restrict row = x + c * N;
    const float xi = row[i];
    for (std::int64_t j = 0; j < N; ++j) {
      const float t = row[j] - xi;
      dist[j] += t * t;
    }
  }
}

// Indices of each point's k nearest neighbours in feature space, nearest first (a point is
// its own nearest). x: B x C x N -> B x N x k. Exact, by brute force as published (quadratic
// in N). libtorch's topk over the N x N matrix took most of a block's time here, so the k
// smallest are picked by k_smallest; the distances come from squared differences summed
// channel by channel when there are few channels (the xyz neighbourhoods: the matrix product
// with 3 channels is slow), else from |a|^2 + |b|^2 - 2ab by matrix product.
torch::Tensor knn(const torch::Tensor& x, int k) {
  const torch::Tensor xc = x.detach().to(torch::kFloat32).contiguous();
  const std::int64_t B = xc.size(0), C = xc.size(1), N = xc.size(2);
  if (k > N) {
    throw std::invalid_argument("knn: k = " + std::to_string(k) + " neighbours of " +
                                std::to_string(N) + " points");
  }
  torch::Tensor idx = torch::empty({B, N, k}, torch::kInt64);
  std::int64_t* out = idx.data_ptr<std::int64_t>();
  if (C <= 8) {
    const float* data = xc.data_ptr<float>();
    std::vector<float> dist(static_cast<size_t>(N));
    for (std::int64_t b = 0; b < B; ++b) {
      for (std::int64_t i = 0; i < N; ++i) {
        distances_from(data + b * C * N, C, N, i, dist.data());
        k_smallest(dist.data(), 1, N, k, out + (b * N + i) * k);
      }
    }
    return idx;
  }
  const torch::Tensor inner = torch::matmul(xc.transpose(2, 1), xc);  // B x N x N
  const torch::Tensor xx = (xc * xc).sum(1, true);                    // B x 1 x N
  const torch::Tensor dist = (xx + xx.transpose(2, 1) - 2 * inner).contiguous();
  k_smallest(dist.data_ptr<float>(), B * N, N, k, out);
  return idx;
}

// EdgeConv's edge features: concat(x_j - x_i, x_i) over the k neighbours j of each point i,
// the neighbours found on `knn_on` (B x C' x N). x: B x C x N -> B x 2C x N x k.
torch::Tensor edge_features(const torch::Tensor& x, const torch::Tensor& knn_on, int k) {
  const auto B = x.size(0), C = x.size(1), N = x.size(2);
  const torch::Tensor idx = knn(knn_on, k);
  const torch::Tensor base = torch::arange(B, idx.options()).view({-1, 1, 1}) * N;
  const torch::Tensor flat = (idx + base).view(-1);
  const torch::Tensor points = x.transpose(2, 1).contiguous();  // B x N x C
  const torch::Tensor neighbours = points.view({B * N, C}).index_select(0, flat).view({B, N, k, C});
  const torch::Tensor centre = points.view({B, N, 1, C}).expand({B, N, k, C});
  return torch::cat({neighbours - centre, centre}, 3).permute({0, 3, 1, 2}).contiguous();
}

// The first layer of an EdgeConv block (1x1 conv without bias, batch norm, leaky ReLU) on
// the edge features of x, computed the cheap way for inference: W [x_j - x_i; x_i] is
// W_a x_j + (W_b - W_a) x_i, so the convolution runs once per point (N) instead of once per
// edge (N x k) and the neighbours' outputs are gathered. The same numbers as
// block->forward(edge_features(x, knn_on, k)) up to rounding.
torch::Tensor edge_layer_by_point(nn::Sequential& block, const torch::Tensor& x,
                                  const torch::Tensor& knn_on, int k) {
  const auto B = x.size(0), C = x.size(1), N = x.size(2);
  const torch::Tensor W = block[0]->as<nn::Conv2d>()->weight.view({-1, 2 * C});  // out x 2C
  const torch::Tensor Wa = W.slice(1, 0, C), Wb = W.slice(1, C, 2 * C);
  const torch::Tensor per_neighbour = torch::matmul(Wa, x);  // B x out x N
  const torch::Tensor per_centre = torch::matmul(Wb - Wa, x);
  const auto out = W.size(0);
  const torch::Tensor idx = knn(knn_on, k);  // B x N x k
  const torch::Tensor base = torch::arange(B, idx.options()).view({-1, 1, 1}) * N;
  const torch::Tensor flat = (idx + base).view(-1);
  const torch::Tensor rows = per_neighbour.transpose(2, 1).contiguous().view({B * N, out});
  const torch::Tensor gathered = rows.index_select(0, flat).view({B, N, k, out});
  const torch::Tensor y =
      gathered.permute({0, 3, 1, 2}) + per_centre.view({B, out, N, 1});  // B x out x N x k
  return block[2]->as<nn::LeakyReLU>()->forward(block[1]->as<nn::BatchNorm2d>()->forward(y));
}

nn::Sequential conv2d(int in, int out) {
  return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(in, out, 1).bias(false)), nn::BatchNorm2d(out),
                        nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2)));
}

nn::Sequential conv1d(int in, int out) {
  return nn::Sequential(nn::Conv1d(nn::Conv1dOptions(in, out, 1).bias(false)), nn::BatchNorm1d(out),
                        nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2)));
}

struct DgcnnNetImpl : nn::Module {
  explicit DgcnnNetImpl(const DgcnnConfig& c) : config(c) {
    const auto& e = c.edge;
    conv1 = register_module("conv1", conv2d(2 * c.in_features, e[0]));
    conv2 = register_module("conv2", conv2d(e[0], e[1]));
    conv3 = register_module("conv3", conv2d(2 * e[1], e[2]));
    conv4 = register_module("conv4", conv2d(e[2], e[3]));
    conv5 = register_module("conv5", conv2d(2 * e[3], e[4]));
    const int local = e[1] + e[3] + e[4];
    conv6 = register_module("conv6", conv1d(local, c.embedding));
    conv7 = register_module("conv7", conv1d(c.embedding + local, c.head[0]));
    conv8 = register_module("conv8", conv1d(c.head[0], c.head[1]));
    dropout = register_module("dropout", nn::Dropout(nn::DropoutOptions(c.dropout)));
    classifier = register_module("classifier",
                                 nn::Conv1d(nn::Conv1dOptions(c.head[1], c.classes, 1).bias(true)));
  }

  // x: B x F x N (F = in_features; the first three are the block-centred xyz, on which the
  // first neighbourhoods are found) -> B x classes x N.
  torch::Tensor forward(const torch::Tensor& x) {
    const int k = config.k;
    const auto N = x.size(2);
    // Training builds every edge's features (autograd through the published form); inference
    // runs each block's first layer per point (edge_layer_by_point).
    const auto edge_layer = [&](nn::Sequential& block, const torch::Tensor& in,
                                const torch::Tensor& knn_on) {
      return is_training() ? block->forward(edge_features(in, knn_on, k))
                           : edge_layer_by_point(block, in, knn_on, k);
    };
    torch::Tensor h = conv2->forward(edge_layer(conv1, x, x.slice(1, 0, 3)));
    const torch::Tensor x1 = std::get<0>(h.max(-1));
    h = conv4->forward(edge_layer(conv3, x1, x1));
    const torch::Tensor x2 = std::get<0>(h.max(-1));
    h = edge_layer(conv5, x2, x2);
    const torch::Tensor x3 = std::get<0>(h.max(-1));
    const torch::Tensor local = torch::cat({x1, x2, x3}, 1);
    torch::Tensor global = std::get<0>(conv6->forward(local).max(-1, true));
    global = global.expand({-1, -1, N});
    h = conv8->forward(conv7->forward(torch::cat({global, local}, 1)));
    return classifier->forward(dropout->forward(h));
  }

  DgcnnConfig config;
  nn::Sequential conv1{nullptr}, conv2{nullptr}, conv3{nullptr}, conv4{nullptr}, conv5{nullptr};
  nn::Sequential conv6{nullptr}, conv7{nullptr}, conv8{nullptr};
  nn::Dropout dropout{nullptr};
  nn::Conv1d classifier{nullptr};
};
TORCH_MODULE(DgcnnNet);

void check_config(const DgcnnConfig& c, const std::string& source) {
  auto bad = [&](const std::string& field, const std::string& expected) {
    return ModelError(source + ": " + field + ": expected " + expected);
  };
  if (c.in_features < 3) throw bad("in_features", "at least 3 (xyz first)");
  if (c.classes < 2) throw bad("classes", "at least 2");
  if (c.k < 1 || c.k > 64) throw bad("k", "1 to 64 neighbours");
  if (c.edge.size() != 5) throw bad("edge", "five widths (EdgeConv 1: two, 2: two, 3: one)");
  for (int w : c.edge)
    if (w < 1 || w > 4096) throw bad("edge", "widths of 1 to 4096");
  if (c.embedding < 1 || c.embedding > 8192) throw bad("embedding", "1 to 8192");
  if (c.head.size() != 2 || c.head[0] < 1 || c.head[1] < 1) throw bad("head", "two widths");
  if (!(c.dropout >= 0 && c.dropout < 1)) throw bad("dropout", "a probability in [0, 1)");
  if (c.points < c.k || c.points > 65536) throw bad("points", "k to 65536 points per block");
}

torch::Tensor block_tensor(const std::vector<float>& features, int blocks, const DgcnnConfig& c) {
  const auto expected = size_t(blocks) * size_t(c.points) * size_t(c.in_features);
  if (features.size() != expected) {
    throw std::invalid_argument("segmenter: expected " + std::to_string(blocks) + " blocks of " +
                                std::to_string(c.points) + " points x " +
                                std::to_string(c.in_features) + " features");
  }
  return torch::from_blob(const_cast<float*>(features.data()), {blocks, c.points, c.in_features},
                          torch::kFloat32)
      .permute({0, 2, 1})
      .contiguous();
}

}  // namespace

namespace dgcnn_detail {

std::vector<std::int64_t> knn(const std::vector<float>& x, int channels, int points, int k) {
  const torch::Tensor t =
      torch::from_blob(const_cast<float*>(x.data()), {1, channels, points}, torch::kFloat32);
  const torch::Tensor idx = rescue::knn(t, k).contiguous();
  return std::vector<std::int64_t>(idx.data_ptr<std::int64_t>(),
                                   idx.data_ptr<std::int64_t>() + idx.numel());
}

std::vector<float> edge_features(const std::vector<float>& x, int channels, int points, int k) {
  const torch::Tensor t =
      torch::from_blob(const_cast<float*>(x.data()), {1, channels, points}, torch::kFloat32);
  const torch::Tensor e = rescue::edge_features(t, t, k).contiguous();
  return std::vector<float>(e.data_ptr<float>(), e.data_ptr<float>() + e.numel());
}

std::vector<std::int64_t> knn_by_topk(const std::vector<float>& x, int channels, int points,
                                      int k) {
  const torch::Tensor t =
      torch::from_blob(const_cast<float*>(x.data()), {1, channels, points}, torch::kFloat32);
  const torch::Tensor inner = torch::matmul(t.transpose(2, 1), t);
  const torch::Tensor xx = (t * t).sum(1, true);
  const torch::Tensor idx =
      std::get<1>((2 * inner - xx - xx.transpose(2, 1)).topk(k, -1)).contiguous();
  return std::vector<std::int64_t>(idx.data_ptr<std::int64_t>(),
                                   idx.data_ptr<std::int64_t>() + idx.numel());
}

float edge_layer_forms_difference(int channels, int out_channels, int points, int k,
                                  std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(seed);
  nn::Sequential block = conv2d(2 * channels, out_channels);
  auto bn = block[1]->as<nn::BatchNorm2d>();
  bn->running_mean.uniform_(-0.5, 0.5);
  bn->running_var.uniform_(0.5, 2.0);
  bn->weight.uniform_(-1.5, 1.5);  // negative scales too
  bn->bias.uniform_(-0.5, 0.5);
  block->eval();
  const torch::Tensor x = torch::randn({2, channels, points});
  const torch::Tensor per_edge = block->forward(rescue::edge_features(x, x, k));
  const torch::Tensor per_point = edge_layer_by_point(block, x, x, k);
  return (per_edge - per_point).abs().max().item<float>();
}

}  // namespace dgcnn_detail

void set_torch_threads(int threads) {
  torch::set_num_threads(std::max(1, threads));
}

DgcnnConfig dgcnn_published() {
  return DgcnnConfig{};
}

DgcnnConfig dgcnn_slim() {
  DgcnnConfig c;
  c.name = "slim";
  c.k = 16;
  c.edge = {32, 32, 32, 32, 32};
  c.embedding = 256;
  c.head = {128, 64};
  c.points = 1024;
  return c;
}

nlohmann::json config_to_json(const DgcnnConfig& c) {
  return {{"name", c.name},       {"in_features", c.in_features},
          {"classes", c.classes}, {"k", c.k},
          {"edge", c.edge},       {"embedding", c.embedding},
          {"head", c.head},       {"dropout", c.dropout},
          {"points", c.points}};
}

DgcnnConfig config_from_json(const nlohmann::json& j, const std::string& source) {
  DgcnnConfig c;
  auto field = [&](const char* name, auto& out) {
    if (!j.contains(name)) throw ModelError(source + ": config: missing field " + name);
    try {
      j.at(name).get_to(out);
    } catch (const nlohmann::json::exception&) {
      throw ModelError(source + ": config: " + name + ": wrong type");
    }
  };
  if (!j.is_object()) throw ModelError(source + ": config: expected an object");
  field("name", c.name);
  field("in_features", c.in_features);
  field("classes", c.classes);
  field("k", c.k);
  field("edge", c.edge);
  field("embedding", c.embedding);
  field("head", c.head);
  field("dropout", c.dropout);
  field("points", c.points);
  check_config(c, source + ": config");
  return c;
}

struct Segmenter::Impl {
  DgcnnConfig config;
  nlohmann::json manifest;
  DgcnnNet net{nullptr};
};

Segmenter::Segmenter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Segmenter::Segmenter(Segmenter&&) noexcept = default;
Segmenter& Segmenter::operator=(Segmenter&&) noexcept = default;
Segmenter::~Segmenter() = default;

const DgcnnConfig& Segmenter::config() const {
  return impl_->config;
}
const nlohmann::json& Segmenter::manifest() const {
  return impl_->manifest;
}

Segmenter Segmenter::untrained(const DgcnnConfig& config, std::uint64_t seed) {
  check_config(config, "config");
  torch::manual_seed(seed);
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->net = DgcnnNet(config);
  impl->net->eval();
  impl->manifest = {{"format", "rescue-dgcnn/1"}, {"config", config_to_json(config)}};
  return Segmenter(std::move(impl));
}

Segmenter Segmenter::load(const std::filesystem::path& weights) {
  const nlohmann::json manifest = read_manifest(weights, "rescue-dgcnn/1");
  const DgcnnConfig config = config_from_json(manifest["config"], manifest_path(weights).string());
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->manifest = manifest;
  impl->net = DgcnnNet(config);
  load_checked_weights(impl->net, weights,
                       config.name + ", " + std::to_string(config.classes) + " classes");
  impl->net->eval();
  return Segmenter(std::move(impl));
}

std::vector<float> Segmenter::logits(const std::vector<float>& features, int blocks) const {
  torch::NoGradGuard no_grad;
  const torch::Tensor x = block_tensor(features, blocks, impl_->config);
  const torch::Tensor out = impl_->net->forward(x).permute({0, 2, 1}).contiguous();
  return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
}

std::vector<std::uint8_t> Segmenter::predict(const std::vector<float>& features) const {
  const std::vector<float> scores = logits(features, 1);
  const int classes = impl_->config.classes;
  std::vector<std::uint8_t> labels(scores.size() / size_t(classes));
  for (size_t i = 0; i < labels.size(); ++i) {
    const float* s = &scores[i * size_t(classes)];
    labels[i] = std::uint8_t(std::max_element(s, s + classes) - s);
  }
  return labels;
}

size_t Segmenter::parameter_count() const {
  size_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += size_t(p.numel());
  return n;
}

namespace {

// A batch: `points` of each block's points (a random subset when the block has more), as
// B x F x N features and B x N labels (kSegIgnore as -100, torch's ignore index).
std::pair<torch::Tensor, torch::Tensor> make_batch(const BlockFile& file,
                                                   const std::vector<size_t>& blocks, int points,
                                                   Rng* rng) {
  const int F = kSegFeatures;
  const int per_block = file.points_per_block;
  std::vector<float> x(blocks.size() * size_t(points) * F);
  std::vector<int64_t> y(blocks.size() * size_t(points));
  std::vector<int> order(static_cast<size_t>(per_block));
  for (size_t b = 0; b < blocks.size(); ++b) {
    const Block& block = file.blocks[blocks[b]];
    for (int i = 0; i < per_block; ++i) order[size_t(i)] = i;
    if (points < per_block) {
      for (int i = 0; i < points; ++i) {  // partial Fisher-Yates (deterministic without rng)
        const int j = rng ? i + int(rng->uniform() * double(per_block - i))
                          : int((std::int64_t(i) * per_block) / points);
        std::swap(order[size_t(i)], order[size_t(std::min(j, per_block - 1))]);
      }
    }
    for (int i = 0; i < points; ++i) {
      const int src = order[size_t(i % per_block)];
      std::copy_n(&block.features[size_t(src) * F], F, &x[(b * size_t(points) + size_t(i)) * F]);
      const std::uint8_t l = block.labels[size_t(src)];
      y[b * size_t(points) + size_t(i)] = l < kSegClassCount ? l : -100;
    }
  }
  const auto B = int64_t(blocks.size());
  torch::Tensor xt =
      torch::from_blob(x.data(), {B, points, F}, torch::kFloat32).permute({0, 2, 1}).contiguous();
  torch::Tensor yt = torch::from_blob(y.data(), {B, points}, torch::kInt64).clone();
  return {xt, yt};
}

SegScores evaluate(DgcnnNet& net, const BlockFile& file, int points) {
  torch::NoGradGuard no_grad;
  net->eval();
  SegScores scores;
  for (size_t start = 0; start < file.blocks.size(); start += 8) {
    std::vector<size_t> ids;
    for (size_t i = start; i < std::min(file.blocks.size(), start + 8); ++i) ids.push_back(i);
    auto [x, y] = make_batch(file, ids, points, nullptr);
    const torch::Tensor pred = net->forward(x).argmax(1).to(torch::kUInt8).contiguous();
    const torch::Tensor truth = y.clamp(-1, 254).to(torch::kInt16).contiguous();
    std::vector<std::uint8_t> p(pred.data_ptr<std::uint8_t>(),
                                pred.data_ptr<std::uint8_t>() + pred.numel());
    std::vector<std::uint8_t> t(size_t(truth.numel()));
    for (size_t i = 0; i < t.size(); ++i) {
      const int16_t v = truth.data_ptr<int16_t>()[i];
      t[i] = v < 0 ? kSegIgnore : std::uint8_t(v);
    }
    scores.add(t, p);
  }
  scores.finish();
  net->train();
  return scores;
}

}  // namespace

TrainResult train_segmenter(const TrainOptions& o) {
  check_config(o.config, "config");
  torch::set_num_threads(std::max(1, o.threads));
  const BlockFile train = load_block_file(o.train_path);
  const BlockFile val = load_block_file(o.val_path);
  if (train.blocks.empty()) throw std::runtime_error(o.train_path.string() + ": no blocks");
  const int points = std::min(o.config.points, train.points_per_block);
  torch::manual_seed(o.seed);
  DgcnnNet net(o.config);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  // Class weights: inverse square root of the classes' frequencies, mean 1.
  double counts[kSegClassCount] = {};
  for (const Block& b : train.blocks)
    for (std::uint8_t l : b.labels)
      if (l < kSegClassCount) ++counts[l];
  std::vector<float> weights(kSegClassCount);
  double sum = 0;
  for (int c = 0; c < kSegClassCount; ++c)
    sum += weights[size_t(c)] = float(1.0 / std::sqrt(counts[c] + 1.0));
  for (float& w : weights) w = float(w * kSegClassCount / sum);
  const torch::Tensor class_weights = torch::tensor(weights);

  TrainResult result;
  int first_epoch = 1;
  const std::filesystem::path ckpt = o.out.string() + ".ckpt";
  if (o.resume && std::filesystem::exists(ckpt)) {
    const TrainingProgress p = load_checkpoint(ckpt, net, optimizer);
    first_epoch = p.epoch + 1;
    result.best_val_mean_iou = p.best_score;
    result.best_epoch = p.best_epoch;
  }
  const auto t_start = std::chrono::steady_clock::now();
  net->train();
  for (int epoch = first_epoch; epoch <= o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    // Each epoch's batches come from its own stream, so a resumed run draws what an unbroken
    // one would; the learning rate follows the epoch the same way.
    Rng rng(derive_seed(o.seed, "train-seg") + std::uint64_t(epoch));
    const double lr =
        o.lr_drop_epoch > 0 && epoch >= o.lr_drop_epoch ? 0.1 * o.learning_rate : o.learning_rate;
    set_learning_rate(optimizer, lr);
    const std::vector<size_t> order = shuffled_order(train.blocks.size(), rng);
    size_t steps = (order.size() + size_t(o.batch) - 1) / size_t(o.batch);
    if (o.max_steps_per_epoch > 0) steps = std::min(steps, size_t(o.max_steps_per_epoch));
    double loss_sum = 0;
    std::int64_t correct = 0, counted = 0;
    for (size_t s = 0; s < steps; ++s) {
      std::vector<size_t> ids(
          order.begin() + std::ptrdiff_t(s * size_t(o.batch)),
          order.begin() + std::ptrdiff_t(std::min(order.size(), (s + 1) * size_t(o.batch))));
      auto [x, y] = make_batch(train, ids, points, &rng);
      optimizer.zero_grad();
      const torch::Tensor out = net->forward(x);
      const torch::Tensor loss =
          torch::nn::functional::cross_entropy(out, y,
                                               torch::nn::functional::CrossEntropyFuncOptions()
                                                   .weight(class_weights)
                                                   .ignore_index(-100));
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      const torch::Tensor valid = y.ne(-100);
      correct += out.argmax(1).eq(y).logical_and(valid).sum().item<int64_t>();
      counted += valid.sum().item<int64_t>();
      if (o.progress_bar) print_progress(epoch, o.epochs, s + 1, steps, loss_sum / double(s + 1));
    }
    if (o.progress_bar) std::fprintf(stderr, "\n");
    const SegScores v = evaluate(net, val, points);
    EpochResult e;
    e.epoch = epoch;
    e.loss = loss_sum / double(steps);
    e.train_accuracy = counted ? double(correct) / double(counted) : 0.0;
    e.val_mean_iou = v.mean_iou;
    e.val_accuracy = v.overall_accuracy;
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.epochs.push_back(e);
    if (v.mean_iou > result.best_val_mean_iou || result.best_epoch == 0) {
      result.best_val_mean_iou = v.mean_iou;
      result.best_epoch = epoch;
      // The best weights so far, then their manifest (both atomically).
      nlohmann::json iou = nlohmann::json::object();
      for (int c = 0; c < kSegClassCount; ++c) iou[seg_class_name(c)] = v.iou[c];
      const nlohmann::json manifest = {
          {"format", "rescue-dgcnn/1"},
          {"config", config_to_json(o.config)},
          {"train",
           {{"file", o.train_path.filename().string()},
            {"arenas", train.arenas},
            {"blocks", train.blocks.size()}}},
          {"val",
           {{"file", o.val_path.filename().string()},
            {"arenas", val.arenas},
            {"blocks", val.blocks.size()}}},
          {"seed", o.seed},
          {"epoch", epoch},
          {"epochs", o.epochs},
          {"batch", o.batch},
          {"learning_rate", o.learning_rate},
          {"lr_drop_epoch", o.lr_drop_epoch},
          {"val_scores",
           {{"mean_iou", v.mean_iou}, {"overall_accuracy", v.overall_accuracy}, {"iou", iou}}}};
      save_weights(net, o.out, manifest);
    }
    save_checkpoint(ckpt, net, optimizer, {epoch, result.best_val_mean_iou, result.best_epoch});
    if (o.on_epoch) {
      char line[256];
      std::snprintf(line, sizeof line,
                    "epoch %d/%d: loss %.4f, train accuracy %.3f, val mean IoU %.3f, val accuracy "
                    "%.3f, %.0f s%s",
                    epoch, o.epochs, e.loss, e.train_accuracy, e.val_mean_iou, e.val_accuracy,
                    e.seconds, result.best_epoch == epoch ? " (best so far: saved)" : "");
      o.on_epoch(line);
    }
  }
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace rescue
