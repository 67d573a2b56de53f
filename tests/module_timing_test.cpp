// The per-module time budget (ModuleTiming), the worker thread the segmentation may run on,
// and the report's `timing` section built from them.

#include <atomic>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "app/mission.hpp"
#include "engine/module_timing.hpp"
#include "engine/worker_thread.hpp"

namespace rescue {
namespace {

TEST(ModuleTiming, CountsCallsAndTimeInTheOrderModulesFirstRan) {
  ModuleTiming timing;
  timing.add("render", 2.0);
  timing.add("physics", 0.5, 10);
  timing.add("render", 3.0);
  {
    const ModuleTiming::Scope timed(timing, "sleep");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  timing.set_background("network", 100.0, 4);
  ASSERT_EQ(timing.entries().size(), 4u);
  EXPECT_EQ(timing.entries()[0].module, "render");
  EXPECT_EQ(timing.entries()[0].calls, 2);
  EXPECT_DOUBLE_EQ(timing.entries()[0].ms_total, 5.0);
  EXPECT_EQ(timing.entries()[1].calls, 10);
  // A sleep of 20 ms measures at least that (the steady clock never runs short).
  EXPECT_GE(timing.entries()[2].ms_total, 20.0);
  EXPECT_TRUE(timing.entries()[3].background);
  // The background module's time overlaps the others': it is not in the main thread's sum.
  EXPECT_NEAR(timing.ms_total(), 5.5 + timing.entries()[2].ms_total, 1e-9);
}

TEST(ModuleTiming, TheReportGivesPerCallTimesSharesAndTheRest) {
  ModuleTiming timing;
  timing.add("render", 300.0, 100);
  timing.add("physics", 100.0, 1000);
  timing.set_background("segmentation_network", 500.0, 10);
  const nlohmann::json t = timing_report(timing, 1.0);  // one second of wall time
  EXPECT_DOUBLE_EQ(t["render"]["ms_per_call"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(t["render"]["share_of_wall"].get<double>(), 0.3);
  EXPECT_EQ(t["render"]["thread"], "main");
  EXPECT_EQ(t["segmentation_network"]["thread"], "second");
  // What no main-thread module accounts for.
  EXPECT_DOUBLE_EQ(t["other"]["ms_total"].get<double>(), 600.0);
}

TEST(WorkerThread, RunsJobsInOrderAndHandsBackTheirExceptions) {
  std::vector<int> order;
  std::future<void> failed;
  {
    WorkerThread worker;
    std::vector<std::future<void>> done;
    for (int i = 0; i < 5; ++i) done.push_back(worker.submit([&order, i] { order.push_back(i); }));
    failed = worker.submit([] { throw std::runtime_error("network failed"); });
    for (auto& d : done) d.get();
  }  // the destructor finishes what was submitted, then joins
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_THROW(failed.get(), std::runtime_error);
}

TEST(WorkerThread, RunsItsStartHookOnItsOwnThread) {
  std::thread::id hook_thread, job_thread;
  {
    WorkerThread worker([&] { hook_thread = std::this_thread::get_id(); });
    worker.submit([&] { job_thread = std::this_thread::get_id(); }).get();
  }
  EXPECT_EQ(hook_thread, job_thread);
  EXPECT_NE(job_thread, std::this_thread::get_id());
}

}  // namespace
}  // namespace rescue
