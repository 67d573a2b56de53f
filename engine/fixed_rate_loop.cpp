#include "engine/fixed_rate_loop.hpp"

#include <stdexcept>

namespace rescue {

FixedRateLoop::FixedRateLoop(int tick_hz) : tick_hz_(tick_hz) {
  if (tick_hz <= 0) throw std::invalid_argument("tick rate must be positive");
}

void FixedRateLoop::add_task(std::string name, int period_ticks,
                             std::function<void(std::int64_t)> task) {
  if (period_ticks <= 0) {
    throw std::invalid_argument("task '" + name + "': period must be at least one tick");
  }
  tasks_.push_back({std::move(name), period_ticks, std::move(task)});
}

void FixedRateLoop::add_task_hz(std::string name, int rate_hz,
                                std::function<void(std::int64_t)> task) {
  if (rate_hz <= 0 || rate_hz > tick_hz_ || tick_hz_ % rate_hz != 0) {
    throw std::invalid_argument("task '" + name + "': rate " + std::to_string(rate_hz) +
                                " Hz must divide the tick rate of " + std::to_string(tick_hz_) +
                                " Hz");
  }
  add_task(std::move(name), tick_hz_ / rate_hz, std::move(task));
}

void FixedRateLoop::step() {
  for (const Task& task : tasks_) {
    if (tick_ % task.period_ticks == 0) task.run(tick_);
  }
  ++tick_;
}

std::int64_t FixedRateLoop::run(const std::function<bool()>& stop, std::int64_t max_ticks) {
  std::int64_t ran = 0;
  while (ran < max_ticks && !stop()) {
    step();
    ++ran;
  }
  return ran;
}

}  // namespace rescue
