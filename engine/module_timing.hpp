#pragma once
// Wall time spent per named module of a run (physics, render, metric map, ...): how often each
// ran and for how many milliseconds in all, measured with the steady clock. The orchestrating
// code times each module's call; the modules themselves never see this.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rescue {

class ModuleTiming {
 public:
  struct Entry {
    std::string module;
    std::int64_t calls = 0;
    double ms_total = 0.0;
    bool background = false;  // ran on another thread, beside the main loop
  };

  // Times one call of `module` from construction to destruction.
  class Scope {
   public:
    Scope(ModuleTiming& timing, std::string_view module)
        : timing_(timing), module_(module), start_(std::chrono::steady_clock::now()) {}
    ~Scope() {
      timing_.add(module_, std::chrono::duration<double, std::milli>(
                               std::chrono::steady_clock::now() - start_)
                               .count());
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    ModuleTiming& timing_;
    std::string_view module_;
    std::chrono::steady_clock::time_point start_;
  };

  // Adds `calls` calls of `module` taking `ms` milliseconds in all.
  void add(std::string_view module, double ms, std::int64_t calls = 1);
  Scope measure(std::string_view module) { return Scope(*this, module); }
  // Sets the total of a module that runs on another thread (its time overlaps the others').
  void set_background(std::string_view module, double ms, std::int64_t calls);

  // Every module timed so far, in the order each was first timed.
  const std::vector<Entry>& entries() const { return entries_; }
  // The sum over the modules of the main thread, milliseconds.
  double ms_total() const;

 private:
  std::vector<Entry> entries_;
};

}  // namespace rescue
