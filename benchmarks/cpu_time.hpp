#pragma once
// Process CPU time [s] (CLOCK_PROCESS_CPUTIME_ID): the reports time single-threaded runs by the
// CPU they used, not by the wall clock, because the development machine is shared (loads of 5-13
// on 2 cores while these numbers were taken) and the wall clock there measures the other jobs.
// Multi-threaded timings (docs/parallel.md) need the wall clock on an idle machine instead.
#include <ctime>

namespace perf {

inline double cpu_seconds() noexcept {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace perf
