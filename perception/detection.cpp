#include "perception/detection.hpp"

#include <algorithm>

namespace rescue {

namespace {

float intersection(const Box2& a, const Box2& b) {
  const float w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const float h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  return w > 0 && h > 0 ? w * h : 0.0f;
}

}  // namespace

float iou(const Box2& a, const Box2& b) {
  const float inter = intersection(a, b);
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0f;
}

float covered_share(const Box2& a, const Box2& b) {
  const float area = a.area();
  return area > 0 ? intersection(a, b) / area : 0.0f;
}

std::vector<Detection> non_maximum_suppression(std::vector<Detection> detections,
                                               float iou_threshold) {
  std::stable_sort(detections.begin(), detections.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  for (const Detection& d : detections) {
    const bool overlaps = std::any_of(kept.begin(), kept.end(), [&](const Detection& k) {
      return iou(d.box, k.box) > iou_threshold;
    });
    if (!overlaps) kept.push_back(d);
  }
  return kept;
}

DetectionScores score_detections(const std::vector<std::vector<Detection>>& detections,
                                 const std::vector<ImageTruth>& truths, float iou_threshold,
                                 float score_threshold) {
  DetectionScores scores;
  scores.images = int(truths.size());
  struct Ranked {
    float score;
    size_t image, index;
  };
  std::vector<Ranked> ranked;
  for (size_t i = 0; i < truths.size(); ++i) {
    scores.true_boxes += int(truths[i].boxes.size());
    if (i >= detections.size()) continue;
    for (size_t j = 0; j < detections[i].size(); ++j)
      ranked.push_back({detections[i][j].score, i, j});
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
  std::vector<std::vector<bool>> matched(truths.size());
  for (size_t i = 0; i < truths.size(); ++i) matched[i].assign(truths[i].boxes.size(), false);
  // The cumulative counts down the ranking.
  std::vector<int> tp_cum, fp_cum;
  int tp = 0, fp = 0;
  for (const Ranked& r : ranked) {
    const Box2& box = detections[r.image][r.index].box;
    const ImageTruth& truth = truths[r.image];
    int best = -1;
    float best_iou = iou_threshold;
    for (size_t t = 0; t < truth.boxes.size(); ++t) {
      const float o = iou(box, truth.boxes[t]);
      if (o >= best_iou && !matched[r.image][t]) best = int(t), best_iou = o;
    }
    bool right = false, counted = true;
    if (best >= 0) {
      matched[r.image][size_t(best)] = true;
      right = true;
    } else {
      counted = !std::any_of(truth.ignored.begin(), truth.ignored.end(), [&](const Box2& g) {
        return iou(box, g) >= 0.3f || covered_share(box, g) >= 0.5f ||
               (covered_share(g, box) >= 0.7f && box.area() <= 4 * g.area());
      });
    }
    if (!counted) continue;
    tp += right;
    fp += !right;
    tp_cum.push_back(tp);
    fp_cum.push_back(fp);
    if (r.score >= score_threshold) {
      scores.true_positives = tp;
      scores.false_positives = fp;
    }
  }
  const double n = std::max(1, scores.true_boxes);
  scores.recall = scores.true_positives / n;
  const int called = scores.true_positives + scores.false_positives;
  scores.precision = called > 0 ? double(scores.true_positives) / called : 1.0;
  // All-point interpolation: precision made monotone from the right, summed over recall steps.
  std::vector<double> precision(tp_cum.size());
  for (size_t k = 0; k < tp_cum.size(); ++k)
    precision[k] = double(tp_cum[k]) / double(tp_cum[k] + fp_cum[k]);
  for (size_t k = precision.size(); k-- > 1;)
    precision[k - 1] = std::max(precision[k - 1], precision[k]);
  double ap = 0, last_recall = 0;
  for (size_t k = 0; k < tp_cum.size(); ++k) {
    const double recall = tp_cum[k] / n;
    ap += (recall - last_recall) * precision[k];
    last_recall = recall;
  }
  scores.average_precision = scores.true_boxes > 0 ? ap : 0.0;
  return scores;
}

ColorImage downscale_half(const ColorImage& image) {
  ColorImage out(image.width / 2, image.height / 2);
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) {
      const Rgb8& a = image.at(2 * u, 2 * v);
      const Rgb8& b = image.at(2 * u + 1, 2 * v);
      const Rgb8& c = image.at(2 * u, 2 * v + 1);
      const Rgb8& d = image.at(2 * u + 1, 2 * v + 1);
      out.at(u, v) = Rgb8{std::uint8_t((a.r + b.r + c.r + d.r + 2) / 4),
                          std::uint8_t((a.g + b.g + c.g + d.g + 2) / 4),
                          std::uint8_t((a.b + b.b + c.b + d.b + 2) / 4)};
    }
  }
  return out;
}

}  // namespace rescue
