// Fuzz target: arena text (rescue-arena/1) through the loader and, when it is accepted, the
// compiler that builds the solids, the victims and the render mesh from it. Bad input must
// end in ConfigError; anything else (a crash, a sanitizer report, another exception, a hang)
// is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/yaml_fields.hpp"
#include "tests/fuzz/fuzz_files.hpp"
#include "world/arena_file.hpp"
#include "world/arena_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(rescue::fuzz::as_text(data, size));
  try {
    const rescue::Arena arena = rescue::parse_arena(text, "fuzz.yaml");
    const rescue::ArenaModel model = rescue::compile_arena(arena);
    (void)rescue::build_arena_mesh(model);
  } catch (const rescue::ConfigError&) {
  }
  return 0;
}
