#include "perception/model_files.hpp"

#include <fstream>
#include <iterator>
#include <vector>

#include "engine/atomic_file.hpp"
#include "engine/hash.hpp"

namespace rescue {

namespace {

std::uint64_t file_checksum(const std::filesystem::path& path, std::uint64_t* size) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (size) *size = bytes.size();
  return fnv1a(kFnvOffset, bytes.data(), bytes.size());
}

}  // namespace

std::filesystem::path manifest_path(const std::filesystem::path& weights) {
  return std::filesystem::path(weights.string() + ".json");
}

nlohmann::json read_manifest(const std::filesystem::path& weights, const std::string& format) {
  const std::filesystem::path mpath = manifest_path(weights);
  const std::string w = weights.string(), m = mpath.string();
  if (!std::filesystem::is_regular_file(weights)) throw ModelError(w + ": no such weights file");
  if (!std::filesystem::is_regular_file(mpath)) {
    throw ModelError(m + ": no manifest beside the weights (expected " + m + ")");
  }
  nlohmann::json manifest;
  try {
    std::ifstream in(mpath);
    manifest = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ModelError(m + ": not valid JSON (" + e.what() + ")");
  }
  if (!manifest.is_object() || manifest.value("format", "") != format) {
    throw ModelError(m + ": format: expected \"" + format + "\"");
  }
  if (!manifest.contains("config") || !manifest["config"].is_object())
    throw ModelError(m + ": missing field config");
  std::uint64_t size = 0;
  const std::uint64_t checksum = file_checksum(weights, &size);
  if (manifest.contains("weights_bytes") &&
      (!manifest["weights_bytes"].is_number_unsigned() ||
       manifest["weights_bytes"].get<std::uint64_t>() != size)) {
    throw ModelError(w + ": " + std::to_string(size) + " bytes, the manifest says " +
                     manifest["weights_bytes"].dump() + " (truncated or replaced)");
  }
  if (!manifest.contains("weights_fnv1a") || !manifest["weights_fnv1a"].is_string() ||
      manifest["weights_fnv1a"].get<std::string>() != std::to_string(checksum)) {
    throw ModelError(w + ": checksum differs from the manifest's (damaged or replaced)");
  }
  return manifest;
}

void write_manifest(const std::filesystem::path& weights, nlohmann::json manifest) {
  std::uint64_t size = 0;
  const std::uint64_t checksum = file_checksum(weights, &size);
  manifest["weights_bytes"] = size;
  manifest["weights_fnv1a"] = std::to_string(checksum);
  write_file_atomic(manifest_path(weights), manifest.dump(2) + "\n");
}

}  // namespace rescue
