#pragma once
// libtorch's side of weights files (include only from the network sources: torch is heavy).

#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/random.hpp"
#include "perception/model_files.hpp"

namespace rescue {

// Loads `weights` into `module`, which the manifest's configuration built, and checks that
// every tensor has the name and shape the module expects (torch::load would take others).
// `what` names the configuration in the error.
template <typename Module>
void load_checked_weights(Module& module, const std::filesystem::path& weights,
                          const std::string& what) {
  const std::string w = weights.string();
  std::vector<std::pair<std::string, std::vector<int64_t>>> expected;
  for (const auto& p : module->named_parameters())
    expected.push_back({p.key(), p.value().sizes().vec()});
  for (const auto& b : module->named_buffers())
    expected.push_back({b.key(), b.value().sizes().vec()});
  check_weights_archive(weights);
  try {
    torch::load(module, w);
  } catch (const c10::Error& e) {
    throw ModelError(w + ": cannot be read as the weights of its manifest's network (" +
                     std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  } catch (const std::exception& e) {
    // libtorch's unpickler throws standard exceptions too for a damaged archive (found by
    // fuzzing: std::out_of_range from a map lookup).
    throw ModelError(w + ": cannot be read as the weights of its manifest's network (" +
                     std::string(e.what()).substr(0, 200) + ")");
  }
  size_t i = 0;
  auto check = [&](const std::string& key, const torch::Tensor& t) {
    if (i >= expected.size() || expected[i].first != key || expected[i].second != t.sizes().vec()) {
      std::ostringstream s;
      s << w << ": tensor " << key << " has shape " << t.sizes()
        << ", not the one the manifest's config (" << what << ") gives";
      throw ModelError(s.str());
    }
    ++i;
  };
  for (const auto& p : module->named_parameters()) check(p.key(), p.value());
  for (const auto& b : module->named_buffers()) check(b.key(), b.value());
}

// Saves `module` to `out` (atomically), then its manifest.
template <typename Module>
void save_weights(Module& module, const std::filesystem::path& out, nlohmann::json manifest) {
  const std::filesystem::path tmp = out.string() + ".tmp";
  torch::save(module, tmp.string());
  std::filesystem::rename(tmp, out);
  write_manifest(out, std::move(manifest));
}

// Where a training run stands after an epoch.
struct TrainingProgress {
  int epoch = 0;  // the last one finished
  double best_score = 0;
  int best_epoch = 0;
};

// Saves the network, the optimiser, the progress and `extra` tensors to `ckpt` (atomically).
template <typename Module, typename Optimizer>
void save_checkpoint(const std::filesystem::path& ckpt, Module& net, Optimizer& optimizer,
                     const TrainingProgress& progress,
                     const std::vector<std::pair<std::string, torch::Tensor>>& extra = {}) {
  torch::serialize::OutputArchive archive;
  net->save(archive);
  torch::serialize::OutputArchive opt_archive;
  optimizer.save(opt_archive);
  archive.write("optimizer", opt_archive);
  archive.write("epoch", torch::tensor(int64_t(progress.epoch)));
  archive.write("best_score", torch::tensor(progress.best_score, torch::kFloat64));
  archive.write("best_epoch", torch::tensor(int64_t(progress.best_epoch)));
  for (const auto& [key, value] : extra) archive.write(key, value);
  const std::string tmp = ckpt.string() + ".tmp";
  archive.save_to(tmp);
  std::filesystem::rename(tmp, ckpt);
}

// Restores what save_checkpoint wrote into `net` and `optimizer`.
template <typename Module, typename Optimizer>
TrainingProgress load_checkpoint(const std::filesystem::path& ckpt, Module& net,
                                 Optimizer& optimizer) {
  torch::serialize::InputArchive archive;
  archive.load_from(ckpt.string());
  net->load(archive);
  torch::serialize::InputArchive opt_archive;
  archive.read("optimizer", opt_archive);
  optimizer.load(opt_archive);
  torch::Tensor epoch, best, best_epoch;
  archive.read("epoch", epoch);
  archive.read("best_score", best);
  archive.read("best_epoch", best_epoch);
  return {int(epoch.item<int64_t>()), best.item<double>(), int(best_epoch.item<int64_t>())};
}

inline void set_learning_rate(torch::optim::Adam& optimizer, double lr) {
  for (auto& group : optimizer.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

// 0 .. n-1 in a random order (Fisher-Yates).
inline std::vector<size_t> shuffled_order(size_t n, Rng& rng) {
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  for (size_t i = n; i > 1; --i) std::swap(order[i - 1], order[size_t(rng.uniform() * double(i))]);
  return order;
}

// The progress line on stderr while an epoch runs.
inline void print_progress(int epoch, int epochs, size_t step, size_t steps, double mean_loss) {
  const int width = 30, done = int(double(width) * double(step) / double(steps));
  std::fprintf(stderr, "\repoch %d/%d [%s%s] %zu/%zu loss %.4f", epoch, epochs,
               std::string(size_t(done), '#').c_str(),
               std::string(size_t(width - done), '.').c_str(), step, steps, mean_loss);
}

}  // namespace rescue
