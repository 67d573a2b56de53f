#include "perception/model_files.hpp"

#include <fstream>
#include <string>
#include <string_view>

#include "engine/atomic_file.hpp"
#include "engine/hash.hpp"
#include "engine/read_file.hpp"

namespace rescue {

namespace {

// The file's bytes, or ModelError naming it.
std::string weights_bytes(const std::filesystem::path& path) {
  try {
    return read_file(path);
  } catch (const std::runtime_error& e) {
    throw ModelError(e.what());
  }
}

std::uint64_t file_checksum(const std::filesystem::path& path, std::uint64_t* size) {
  const std::string bytes = weights_bytes(path);
  if (size) *size = bytes.size();
  return fnv1a(kFnvOffset, bytes.data(), bytes.size());
}

template <typename T>
T read_le(const std::string& bytes, size_t at) {
  T value = 0;
  for (size_t i = 0; i < sizeof(T); ++i) {
    value = T(value | T(T(static_cast<unsigned char>(bytes[at + i])) << (8 * i)));
  }
  return value;
}

// A pickle record (libtorch's data.pkl, constants.pkl, *.debug_pkl) holds opcodes, some with a
// length-prefixed argument; libtorch's unpickler reserves the length a string claims before it
// reads it (found by fuzzing: a claim of 1.7 GB). Walks the opcodes of protocol 2 as pickle
// defines them and returns what is wrong ("" when every length fits in the record and the
// record ends with STOP).
std::string pickle_fault(std::string_view p) {
  // Protocol 2's opcodes by the argument that follows them.
  constexpr std::string_view kBare =
      "(012NQRabd}el]ost)u\x81\x85\x86\x87\x88\x89\x8f\x90\x91\x92\x93\x94";
  constexpr std::string_view kFixed1 = "Khq\x80", kFixed2 = "M", kFixed4 = "Jjr";
  constexpr std::string_view kFixed8 = "G\x95";  // BINFLOAT; FRAME (its length is only a hint)
  constexpr std::string_view kLength1 = "UC\x8c\x8a", kLength4 = "TXB\x8b", kLength8 = "\x8d\x8e";
  constexpr std::string_view kOneLine = "FILSVPgp", kTwoLines = "ci";
  size_t at = 0;
  const auto line = [&]() {  // an argument ended by a newline
    const size_t end = p.find('\n', at);
    if (end == std::string_view::npos) return false;
    at = end + 1;
    return true;
  };
  const auto in = [](std::string_view set, char op) {
    return set.find(op) != std::string_view::npos;
  };
  while (at < p.size()) {
    const char op = p[at++];
    if (op == '.') return "";  // STOP
    size_t fixed = 0, length_bytes = 0;
    if (in(kBare, op)) {
      // no argument
    } else if (in(kFixed1, op)) {
      fixed = 1;
    } else if (in(kFixed2, op)) {
      fixed = 2;
    } else if (in(kFixed4, op)) {
      fixed = 4;
    } else if (in(kFixed8, op)) {
      fixed = 8;
    } else if (in(kLength1, op)) {
      length_bytes = 1;
    } else if (in(kLength4, op)) {
      length_bytes = 4;
    } else if (in(kLength8, op)) {
      length_bytes = 8;
    } else if (in(kOneLine, op) || in(kTwoLines, op)) {
      if (!line() || (in(kTwoLines, op) && !line())) return "an unterminated argument";
    } else {
      return "unknown opcode " + std::to_string(static_cast<unsigned char>(op)) + " at byte " +
             std::to_string(at - 1);
    }
    const size_t left = p.size() - at;
    if (fixed > left || length_bytes > left) return "it ends inside an opcode";
    at += fixed;
    if (length_bytes > 0) {
      std::uint64_t length = 0;
      for (size_t i = 0; i < length_bytes; ++i)
        length |= std::uint64_t(static_cast<unsigned char>(p[at + i])) << (8 * i);
      at += length_bytes;
      if (length > p.size() - at) {
        return "an argument at byte " + std::to_string(at) + " claims " + std::to_string(length) +
               " bytes, " + std::to_string(p.size() - at) + " are left";
      }
      at += length;
    }
  }
  return "it ends without STOP";
}

bool is_pickle_name(std::string_view name) {
  return name.ends_with(".pkl") || name.ends_with("debug_pkl");
}

}  // namespace

void check_weights_archive(const std::filesystem::path& weights) {
  const std::string w = weights.string();
  const std::string bytes = weights_bytes(weights);
  const size_t n = bytes.size();
  // The end-of-central-directory record: 22 bytes and a comment of up to 64 KiB.
  constexpr std::uint32_t kEnd = 0x06054b50, kCentral = 0x02014b50, kLocal = 0x04034b50;
  size_t end = std::string::npos;
  if (n >= 22) {
    const size_t lowest = n - 22 > 65535 ? n - 22 - 65535 : 0;
    for (size_t i = n - 22 + 1; i-- > lowest;) {
      if (read_le<std::uint32_t>(bytes, i) == kEnd) {
        end = i;
        break;
      }
    }
  }
  if (end == std::string::npos) throw ModelError(w + ": not a libtorch archive (no zip directory)");
  const size_t entries = read_le<std::uint16_t>(bytes, end + 10);
  const size_t dir_size = read_le<std::uint32_t>(bytes, end + 12);
  size_t at = read_le<std::uint32_t>(bytes, end + 16);
  if (at > end || dir_size > end - at) {
    throw ModelError(w + ": not a libtorch archive (its zip directory lies outside the file)");
  }
  for (size_t e = 0; e < entries; ++e) {
    if (at + 46 > end || read_le<std::uint32_t>(bytes, at) != kCentral) {
      throw ModelError(w + ": not a libtorch archive (zip directory entry " + std::to_string(e) +
                       " is damaged)");
    }
    const std::uint16_t method = read_le<std::uint16_t>(bytes, at + 10);
    const size_t packed = read_le<std::uint32_t>(bytes, at + 20);
    const size_t size = read_le<std::uint32_t>(bytes, at + 24);
    const size_t name_length = read_le<std::uint16_t>(bytes, at + 28);
    const size_t extra_length = read_le<std::uint16_t>(bytes, at + 30);
    const size_t comment_length = read_le<std::uint16_t>(bytes, at + 32);
    const size_t offset = read_le<std::uint32_t>(bytes, at + 42);
    // Stored entries (the tensors) hold their size; deflated ones (libtorch's code/ records)
    // expand at most 1032-fold.
    const bool stored = method == 0 && packed == size;
    const bool deflated = method == 8 && size <= 1032 * packed + 64;
    if (!(stored || deflated) || offset > n || packed > n - offset) {
      throw ModelError(w + ": not a libtorch archive (zip entry " + std::to_string(e) + " claims " +
                       std::to_string(size) + " bytes (" + std::to_string(packed) +
                       " packed, method " + std::to_string(method) + ") at " +
                       std::to_string(offset) + " in a file of " + std::to_string(n) + ")");
    }
    if (at + 46 + name_length > end) {
      throw ModelError(w + ": not a libtorch archive (zip entry " + std::to_string(e) +
                       "'s name runs past its directory)");
    }
    const std::string_view name(bytes.data() + at + 46, name_length);
    if (is_pickle_name(name)) {
      // libtorch stores its pickles; their data follows the local header's name and extra.
      const auto refuse = [&](const std::string& why) {
        throw ModelError(w + ": not a libtorch archive (pickle " + std::string(name) + ": " + why +
                         ")");
      };
      if (!stored) refuse("compressed, libtorch stores its pickles");
      if (offset + 30 > n || read_le<std::uint32_t>(bytes, offset) != kLocal)
        refuse("no local header at " + std::to_string(offset));
      const size_t data = offset + 30 + read_le<std::uint16_t>(bytes, offset + 26) +
                          read_le<std::uint16_t>(bytes, offset + 28);
      if (data > n || size > n - data) refuse("its data lies outside the file");
      const std::string fault = pickle_fault(std::string_view(bytes.data() + data, size));
      if (!fault.empty()) refuse(fault);
    }
    at += 46 + name_length + extra_length + comment_length;
  }
}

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
