#pragma once
// Reading and writing arena files (YAML, format rescue-arena/1; README.md documents it).

#include <filesystem>
#include <string>

#include "world/arena.hpp"

namespace rescue {

inline constexpr const char* kArenaFormat = "rescue-arena/1";

struct ArenaCheckOptions {
  // Radius (m) of the circle around the robot start that must be clear of elements and
  // victims: the P3-AT's circumscribed radius with wheels (about 0.33 m).
  double robot_radius_m = 0.33;
};

// Loads and validates an arena file. Throws ConfigError ("file:line: field: expected") for an
// unreadable file, bad YAML, a missing, unknown or mistyped field, a non-finite or
// non-positive size, an element outside the arena, or a robot start that overlaps something.
Arena load_arena_file(const std::filesystem::path& path, const ArenaCheckOptions& options = {});
// The same for arena text; `source_name` stands for the file in messages.
Arena parse_arena(const std::string& yaml_text, const std::string& source_name,
                  const ArenaCheckOptions& options = {});

// The arena as rescue-arena/1 text; parse_arena(arena_to_yaml(a)) == a.
std::string arena_to_yaml(const Arena& arena);
// Writes arena_to_yaml atomically.
void save_arena_file(const std::filesystem::path& path, const Arena& arena);

}  // namespace rescue
