// libtorch's side of the victim detector.
#include "perception/victim_detector.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/random.hpp"
#include "perception/torch_weights.hpp"

namespace rescue {

namespace {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

constexpr int kStride = 8;        // the head's cell size in input pixels
constexpr int kBoxOutputs = 5;    // per anchor: objectness, x, y, log w, log h
constexpr double kBoxWeight = 2;  // box error against objectness error

nn::Sequential conv_bn(int in, int out, int kernel, int stride) {
  return nn::Sequential(
      nn::Conv2d(nn::Conv2dOptions(in, out, kernel).stride(stride).padding(kernel / 2).bias(false)),
      nn::BatchNorm2d(out), nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.1)));
}

// A stride-2 convolution and a stride-1 one, each with BatchNorm and LeakyReLU.
nn::Sequential down_block(int in, int out) {
  nn::Sequential block = conv_bn(in, out, 3, 2);
  block->extend(*conv_bn(out, out, 3, 1));
  return block;
}

struct DetectorNetImpl : nn::Module {
  explicit DetectorNetImpl(const DetectorConfig& c) {
    const auto& w = c.widths;
    s2 = register_module("s2", conv_bn(3, w[0], 3, 2));
    s4 = register_module("s4", conv_bn(w[0], w[1], 3, 2));
    s8 = register_module("s8", down_block(w[1], w[2]));
    s16 = register_module("s16", down_block(w[2], w[3]));
    s32 = register_module("s32", down_block(w[3], w[4]));
    lateral32 = register_module("lateral32", conv_bn(w[4], w[3], 1, 1));
    lateral16 = register_module("lateral16", conv_bn(w[3], c.head_width, 1, 1));
    lateral8 = register_module("lateral8", conv_bn(w[2], c.head_width, 1, 1));
    head = register_module("head", conv_bn(c.head_width, c.head_width, 3, 1));
    const int anchors = int(c.anchors.size());
    out = register_module("out",
                          nn::Conv2d(nn::Conv2dOptions(c.head_width, anchors * kBoxOutputs, 1)));
    // Objectness starts at a prior of 1 % (RetinaNet's trick: no flood of negatives' loss).
    torch::NoGradGuard no_grad;
    auto bias = out->bias.view({anchors, kBoxOutputs});
    bias.zero_();
    bias.select(1, 0).fill_(-4.6);
  }

  // x: B x 3 x H x W in [-0.5, 0.5] -> B x (anchors * 5) x H/8 x W/8.
  torch::Tensor forward(const torch::Tensor& x) {
    const torch::Tensor c8 = s8->forward(s4->forward(s2->forward(x)));
    const torch::Tensor c16 = s16->forward(c8);
    const torch::Tensor c32 = s32->forward(c16);
    auto up = [](const torch::Tensor& t, const torch::Tensor& like) {
      return F::interpolate(t, F::InterpolateFuncOptions()
                                   .size(std::vector<int64_t>{like.size(2), like.size(3)})
                                   .mode(torch::kNearest));
    };
    const torch::Tensor p16 = c16 + up(lateral32->forward(c32), c16);
    const torch::Tensor p8 = lateral8->forward(c8) + up(lateral16->forward(p16), c8);
    return out->forward(head->forward(p8));
  }

  nn::Sequential s2{nullptr}, s4{nullptr}, s8{nullptr}, s16{nullptr}, s32{nullptr};
  nn::Sequential lateral32{nullptr}, lateral16{nullptr}, lateral8{nullptr}, head{nullptr};
  nn::Conv2d out{nullptr};
};
TORCH_MODULE(DetectorNet);

