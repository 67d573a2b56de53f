#pragma once
// Writing files so that a reader never sees a half-written one: write a temporary file beside
// the target, flush it, then rename it over the target. This protects against an interrupted or
// failing process; it does not fsync, so it does not promise durability across a power loss.

#include <filesystem>
#include <span>
#include <string_view>

namespace rescue {

// Writes `bytes` to `path` atomically; creates missing parent folders. Throws
// std::runtime_error naming the path on failure (the target is then left untouched).
void write_file_atomic(const std::filesystem::path& path, std::span<const std::byte> bytes);
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

}  // namespace rescue
