#include "engine/log.hpp"

#include <atomic>
#include <cstdio>

namespace rescue {

namespace {
std::atomic<LogLevel> g_level{LogLevel::info};
constexpr const char* kPrefix[] = {"debug", "info", "warning", "error"};
}  // namespace

void set_log_level(LogLevel level) {
  g_level = level;
}
LogLevel log_level() {
  return g_level;
}

void log(LogLevel level, std::string_view message) {
  if (level < g_level || level == LogLevel::quiet) return;
  std::fprintf(stderr, "rescue: %s: %.*s\n", kPrefix[static_cast<int>(level)],
               static_cast<int>(message.size()), message.data());
}

}  // namespace rescue
