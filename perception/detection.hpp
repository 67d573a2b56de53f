#pragma once
// Image detections as plain data: boxes, non-maximum suppression, and their scores against
// true boxes (precision, recall and average precision at an IoU threshold).

#include <vector>

#include "engine/image.hpp"

namespace rescue {

// An axis-aligned image box in pixels: [x0, x1) x [y0, y1), x right, y down.
struct Box2 {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
  float area() const { return width() > 0 && height() > 0 ? width() * height() : 0.0f; }
  bool operator==(const Box2&) const = default;
};

float iou(const Box2& a, const Box2& b);
// The share of `a`'s area that lies inside `b`.
float covered_share(const Box2& a, const Box2& b);

struct Detection {
  Box2 box;           // pixels of the image it was found in
  float score = 0.0;  // confidence in [0, 1]
};

// Keeps the best-scoring detections, dropping any that overlaps a kept one by more than
// `iou_threshold`; sorted by falling score.
std::vector<Detection> non_maximum_suppression(std::vector<Detection> detections,
                                               float iou_threshold);

// The truth of one image: boxes to be found, and boxes too little visible to be demanded
// (detections on them are neither right nor wrong).
struct ImageTruth {
  std::vector<Box2> boxes;
  std::vector<Box2> ignored;
};

struct DetectionScores {
  int images = 0, true_boxes = 0;
  double average_precision = 0;  // area under the interpolated precision-recall curve
  // At the operating threshold:
  int true_positives = 0, false_positives = 0;
  double precision = 0, recall = 0;
};

// Scores per-image detections (the same order as `truths`) at `iou_threshold` (PASCAL VOC's
// rule: best score first, each true box matched once). A detection matching no true box is
// dropped when it is on an ignored box: IoU 0.3, half of it inside that box, or that box
// mostly (70 %) inside it and it at most four times that box's area (a detector may see
// the whole of a victim whose visible part is small). Precision and recall count the
// detections scoring at least `score_threshold`.
DetectionScores score_detections(const std::vector<std::vector<Detection>>& detections,
                                 const std::vector<ImageTruth>& truths, float iou_threshold,
                                 float score_threshold);

// Halves an image by averaging 2 x 2 pixel squares (rounded); odd last rows/columns dropped.
ColorImage downscale_half(const ColorImage& image);

}  // namespace rescue