void check_config(const DetectorConfig& c, const std::string& source) {
  auto bad = [&](const std::string& field, const std::string& expected) {
    return ModelError(source + ": " + field + ": expected " + expected);
  };
  if (c.input_width < 32 || c.input_width > 2048 || c.input_width % 32 != 0)
    throw bad("input_width", "a multiple of 32 from 32 to 2048");
  if (c.input_height < 32 || c.input_height > 2048 || c.input_height % 8 != 0)
    throw bad("input_height", "a multiple of 8 from 32 to 2048");
  if (c.widths.size() != 5) throw bad("widths", "five widths (strides 2 to 32)");
  for (int w : c.widths)
    if (w < 1 || w > 1024) throw bad("widths", "widths of 1 to 1024");
  if (c.head_width < 1 || c.head_width > 1024) throw bad("head_width", "1 to 1024");
  if (c.anchors.empty() || c.anchors.size() > 9) throw bad("anchors", "1 to 9 anchor boxes");
  for (const auto& a : c.anchors)
    if (!(a[0] > 0 && a[1] > 0)) throw bad("anchors", "positive widths and heights");
  if (!(c.score_threshold > 0 && c.score_threshold < 1))
    throw bad("score_threshold", "a number in (0, 1)");
  if (!(c.nms_iou > 0 && c.nms_iou <= 1)) throw bad("nms_iou", "a number in (0, 1]");
}

// A batch of images of the input size as B x 3 x H x W floats in [-0.5, 0.5].
torch::Tensor image_tensor(const std::vector<const ColorImage*>& images, int width, int height) {
  torch::Tensor t = torch::empty({int64_t(images.size()), 3, height, width});
  float* data = t.data_ptr<float>();
  const size_t plane = size_t(width) * size_t(height);
  for (size_t b = 0; b < images.size(); ++b) {
    const ColorImage& image = *images[b];
    float* r = data + b * 3 * plane;
    float* g = r + plane;
    float* bl = g + plane;
    for (size_t i = 0; i < plane; ++i) {
      const Rgb8 p = image.pixels[i];
      r[i] = p.r / 255.0f - 0.5f;
      g[i] = p.g / 255.0f - 0.5f;
      bl[i] = p.b / 255.0f - 0.5f;
    }
  }
  return t;
}

// The network's output decoded into boxes (input pixels) and scores: B x (A H W) x 4 and
// B x (A H W).
std::pair<torch::Tensor, torch::Tensor> decode(const torch::Tensor& out, const DetectorConfig& c) {
  const int64_t B = out.size(0), A = int64_t(c.anchors.size()), H = out.size(2), W = out.size(3);
  const torch::Tensor o = out.view({B, A, kBoxOutputs, H, W});
  const torch::Tensor gx = torch::arange(W, torch::kFloat32).view({1, 1, 1, W});
  const torch::Tensor gy = torch::arange(H, torch::kFloat32).view({1, 1, H, 1});
  std::vector<float> aw, ah;
  for (const auto& a : c.anchors) aw.push_back(a[0]), ah.push_back(a[1]);
  const torch::Tensor anchor_w = torch::tensor(aw).view({1, A, 1, 1});
  const torch::Tensor anchor_h = torch::tensor(ah).view({1, A, 1, 1});
  const torch::Tensor cx = (gx + torch::sigmoid(o.select(2, 1))) * kStride;
  const torch::Tensor cy = (gy + torch::sigmoid(o.select(2, 2))) * kStride;
  const torch::Tensor w = anchor_w * torch::exp(o.select(2, 3).clamp(-6, 4));
  const torch::Tensor h = anchor_h * torch::exp(o.select(2, 4).clamp(-6, 4));
  const torch::Tensor boxes =
      torch::stack({cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h}, -1).view({B, -1, 4});
  const torch::Tensor scores = torch::sigmoid(o.select(2, 0)).reshape({B, -1});
  return {boxes, scores};
}

std::vector<Detection> detections_of(const float* boxes, const float* scores, int64_t n,
                                     float min_score, float nms_iou, float scale) {
  std::vector<Detection> found;
  for (int64_t i = 0; i < n; ++i) {
    if (scores[i] < min_score) continue;
    const float* b = boxes + 4 * i;
    found.push_back({{b[0] * scale, b[1] * scale, b[2] * scale, b[3] * scale}, scores[i]});
  }
  return non_maximum_suppression(std::move(found), nms_iou);
}

}  // namespace

