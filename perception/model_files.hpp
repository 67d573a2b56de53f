#pragma once
// Weights files and their manifests (FILE.json beside FILE: format, configuration, data,
// scores, size and checksum), shared by the project's networks.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace rescue {

// A bad weights file or manifest: the message names the file and what was expected.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// FILE.json for weights FILE.
std::filesystem::path manifest_path(const std::filesystem::path& weights);

// Reads the manifest of `weights` and checks that both files exist, that the manifest is JSON
// of `format` with a `config` object, and that the weights' size and FNV-1a checksum are the
// manifest's. Throws ModelError naming the file otherwise.
nlohmann::json read_manifest(const std::filesystem::path& weights, const std::string& format);

// Checks that `weights` is a zip archive as libtorch writes them (stored or deflated entries,
// no zip64, stored pickles) whose every entry lies inside the file and claims no more than it
// can hold, and whose pickles' strings claim no more than their record holds: libtorch's
// reader allocates the size an entry or a string claims before it reads, so a crafted file
// could ask for gigabytes (both found by fuzzing). Throws ModelError naming the file and the
// entry.
void check_weights_archive(const std::filesystem::path& weights);

// Adds the weights file's size and checksum to `manifest` and writes it beside them
// (atomically).
void write_manifest(const std::filesystem::path& weights, nlohmann::json manifest);

}  // namespace rescue
