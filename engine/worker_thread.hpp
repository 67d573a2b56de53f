#pragma once
// One long-lived thread that runs submitted jobs in the order they came, for work that may go
// on beside the main loop (a network's inference). Jobs that throw hand the exception to
// their future.

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

namespace rescue {

class WorkerThread {
 public:
  // `on_start` runs first on the new thread (per-thread settings such as a thread count).
  explicit WorkerThread(std::function<void()> on_start = {});
  // Finishes the jobs already submitted, then joins.
  ~WorkerThread();
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  // Queues `job`; the future is ready once it has run.
  std::future<void> submit(std::function<void()> job);

 private:
  void run(std::function<void()> on_start);

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::packaged_task<void()>> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace rescue
