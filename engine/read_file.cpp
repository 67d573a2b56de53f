#include "engine/read_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace rescue {

std::string read_file(const std::filesystem::path& path) {
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error("cannot read " + path.string() + ": " + what);
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail("a folder, not a file");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) fail(std::strerror(errno));
  std::string bytes;
  char chunk[1 << 16];
  size_t got = 0;
  while ((got = std::fread(chunk, 1, sizeof chunk, file)) > 0) bytes.append(chunk, got);
  const bool failed = std::ferror(file) != 0;
  const int saved_errno = errno;
  std::fclose(file);
  if (failed) fail(std::strerror(saved_errno));
  return bytes;
}

}  // namespace rescue
