#include "engine/module_timing.hpp"

namespace rescue {

void ModuleTiming::add(std::string_view module, double ms, std::int64_t calls) {
  for (Entry& e : entries_) {
    if (e.module == module) {
      e.calls += calls;
      e.ms_total += ms;
      return;
    }
  }
  entries_.push_back({std::string(module), calls, ms});
}

void ModuleTiming::set_background(std::string_view module, double ms, std::int64_t calls) {
  for (Entry& e : entries_) {
    if (e.module == module) {
      e = {std::string(module), calls, ms, true};
      return;
    }
  }
  entries_.push_back({std::string(module), calls, ms, true});
}

double ModuleTiming::ms_total() const {
  double sum = 0.0;
  for (const Entry& e : entries_) sum += e.background ? 0.0 : e.ms_total;
  return sum;
}

}  // namespace rescue
