#include "app/progress_line.hpp"

#include <cstdio>

#include <unistd.h>

namespace rescue {

ProgressLine::ProgressLine() : enabled_(isatty(STDERR_FILENO) == 1) {}

bool ProgressLine::due() const {
  return enabled_ && std::chrono::steady_clock::now() - last_ >= std::chrono::milliseconds(250);
}

void ProgressLine::show(const std::string& text) {
  if (!enabled_) return;
  last_ = std::chrono::steady_clock::now();
  // Carriage return, the text, then erase to the end of the line (a shorter text leaves no
  // tail of the previous one).
  std::fprintf(stderr, "\r%s\033[K", text.c_str());
  std::fflush(stderr);
  shown_ = true;
}

void ProgressLine::clear() {
  if (!shown_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace rescue