nlohmann::json detector_config_to_json(const DetectorConfig& c) {
  nlohmann::json anchors = nlohmann::json::array();
  for (const auto& a : c.anchors) anchors.push_back({a[0], a[1]});
  return {{"name", c.name},
          {"input_width", c.input_width},
          {"input_height", c.input_height},
          {"widths", c.widths},
          {"head_width", c.head_width},
          {"anchors", anchors},
          {"score_threshold", c.score_threshold},
          {"nms_iou", c.nms_iou}};
}

DetectorConfig detector_config_from_json(const nlohmann::json& j, const std::string& source) {
  DetectorConfig c;
  try {
    c.name = j.at("name").get<std::string>();
    c.input_width = j.at("input_width").get<int>();
    c.input_height = j.at("input_height").get<int>();
    c.widths = j.at("widths").get<std::vector<int>>();
    c.head_width = j.at("head_width").get<int>();
    c.anchors.clear();
    for (const auto& a : j.at("anchors"))
      c.anchors.push_back({a.at(0).get<float>(), a.at(1).get<float>()});
    c.score_threshold = j.at("score_threshold").get<float>();
    c.nms_iou = j.at("nms_iou").get<float>();
  } catch (const nlohmann::json::exception& e) {
    throw ModelError(source + ": config: " + e.what());
  }
  check_config(c, source);
  return c;
}

struct VictimDetector::Impl {
  DetectorConfig config;
  nlohmann::json manifest;
  mutable DetectorNet net{nullptr};
  mutable ColorImage scaled;  // the input-size image, reused
};

VictimDetector::VictimDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VictimDetector::VictimDetector(VictimDetector&&) noexcept = default;
VictimDetector& VictimDetector::operator=(VictimDetector&&) noexcept = default;
VictimDetector::~VictimDetector() = default;

const DetectorConfig& VictimDetector::config() const {
  return impl_->config;
}
const nlohmann::json& VictimDetector::manifest() const {
  return impl_->manifest;
}

size_t VictimDetector::parameter_count() const {
  size_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += size_t(p.numel());
  return n;
}

VictimDetector VictimDetector::untrained(const DetectorConfig& config, std::uint64_t seed) {
  check_config(config, "config");
  torch::manual_seed(seed);
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->net = DetectorNet(config);
  impl->net->eval();
  impl->manifest = {{"format", "rescue-detector/1"}, {"config", detector_config_to_json(config)}};
  return VictimDetector(std::move(impl));
}

VictimDetector VictimDetector::load(const std::filesystem::path& weights) {
  const nlohmann::json manifest = read_manifest(weights, "rescue-detector/1");
  const DetectorConfig config =
      detector_config_from_json(manifest["config"], manifest_path(weights).string());
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->manifest = manifest;
  impl->net = DetectorNet(config);
  load_checked_weights(impl->net, weights,
                       config.name + ", " + std::to_string(config.anchors.size()) + " anchors");
  impl->net->eval();
  return VictimDetector(std::move(impl));
}

