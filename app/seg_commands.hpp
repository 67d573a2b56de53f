#pragma once
// `rescue train-seg`, `rescue eval-seg` and `rescue bench-seg`: the segmentation network's
// training, its scores beside the geometric baseline's, and its speed.

#include <filesystem>
#include <vector>

#include "perception/dgcnn.hpp"

namespace rescue {

// Trains (TrainOptions), printing a line per epoch and the total time.
void run_train_seg(TrainOptions options);

struct EvalSegOptions {
  std::filesystem::path model;  // empty: the baseline only
  std::vector<std::filesystem::path> data;
  int threads = 2;
};
// Per data file: per-class IoU, mean IoU, overall accuracy and the confusion matrix of the
// network and of the baseline, on every point of every block.
void run_eval_seg(const EvalSegOptions& options);

// Milliseconds per block for the published and the slim configuration (random weights: the
// cost does not depend on them), one and two threads.
void run_bench_seg(int repeats);

}  // namespace rescue
