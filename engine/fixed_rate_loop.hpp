#pragma once
// The simulation clock: an integer tick counter at a fixed rate, with tasks that run every N
// ticks. It never looks at the wall clock; pacing to real time is a viewer's option.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rescue {

class FixedRateLoop {
 public:
  // tick_hz: ticks per simulated second (> 0).
  explicit FixedRateLoop(int tick_hz);

  // Adds a task run every `period_ticks` ticks, at ticks 0, period, 2 * period, ...
  // Tasks of one tick run in the order they were added.
  void add_task(std::string name, int period_ticks, std::function<void(std::int64_t tick)> task);

  // Adds a task at `rate_hz`, which must divide the tick rate; throws std::invalid_argument
  // naming the task otherwise.
  void add_task_hz(std::string name, int rate_hz, std::function<void(std::int64_t tick)> task);

  // Runs one tick: every due task, then advances the counter.
  void step();

  // Runs ticks until `stop()` returns true (checked before each tick) or max_ticks have run.
  // Returns the number of ticks run.
  std::int64_t run(const std::function<bool()>& stop, std::int64_t max_ticks);

  std::int64_t tick() const { return tick_; }
  int tick_hz() const { return tick_hz_; }
  double dt_s() const { return 1.0 / tick_hz_; }
  double sim_time_s() const { return static_cast<double>(tick_) / tick_hz_; }

 private:
  struct Task {
    std::string name;
    int period_ticks;
    std::function<void(std::int64_t)> run;
  };
  int tick_hz_;
  std::int64_t tick_ = 0;
  std::vector<Task> tasks_;
};

}  // namespace rescue
