#pragma once
// libtorch's side of weights files (include only from the network sources: torch is heavy).

#include <torch/torch.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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
  try {
    torch::load(module, w);
  } catch (const c10::Error& e) {
    throw ModelError(w + ": cannot be read as the weights of its manifest's network (" +
                     std::string(e.what_without_backtrace()).substr(0, 200) + ")");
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

}  // namespace rescue
