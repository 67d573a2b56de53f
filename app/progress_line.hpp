#pragma once
// One status line on stderr while a run goes on, rewritten in place at most a few times per
// second; silent when stderr is not a terminal (logs and CI stay clean).

#include <chrono>
#include <string>

namespace rescue {

class ProgressLine {
 public:
  // enabled: whether to draw at all; the default asks whether stderr is a terminal.
  ProgressLine();
  explicit ProgressLine(bool enabled) : enabled_(enabled) {}
  ~ProgressLine() { clear(); }

  // Whether a new line is due (a quarter of a second since the last); false when disabled.
  bool due() const;
  // Draws `text` over the previous line.
  void show(const std::string& text);
  // Wipes the line (before the run prints anything else).
  void clear();

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace rescue
