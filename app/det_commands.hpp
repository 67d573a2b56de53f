#pragma once
// `rescue train-det`, `rescue eval-det` and `rescue bench-det`: the victim detector's training,
// its scores beside OpenCV's HOG person detector, and its speed.

#include <filesystem>
#include <vector>

#include "perception/victim_detector.hpp"

namespace rescue {

struct TrainDetCommand {
  std::filesystem::path data;  // holds train/ and val/ (rescue dataset --victims)
  DetectorTrainOptions train;
};
// Loads the data sets and trains, printing a line per epoch and the total time.
void run_train_det(TrainDetCommand command);

struct EvalDetOptions {
  std::filesystem::path model;  // empty: the HOG baseline only
  std::vector<std::filesystem::path> data;
  bool hog = true;
  int threads = 2;
};
// Per data set: AP at IoU 0.5, precision and recall at the operating threshold, of the
// detector and of HOG on the same images.
void run_eval_det(const EvalDetOptions& options);

// Milliseconds per camera frame (640 x 480, scaled to the input inside) with one and two
// threads.
void run_bench_det(const std::filesystem::path& model, int frames);

// The images and truths of a data set folder.
void load_victim_images(const std::filesystem::path& dir, std::vector<ColorImage>& images,
                        std::vector<ImageTruth>& truths);

}  // namespace rescue
