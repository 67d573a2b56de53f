#pragma once
// Reading a whole file into memory (the counterpart of atomic_file's writer).

#include <filesystem>
#include <string>

namespace rescue {

// The bytes of the file at `path`. Throws std::runtime_error "cannot read PATH: REASON" when it
// does not exist, is not a regular file, or a read fails (never returns a partial file).
std::string read_file(const std::filesystem::path& path);

}  // namespace rescue
