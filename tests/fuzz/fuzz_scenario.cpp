// Fuzz target: scenario files (rescue-scenario/1). The input is written beside copies of the
// shipped arenas (so `arena: small_6x4.yaml` resolves) and loaded as a user's file would be.
// Bad input must end in ConfigError.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "app/mission.hpp"
#include "app/scenario.hpp"
#include "engine/yaml_fields.hpp"
#include "tests/fuzz/fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const bool arenas_copied = [] {
    for (const char* name : {"small_6x4.yaml", "large_52x15.yaml"}) {
      fs::copy_file(rescue::assets_dir() / "arenas" / name, rescue::fuzz::scratch_dir() / name,
                    fs::copy_options::overwrite_existing);
    }
    return true;
  }();
  (void)arenas_copied;
  const fs::path path =
      rescue::fuzz::write_input("scenario.yaml", rescue::fuzz::as_text(data, size));
  try {
    (void)rescue::load_scenario(path);
  } catch (const rescue::ConfigError&) {
  }
  return 0;
}
