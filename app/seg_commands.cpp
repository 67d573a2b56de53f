#include "app/seg_commands.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "engine/random.hpp"
#include "perception/seg_baseline.hpp"

namespace rescue {

namespace {

void print_scores(const char* who, const SegScores& s) {
  std::printf("  %-9s mean IoU %.3f, overall accuracy %.3f; IoU", who, s.mean_iou,
              s.overall_accuracy);
  for (int c = 0; c < kSegClassCount; ++c) std::printf(" %s %.3f", seg_class_name(c), s.iou[c]);
  std::printf("\n");
}

void print_confusion(const SegScores& s) {
  std::printf("    %-14s", "truth \\ pred");
  for (int c = 0; c < kSegClassCount; ++c) std::printf(" %13s", seg_class_name(c));
  std::printf("\n");
  for (int t = 0; t < kSegClassCount; ++t) {
    std::printf("    %-14s", seg_class_name(t));
    for (int p = 0; p < kSegClassCount; ++p) std::printf(" %13lld", (long long)s.confusion[t][p]);
    std::printf("\n");
  }
}

}  // namespace

void run_train_seg(TrainOptions o) {
  o.progress_bar = isatty(STDERR_FILENO) != 0;
  o.on_epoch = [](const std::string& line) { std::cout << line << std::endl; };
  const Segmenter probe = Segmenter::untrained(o.config, o.seed);
  std::cout << "train-seg: DGCNN " << o.config.name << " (k " << o.config.k << ", "
            << probe.parameter_count() << " parameters, " << o.config.points
            << " points per block), " << o.epochs << " epochs, batch " << o.batch << ", seed "
            << o.seed << ", " << o.threads << " threads" << std::endl;
  const TrainResult r = train_segmenter(o);
  double to_target = -1, elapsed = 0;
  for (const EpochResult& e : r.epochs) {
    elapsed += e.seconds;
    if (to_target < 0 && e.val_mean_iou >= 0.90) to_target = elapsed;
  }
  std::printf("trained in %.0f s; best validation mean IoU %.3f at epoch %d, saved to %s\n",
              r.seconds, r.best_val_mean_iou, r.best_epoch, o.out.string().c_str());
  if (to_target >= 0) {
    std::printf("validation mean IoU reached 0.90 after %.0f s of training\n", to_target);
  } else {
    std::printf("validation mean IoU did not reach 0.90 in this run\n");
  }
}

void run_eval_seg(const EvalSegOptions& o) {
  set_torch_threads(o.threads);
  std::optional<Segmenter> net;
  if (!o.model.empty()) net.emplace(Segmenter::load(o.model));
  for (const auto& path : o.data) {
    const BlockFile file = load_block_file(path);
    SegScores ours, baseline;
    double net_s = 0, base_s = 0;
    for (const Block& b : file.blocks) {
      auto t0 = std::chrono::steady_clock::now();
      if (net) ours.add(b.labels, segment_points(*net, b.features));
      auto t1 = std::chrono::steady_clock::now();
      baseline.add(b.labels, baseline_labels(b.features));
      auto t2 = std::chrono::steady_clock::now();
      net_s += std::chrono::duration<double>(t1 - t0).count();
      base_s += std::chrono::duration<double>(t2 - t1).count();
    }
    ours.finish();
    baseline.finish();
    std::printf("%s: %zu blocks of %d points from %zu arenas, %lld labelled points\n",
                path.string().c_str(), file.blocks.size(), file.points_per_block,
                file.arenas.size(), (long long)baseline.points);
    const double n = double(std::max<size_t>(file.blocks.size(), 1));
    if (net) {
      print_scores("network", ours);
      print_confusion(ours);
    }
    print_scores("baseline", baseline);
    print_confusion(baseline);
    if (net) {
      std::printf("  time per block: network %.1f ms, baseline %.1f ms\n", 1000 * net_s / n,
                  1000 * base_s / n);
    } else {
      std::printf("  time per block: baseline %.1f ms\n", 1000 * base_s / n);
    }
  }
}

void run_bench_seg(int repeats) {
  for (const DgcnnConfig& config : {dgcnn_published(), dgcnn_slim()}) {
    for (int threads : {1, 2}) {
      set_torch_threads(threads);
      const Segmenter net = Segmenter::untrained(config, 1);
      Rng rng(3);
      std::vector<float> features(size_t(config.points) * size_t(config.in_features));
      for (float& f : features) f = float(rng.uniform());
      (void)net.predict(features);  // warm-up
      double best = 1e30;
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        (void)net.predict(features);
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      std::printf(
          "DGCNN %-9s k %2d, %4d points, %7zu parameters, %d thread%s: %8.1f ms per run, %8.1f ms "
          "per 4096 points\n",
          config.name.c_str(), config.k, config.points, net.parameter_count(), threads,
          threads == 1 ? " " : "s", 1000 * best, 1000 * best * 4096.0 / config.points);
    }
  }
  std::printf("(best of %d runs each; the mission's budget is 50 ms per block)\n", repeats);
}

}  // namespace rescue
