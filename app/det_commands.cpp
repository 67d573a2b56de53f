#include "app/det_commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "app/det_dataset_cmd.hpp"
#include "app/image_files.hpp"
#include "engine/yaml_fields.hpp"
#include "perception/dgcnn.hpp"

namespace rescue {

namespace {

// OpenCV's HOG + linear SVM person detector (Dalal and Triggs) on the image doubled to the
// camera's resolution (its 64 x 128 window needs people at least 128 pixels tall), boxes
// mapped back. Scores: the SVM margin through a logistic.
std::vector<Detection> hog_detect(const cv::HOGDescriptor& hog, const ColorImage& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const Rgb8 p = image.at(u, v);
      mat.at<cv::Vec3b>(v, u) = cv::Vec3b(p.b, p.g, p.r);
    }
  cv::Mat big;
  cv::resize(mat, big, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
  std::vector<cv::Rect> rects;
  std::vector<double> weights;
  hog.detectMultiScale(big, rects, weights, -0.5, cv::Size(8, 8), cv::Size(16, 16), 1.05, 2.0);
  std::vector<Detection> found;
  for (size_t i = 0; i < rects.size(); ++i) {
    const cv::Rect& r = rects[i];
    const float s = 1.0f / (1.0f + std::exp(-float(i < weights.size() ? weights[i] : 0.0)));
    found.push_back({{float(r.x) * 0.5f, float(r.y) * 0.5f, float(r.x + r.width) * 0.5f,
                      float(r.y + r.height) * 0.5f},
                     s});
  }
  return non_maximum_suppression(std::move(found), 0.45f);
}

void print_scores(const char* who, const DetectionScores& s, double ms) {
  std::printf(
      "  %-9s AP50 %.3f; precision %.3f, recall %.3f (%d right, %d wrong of %d victims); "
      "%.1f ms per image\n",
      who, s.average_precision, s.precision, s.recall, s.true_positives, s.false_positives,
      s.true_boxes, ms);
}

}  // namespace

void load_victim_images(const std::filesystem::path& dir, std::vector<ColorImage>& images,
                        std::vector<ImageTruth>& truths) {
  for (const VictimSample& sample : load_victim_dataset(dir)) {
    images.push_back(read_color_png(sample.image));
    truths.push_back(sample.truth);
  }
}

void run_train_det(TrainDetCommand c) {
  DetectorTrainOptions& o = c.train;
  load_victim_images(c.data / "train", o.train_images, o.train_truths);
  load_victim_images(c.data / "val", o.val_images, o.val_truths);
  o.train_name = (c.data / "train").filename().string();
  o.val_name = (c.data / "val").filename().string();
  for (const auto* list : {&o.train_images, &o.val_images})
    for (const ColorImage& image : *list)
      if (image.width != o.config.input_width || image.height != o.config.input_height)
        throw ConfigError(c.data.string() + ": images of " + std::to_string(image.width) + " x " +
                          std::to_string(image.height) + ", the network takes " +
                          std::to_string(o.config.input_width) + " x " +
                          std::to_string(o.config.input_height));
  o.progress_bar = isatty(STDERR_FILENO) != 0;
  o.on_epoch = [](const std::string& line) { std::cout << line << std::endl; };
  const VictimDetector probe = VictimDetector::untrained(o.config, o.seed);
  size_t boxes = 0;
  for (const auto& t : o.train_truths) boxes += t.boxes.size();
  std::cout << "train-det: " << o.config.name << " (" << probe.parameter_count()
            << " parameters, input " << o.config.input_width << " x " << o.config.input_height
            << "), " << o.train_images.size() << " training images with " << boxes << " victims, "
            << o.val_images.size() << " validation images; " << o.epochs << " epochs, batch "
            << o.batch << ", seed " << o.seed << ", " << o.threads << " threads" << std::endl;
  const std::string out = o.out.string();
  const DetectorTrainResult r = train_detector(std::move(o));
  std::printf("trained in %.0f s; best validation AP50 %.3f at epoch %d, saved to %s\n", r.seconds,
              r.best_val_ap, r.best_epoch, out.c_str());
}

void run_eval_det(const EvalDetOptions& o) {
  set_torch_threads(o.threads);
  std::optional<VictimDetector> detector;
  if (!o.model.empty()) detector = VictimDetector::load(o.model);
  cv::HOGDescriptor hog;
  hog.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  for (const auto& dir : o.data) {
    std::vector<ColorImage> images;
    std::vector<ImageTruth> truths;
    load_victim_images(dir, images, truths);
    std::printf("%s: %zu images\n", dir.string().c_str(), images.size());
    // Runs `detect` on every image, prints its scores at `threshold` and its time per image.
    auto score = [&](const char* who, float threshold, const auto& detect) {
      std::vector<std::vector<Detection>> found;
      const auto t0 = std::chrono::steady_clock::now();
      for (const ColorImage& image : images) found.push_back(detect(image));
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      print_scores(who, score_detections(found, truths, 0.5f, threshold),
                   ms / double(std::max<size_t>(1, images.size())));
    };
    if (detector) {
      score("detector", detector->config().score_threshold,
            [&](const ColorImage& image) { return detector->detect(image, 0.01f); });
    }
    // HOG's operating point: a positive SVM margin.
    if (o.hog) score("HOG", 0.5f, [&](const ColorImage& image) { return hog_detect(hog, image); });
  }
}

void run_bench_det(const std::filesystem::path& model, int frames) {
  VictimDetector detector =
      model.empty() ? VictimDetector::untrained(DetectorConfig{}, 1) : VictimDetector::load(model);
  const DetectorConfig& c = detector.config();
  // A camera-sized frame of random colour (the cost does not depend on the content).
  ColorImage frame(2 * c.input_width, 2 * c.input_height);
  std::uint32_t x = 12345;
  for (Rgb8& p : frame.pixels) {
    x = x * 1664525u + 1013904223u;
    p = Rgb8{std::uint8_t(x >> 24), std::uint8_t(x >> 16), std::uint8_t(x >> 8)};
  }
  std::printf("bench-det: %s, %zu parameters, %d x %d camera frame -> %d x %d input\n",
              c.name.c_str(), detector.parameter_count(), frame.width, frame.height, c.input_width,
              c.input_height);
  for (int threads : {1, 2}) {
    set_torch_threads(threads);
    for (int i = 0; i < 3; ++i) detector.detect(frame);  // warm-up
    std::vector<double> ms;
    for (int i = 0; i < frames; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      detector.detect(frame);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf(
        "  %d thread%s: median %.2f ms, best %.2f ms, worst %.2f ms per frame (%d frames)\n",
        threads, threads > 1 ? "s" : "", ms[ms.size() / 2], ms.front(), ms.back(), frames);
  }
}

}  // namespace rescue
