#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "terp_common/cycle_timer.h"

namespace terp_common {
namespace {

// Sleeping is wall time without CPU time: what a preempted cycle looks like.
TEST(CycleTimer, SleepCountsAsWallTimeNotCpuTime) {
  const CycleTimer timer;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_GE(timer.wallMs(), 50.0);
  EXPECT_LT(timer.cpuMs(), 25.0);
}

// Work on this thread is CPU time, and never more of it than wall time has passed.
TEST(CycleTimer, WorkCountsAsCpuTime) {
  const CycleTimer timer;
  volatile double sink = 0.0;
  while (timer.cpuMs() < 20.0) {
    for (int i = 0; i < 1000; ++i) sink = sink + 1e-9 * i;
  }
  const double cpu = timer.cpuMs();
  EXPECT_GE(cpu, 20.0);
  EXPECT_GE(timer.wallMs(), cpu - 1e-3);
}

}  // namespace
}  // namespace terp_common
