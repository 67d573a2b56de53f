// engine/read_file: whole files back as written (with atomic_file's writer), and a clear error
// naming the path for what cannot be read.
#include "engine/read_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include <unistd.h>  // getpid

#include "engine/atomic_file.hpp"

namespace rescue {
namespace {

std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("rescue_read_file_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(ReadFile, ReturnsEveryByteWrittenIncludingZerosAndMoreThanOneChunk) {
  std::string bytes(200'000, '\0');  // larger than the reader's 64 KiB chunk
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 131) % 256);
  const std::filesystem::path path = scratch("bytes.bin");
  write_file_atomic(path, bytes);
  EXPECT_EQ(read_file(path), bytes);
  write_file_atomic(path, std::string());
  EXPECT_EQ(read_file(path), "");
}

TEST(ReadFile, AMissingFileOrAFolderIsAnErrorNamingThePath) {
  const std::filesystem::path missing = scratch("no_such_file");
  try {
    (void)read_file(missing);
    FAIL() << "read a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  const std::filesystem::path folder = scratch("a_folder");
  std::filesystem::create_directories(folder);
  EXPECT_THROW((void)read_file(folder), std::runtime_error);
}

}  // namespace
}  // namespace rescue