std::vector<Detection> VictimDetector::detect(const ColorImage& image, float min_score) const {
  const DetectorConfig& c = impl_->config;
  const int factor = image.width / c.input_width;
  if (factor < 1 || image.width != factor * c.input_width ||
      image.height != factor * c.input_height) {
    throw std::invalid_argument(
        "detector: a " + std::to_string(image.width) + " x " + std::to_string(image.height) +
        " image is not a whole multiple of " + std::to_string(c.input_width) + " x " +
        std::to_string(c.input_height));
  }
  const ColorImage* input = &image;
  if (factor > 1) {
    ColorImage& s = impl_->scaled;
    if (s.width != c.input_width || s.height != c.input_height)
      s = ColorImage(c.input_width, c.input_height);
    const int n = factor * factor;
    for (int v = 0; v < s.height; ++v) {
      for (int u = 0; u < s.width; ++u) {
        int r = 0, g = 0, b = 0;
        for (int dv = 0; dv < factor; ++dv)
          for (int du = 0; du < factor; ++du) {
            const Rgb8 p = image.at(u * factor + du, v * factor + dv);
            r += p.r, g += p.g, b += p.b;
          }
        s.at(u, v) = Rgb8{std::uint8_t((r + n / 2) / n), std::uint8_t((g + n / 2) / n),
                          std::uint8_t((b + n / 2) / n)};
      }
    }
    input = &s;
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor out =
      impl_->net->forward(image_tensor({input}, c.input_width, c.input_height));
  auto [boxes, scores] = decode(out, c);
  boxes = boxes.contiguous();
  scores = scores.contiguous();
  return detections_of(boxes.data_ptr<float>(), scores.data_ptr<float>(), scores.size(1),
                       min_score < 0 ? c.score_threshold : min_score, c.nms_iou, float(factor));
}

std::vector<std::array<float, 2>> fit_anchor_boxes(const std::vector<ImageTruth>& truths, int k) {
  std::vector<std::array<float, 2>> sizes;
  for (const ImageTruth& t : truths)
    for (const Box2& b : t.boxes) sizes.push_back({b.width(), b.height()});
  if (sizes.size() < size_t(k)) return {};
  std::sort(sizes.begin(), sizes.end(),
            [](const auto& a, const auto& b) { return a[0] * a[1] < b[0] * b[1]; });
  auto shape_iou = [](const std::array<float, 2>& a, const std::array<float, 2>& b) {
    const float inter = std::min(a[0], b[0]) * std::min(a[1], b[1]);
    return inter / (a[0] * a[1] + b[0] * b[1] - inter);
  };
  // Start from the area quantiles (deterministic), then Lloyd iterations.
  std::vector<std::array<float, 2>> centres;
  for (int i = 0; i < k; ++i)
    centres.push_back(sizes[(size_t(2 * i + 1) * sizes.size()) / size_t(2 * k)]);
  for (int iteration = 0; iteration < 100; ++iteration) {
    std::vector<std::array<double, 3>> sums(size_t(k), {0, 0, 0});
    for (const auto& s : sizes) {
      size_t best = 0;
      for (size_t c = 1; c < centres.size(); ++c)
        if (shape_iou(s, centres[c]) > shape_iou(s, centres[best])) best = c;
      sums[best][0] += s[0], sums[best][1] += s[1], sums[best][2] += 1;
    }
    bool moved = false;
    for (size_t c = 0; c < centres.size(); ++c) {
      if (sums[c][2] == 0) continue;
      const std::array<float, 2> next = {float(sums[c][0] / sums[c][2]),
                                         float(sums[c][1] / sums[c][2])};
      moved = moved || next != centres[c];
      centres[c] = next;
    }
    if (!moved) break;
  }
  std::sort(centres.begin(), centres.end(),
            [](const auto& a, const auto& b) { return a[0] * a[1] < b[0] * b[1]; });
  for (auto& c : centres) c = {std::round(c[0] * 10) / 10, std::round(c[1] * 10) / 10};
  return centres;
}

namespace {

struct Augmented {
  std::vector<ColorImage> images;
  std::vector<ImageTruth> truths;
};

// Enlarges a random part of the image by `scale` (bilinear) to the whole image; boxes follow,
// clipped, and those left with less than 40 % of their area are ignored instead.
void zoom_in(ColorImage& image, ImageTruth& truth, double scale, Rng& rng) {
  const int W = image.width, H = image.height;
  const double ox = rng.uniform() * W * (1 - 1 / scale), oy = rng.uniform() * H * (1 - 1 / scale);
  ColorImage out(W, H);
  for (int v = 0; v < H; ++v) {
    const double y = std::clamp(oy + (v + 0.5) / scale - 0.5, 0.0, H - 1.001);
    const int y0 = int(y);
    const double fy = y - y0;
    for (int u = 0; u < W; ++u) {
      const double x = std::clamp(ox + (u + 0.5) / scale - 0.5, 0.0, W - 1.001);
      const int x0 = int(x);
      const double fx = x - x0;
      const Rgb8 a = image.at(x0, y0), bb = image.at(x0 + 1, y0), c = image.at(x0, y0 + 1),
                 d = image.at(x0 + 1, y0 + 1);
      auto mix = [&](std::uint8_t pa, std::uint8_t pb, std::uint8_t pc, std::uint8_t pd) {
        return std::uint8_t(
            std::lround((1 - fy) * ((1 - fx) * pa + fx * pb) + fy * ((1 - fx) * pc + fx * pd)));
      };
      out.at(u, v) =
          Rgb8{mix(a.r, bb.r, c.r, d.r), mix(a.g, bb.g, c.g, d.g), mix(a.b, bb.b, c.b, d.b)};
    }
  }
  image = std::move(out);
  ImageTruth moved;
  const float s = float(scale);
  auto map = [&](const Box2& box) {
    Box2 m{(box.x0 - float(ox)) * s, (box.y0 - float(oy)) * s, (box.x1 - float(ox)) * s,
           (box.y1 - float(oy)) * s};
    const float full = m.area();
    m = {std::clamp(m.x0, 0.0f, float(W)), std::clamp(m.y0, 0.0f, float(H)),
         std::clamp(m.x1, 0.0f, float(W)), std::clamp(m.y1, 0.0f, float(H))};
    return std::pair{m, full > 0 ? m.area() / full : 0.0f};
  };
  for (const Box2& box : truth.boxes) {
    const auto [m, kept] = map(box);
    if (m.area() <= 0) continue;
    (kept >= 0.4f ? moved.boxes : moved.ignored).push_back(m);
  }
  for (const Box2& box : truth.ignored) {
    const auto [m, kept] = map(box);
    if (m.area() > 0) moved.ignored.push_back(m);
  }
  truth = std::move(moved);
}

// Zoom (half the time), mirror (half the time), brightness, contrast and per-channel gain.
Augmented augment(const std::vector<const ColorImage*>& images,
                  const std::vector<const ImageTruth*>& truths, Rng& rng) {
  Augmented a;
  for (size_t b = 0; b < images.size(); ++b) {
    ColorImage image = *images[b];
    ImageTruth truth = *truths[b];
    if (rng.uniform() < 0.5) zoom_in(image, truth, 1.0 + 0.4 * rng.uniform(), rng);
    const float W = float(image.width);
    if (rng.uniform() < 0.5) {
      for (int v = 0; v < image.height; ++v) {
        Rgb8* row = &image.pixels[size_t(v) * size_t(image.width)];
        std::reverse(row, row + image.width);
      }
      for (auto* list : {&truth.boxes, &truth.ignored})
        for (Box2& box : *list) box = {W - box.x1, box.y0, W - box.x0, box.y1};
    }
    const double contrast = 0.75 + 0.5 * rng.uniform(), brightness = 50.0 * (rng.uniform() - 0.5);
    double gain[3];
    for (double& g : gain) g = 0.9 + 0.2 * rng.uniform();
    std::uint8_t lut[3][256];
    for (int ch = 0; ch < 3; ++ch)
      for (int i = 0; i < 256; ++i)
        lut[ch][i] = std::uint8_t(
            std::clamp(((i - 128.0) * contrast + 128.0 + brightness) * gain[ch], 0.0, 255.0));
    for (Rgb8& p : image.pixels) p = Rgb8{lut[0][p.r], lut[1][p.g], lut[2][p.b]};
    a.images.push_back(std::move(image));
    a.truths.push_back(std::move(truth));
  }
  return a;
}

// YOLO's targets for one batch, and which predictions count as negatives.
struct Targets {
  torch::Tensor objectness, counted, box, box_weight;  // B x A x H x W (box: B x A x 4 x H x W)
};

Targets make_targets(const std::vector<ImageTruth>& truths, const torch::Tensor& pred_boxes,
                     const DetectorConfig& c, int H, int W) {
  const int64_t B = int64_t(truths.size()), A = int64_t(c.anchors.size());
  const size_t cells = size_t(H) * size_t(W), per_image = size_t(A) * cells;
  std::vector<float> obj(size_t(B) * per_image, 0), counted(obj.size(), 1), box(obj.size() * 4, 0),
      weight(obj.size(), 0);
  const torch::Tensor pb = pred_boxes.contiguous();
  const float* p = pb.data_ptr<float>();
  const float image_area = float(c.input_width * c.input_height);
  for (size_t b = 0; b < size_t(B); ++b) {
    const ImageTruth& t = truths[b];
    // Predictions that already overlap a true or an ignored box are no negatives.
    for (size_t k = 0; k < per_image; ++k) {
      const float* q = p + (b * per_image + k) * 4;
      const Box2 pred{q[0], q[1], q[2], q[3]};
      const float cx = 0.5f * (q[0] + q[2]), cy = 0.5f * (q[1] + q[3]);
      bool overlaps = false;
      for (const Box2& g : t.boxes) overlaps = overlaps || iou(pred, g) > 0.5f;
      for (const Box2& g : t.ignored)
        overlaps = overlaps || iou(pred, g) > 0.3f ||
                   (cx >= g.x0 && cx <= g.x1 && cy >= g.y0 && cy <= g.y1);
      if (overlaps) counted[b * per_image + k] = 0;
    }
    for (const Box2& g : t.boxes) {
      const float cx = 0.5f * (g.x0 + g.x1), cy = 0.5f * (g.y0 + g.y1);
      const float w = std::max(1.0f, g.width()), h = std::max(1.0f, g.height());
      const int i = std::clamp(int(cx / kStride), 0, W - 1),
                j = std::clamp(int(cy / kStride), 0, H - 1);
      std::vector<float> shape(static_cast<size_t>(A));
      size_t best = 0;
      for (size_t a = 0; a < size_t(A); ++a) {
        const float aw = c.anchors[a][0], ah = c.anchors[a][1];
        const float inter = std::min(w, aw) * std::min(h, ah);
        shape[a] = inter / (w * h + aw * ah - inter);
        if (shape[a] > shape[best]) best = a;
      }
      for (size_t a = 0; a < size_t(A); ++a) {
        if (a != best && shape[a] < 0.5f) continue;
        const size_t k = b * per_image + a * cells + size_t(j) * size_t(W) + size_t(i);
        obj[k] = 1;
        counted[k] = 1;
        weight[k] = 2.0f - w * h / image_area;
        const size_t base = (b * size_t(A) + a) * 4 * cells + size_t(j) * size_t(W) + size_t(i);
        box[base] = cx / kStride - float(i);
        box[base + cells] = cy / kStride - float(j);
        box[base + 2 * cells] = std::log(w / c.anchors[a][0]);
        box[base + 3 * cells] = std::log(h / c.anchors[a][1]);
      }
    }
  }
  Targets targets;
  targets.objectness = torch::tensor(obj).view({B, A, H, W});
  targets.counted = torch::tensor(counted).view({B, A, H, W});
  targets.box = torch::tensor(box).view({B, A, 4, H, W});
  targets.box_weight = torch::tensor(weight).view({B, A, H, W});
  return targets;
}

DetectionScores evaluate(DetectorNet& net, const DetectorConfig& c,
                         const std::vector<ColorImage>& images,
                         const std::vector<ImageTruth>& truths) {
  torch::NoGradGuard no_grad;
  net->eval();
  std::vector<std::vector<Detection>> found;
  for (size_t start = 0; start < images.size(); start += 16) {
    std::vector<const ColorImage*> batch;
    for (size_t i = start; i < std::min(images.size(), start + 16); ++i)
      batch.push_back(&images[i]);
    auto [boxes, scores] =
        decode(net->forward(image_tensor(batch, c.input_width, c.input_height)), c);
    boxes = boxes.contiguous();
    scores = scores.contiguous();
    const int64_t n = scores.size(1);
    for (size_t b = 0; b < batch.size(); ++b)
      found.push_back(detections_of(boxes.data_ptr<float>() + int64_t(b) * n * 4,
                                    scores.data_ptr<float>() + int64_t(b) * n, n, 0.01f, c.nms_iou,
                                    1.0f));
  }
  net->train();
  return score_detections(found, truths, 0.5f, c.score_threshold);
}

}  // namespace

DetectorTrainResult train_detector(DetectorTrainOptions o) {
  if (o.train_images.empty() || o.train_images.size() != o.train_truths.size())
    throw std::invalid_argument("train-det: no training images, or not one truth per image");
  if (o.fit_anchors && !o.resume) {
    const auto anchors = fit_anchor_boxes(o.train_truths, int(o.config.anchors.size()));
    if (!anchors.empty()) o.config.anchors = anchors;
  }
  check_config(o.config, "config");
  for (const auto* list : {&o.train_images, &o.val_images})
    for (const ColorImage& image : *list)
      if (image.width != o.config.input_width || image.height != o.config.input_height)
        throw std::invalid_argument("train-det: an image is not of the network's input size");
  torch::set_num_threads(std::max(1, o.threads));
  torch::manual_seed(o.seed);
  const std::filesystem::path ckpt = o.out.string() + ".ckpt";
  DetectorTrainResult result;
  int first_epoch = 1;
  if (o.resume && std::filesystem::exists(ckpt)) {
    torch::serialize::InputArchive archive;
    archive.load_from(ckpt.string());
    torch::Tensor config_t;
    archive.read("anchors", config_t);
    o.config.anchors.clear();
    for (int64_t a = 0; a < config_t.size(0); ++a)
      o.config.anchors.push_back({config_t[a][0].item<float>(), config_t[a][1].item<float>()});
  }
  DetectorNet net(o.config);
  torch::optim::Adam optimizer(net->parameters(),
                               torch::optim::AdamOptions(o.learning_rate).weight_decay(5e-5));
  if (o.resume && std::filesystem::exists(ckpt)) {
    const TrainingProgress p = load_checkpoint(ckpt, net, optimizer);
    first_epoch = p.epoch + 1;
    result.best_val_ap = p.best_score;
    result.best_epoch = p.best_epoch;
  }
  const auto t_start = std::chrono::steady_clock::now();
  const int H = o.config.input_height / kStride, W = o.config.input_width / kStride;
  const int64_t A = int64_t(o.config.anchors.size());
  size_t train_boxes = 0, val_boxes = 0;
  for (const auto& t : o.train_truths) train_boxes += t.boxes.size();
  for (const auto& t : o.val_truths) val_boxes += t.boxes.size();
  net->train();
  for (int epoch = first_epoch; epoch <= o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    Rng rng(derive_seed(o.seed, "train-det") + std::uint64_t(epoch));
    const double lr =
        o.lr_drop_epoch > 0 && epoch >= o.lr_drop_epoch ? 0.1 * o.learning_rate : o.learning_rate;
    set_learning_rate(optimizer, lr);
    const std::vector<size_t> order = shuffled_order(o.train_images.size(), rng);
    size_t steps = order.size() / size_t(o.batch);
    if (steps == 0) steps = 1;
    if (o.max_steps_per_epoch > 0) steps = std::min(steps, size_t(o.max_steps_per_epoch));
    double loss_sum = 0, obj_sum = 0, box_sum = 0;
    for (size_t s = 0; s < steps; ++s) {
      std::vector<const ColorImage*> images;
      std::vector<const ImageTruth*> truths;
      for (size_t i = s * size_t(o.batch); i < std::min(order.size(), (s + 1) * size_t(o.batch));
           ++i) {
        images.push_back(&o.train_images[order[i]]);
        truths.push_back(&o.train_truths[order[i]]);
      }
      Augmented batch = augment(images, truths, rng);
      std::vector<const ColorImage*> pointers;
      for (const ColorImage& image : batch.images) pointers.push_back(&image);
      const torch::Tensor x = image_tensor(pointers, o.config.input_width, o.config.input_height);
      optimizer.zero_grad();
      const torch::Tensor out = net->forward(x);
      const auto B = out.size(0);
      torch::Tensor pred_boxes;
      {
        torch::NoGradGuard no_grad;
        pred_boxes = decode(out.detach(), o.config).first;
      }
      const Targets t = make_targets(batch.truths, pred_boxes, o.config, H, W);
      const torch::Tensor v = out.view({B, A, kBoxOutputs, H, W});
      const torch::Tensor obj_loss =
          F::binary_cross_entropy_with_logits(
              v.select(2, 0), t.objectness,
              F::BinaryCrossEntropyWithLogitsFuncOptions().weight(t.counted).reduction(
                  torch::kSum)) /
          double(B);
      const torch::Tensor xy = torch::sigmoid(v.slice(2, 1, 3));
      const torch::Tensor wh = v.slice(2, 3, 5);
      const torch::Tensor err =
          (xy - t.box.slice(2, 0, 2)).pow(2).sum(2) + (wh - t.box.slice(2, 2, 4)).pow(2).sum(2);
      const torch::Tensor box_loss = kBoxWeight * (err * t.box_weight).sum() / double(B);
      const torch::Tensor loss = obj_loss + box_loss;
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      obj_sum += obj_loss.item<double>();
      box_sum += box_loss.item<double>();
      if (o.progress_bar) print_progress(epoch, o.epochs, s + 1, steps, loss_sum / double(s + 1));
    }
    if (o.progress_bar) std::fprintf(stderr, "\n");
    const DetectionScores val = evaluate(net, o.config, o.val_images, o.val_truths);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool best = val.average_precision > result.best_val_ap || result.best_epoch == 0;
    if (best) {
      result.best_val_ap = val.average_precision;
      result.best_epoch = epoch;
      const nlohmann::json manifest = {
          {"format", "rescue-detector/1"},
          {"config", detector_config_to_json(o.config)},
          {"train",
           {{"data", o.train_name}, {"images", o.train_images.size()}, {"boxes", train_boxes}}},
          {"val", {{"data", o.val_name}, {"images", o.val_images.size()}, {"boxes", val_boxes}}},
          {"seed", o.seed},
          {"epoch", epoch},
          {"epochs", o.epochs},
          {"batch", o.batch},
          {"learning_rate", o.learning_rate},
          {"lr_drop_epoch", o.lr_drop_epoch},
          {"val_scores",
           {{"ap50", val.average_precision},
            {"precision", val.precision},
            {"recall", val.recall},
            {"at_score", o.config.score_threshold}}}};
      save_weights(net, o.out, manifest);
    }
    {
      std::vector<float> anchors;
      for (const auto& a : o.config.anchors) anchors.push_back(a[0]), anchors.push_back(a[1]);
      save_checkpoint(ckpt, net, optimizer, {epoch, result.best_val_ap, result.best_epoch},
                      {{"anchors", torch::tensor(anchors).view({A, 2})}});
    }
    if (o.on_epoch) {
      char line[320];
      std::snprintf(line, sizeof line,
                    "epoch %d/%d: loss %.3f (objectness %.3f, box %.3f), val AP50 %.3f, precision "
                    "%.3f, recall %.3f, %.0f s%s",
                    epoch, o.epochs, loss_sum / double(steps), obj_sum / double(steps),
                    box_sum / double(steps), val.average_precision, val.precision, val.recall,
                    seconds, best ? " (best so far: saved)" : "");
      o.on_epoch(line);
    }
  }
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace rescue
