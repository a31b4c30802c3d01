// How long one cycle of a node took: its wall time, and the CPU time of the thread that ran it.
// The two differ by the time the thread waited (for a core, for a lock, for the disk); on a
// shared machine the wall time carries the other processes' load, the CPU time only the cycle's
// own work. The nodes publish both (~cycle_ms, ~cycle_cpu_ms) for soak tests and profiling.
#pragma once

#include <time.h>

#include <chrono>

namespace terp_common {

/// The CPU time the calling thread has used [ms] (CLOCK_THREAD_CPUTIME_ID).
inline double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

/// Started on construction; wallMs() and cpuMs() measure from then, on the constructing thread.
class CycleTimer {
 public:
  CycleTimer() : wall_start_(std::chrono::steady_clock::now()), cpu_start_(threadCpuMs()) {}

  /// Wall time since construction [ms].
  double wallMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start_)
        .count();
  }
  /// CPU time of this thread since construction [ms]; call it on the constructing thread.
  double cpuMs() const { return threadCpuMs() - cpu_start_; }

 private:
  std::chrono::steady_clock::time_point wall_start_;
  double cpu_start_;
};

}  // namespace terp_common
