// Fuzz target: the networks' weights files and their manifests (FILE and FILE.json) through
// Segmenter::load and VictimDetector::load. The first byte picks the network (bit 1: the
// DGCNN or the detector) and what the rest is (bit 0): the manifest, beside the shipped
// weights, or the weights file, with a manifest of the shipped configuration whose size and
// checksum match it (else the checksum test would stop every input before libtorch reads it).
// Bad input must end in ModelError.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "app/mission.hpp"
#include "engine/hash.hpp"
#include "engine/read_file.hpp"
#include "perception/dgcnn.hpp"
#include "perception/model_files.hpp"
#include "perception/victim_detector.hpp"
#include "tests/fuzz/fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool detector = (data[0] & 2) != 0;
  const bool weights_bytes = (data[0] & 1) != 0;
  const std::string name = detector ? "victim_detector.pt" : "dgcnn_slim.pt";
  const std::filesystem::path shipped = rescue::assets_dir() / "models" / name;
  static const std::string shipped_dgcnn =
      rescue::read_file(rescue::assets_dir() / "models" / "dgcnn_slim.pt");
  static const std::string shipped_detector =
      rescue::read_file(rescue::assets_dir() / "models" / "victim_detector.pt");
  const std::string rest(rescue::fuzz::as_text(data + 1, size - 1));
  const std::filesystem::path weights = rescue::fuzz::scratch_dir() / name;
  if (weights_bytes) {
    rescue::fuzz::write_input(name, rest);
    nlohmann::json manifest =
        nlohmann::json::parse(rescue::read_file(rescue::manifest_path(shipped)));
    manifest.erase("weights_bytes");
    manifest.erase("weights_fnv1a");
    rescue::write_manifest(weights, manifest);  // adds this file's size and checksum
  } else {
    rescue::fuzz::write_input(name, detector ? shipped_detector : shipped_dgcnn);
    rescue::fuzz::write_input(name + ".json", rest);
  }
  try {
    if (detector) {
      (void)rescue::VictimDetector::load(weights);
    } else {
      (void)rescue::Segmenter::load(weights);
    }
  } catch (const rescue::ModelError&) {
  }
  return 0;
}
