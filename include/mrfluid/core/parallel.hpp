#pragma once
/// \file parallel.hpp
/// OpenMP, guarded: the library's parallel loops use these and nothing else from OpenMP, so that a
/// build without OpenMP (no -fopenmp) compiles the same code serially and warning-free (no
/// -Wunknown-pragmas under -Wall).
///
///   MRFLUID_OMP(parallel for schedule(static))   // `#pragma omp parallel for schedule(static)`
///   for (std::ptrdiff_t i = 0; i < n; ++i) ...   // under _OPENMP, nothing otherwise
///
/// Determinism (docs/parallel.md): every parallel loop of the library uses a static schedule or
/// writes each result from exactly one iteration, and sums over threads are reduced in thread
/// order (ThreadBuffers), never by atomics in run-time order; so a run repeats bit for bit for a
/// fixed thread count.
///
/// The thread count is OpenMP's (OMP_NUM_THREADS, omp_set_num_threads, set_thread_count below).

#include "mrfluid/core/diagnostics.hpp"
#include "mrfluid/core/interaction.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#define MRFLUID_OMP_STRINGIFY(...) #__VA_ARGS__
#define MRFLUID_OMP(...) _Pragma(MRFLUID_OMP_STRINGIFY(omp __VA_ARGS__))
#else
#define MRFLUID_OMP(...)
#endif

namespace mrfluid::parallel {

/// True when the library was compiled with OpenMP.
[[nodiscard]] constexpr bool enabled() noexcept {
#if defined(_OPENMP)
  return true;
#else
  return false;
#endif
}

/// The number of threads a parallel region started now would use (1 without OpenMP).
[[nodiscard]] inline int max_threads() noexcept {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Inside a parallel region: the number of its threads and this thread's number (1 and 0 outside
/// one, and without OpenMP).
[[nodiscard]] inline int thread_count() noexcept {
#if defined(_OPENMP)
  return omp_get_num_threads();
#else
  return 1;
#endif
}
[[nodiscard]] inline int thread_id() noexcept {
#if defined(_OPENMP)
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// Sets the number of threads of later parallel regions (n >= 1; ignored without OpenMP).
inline void set_thread_count(int n) noexcept {
#if defined(_OPENMP)
  omp_set_num_threads(std::max(1, n));
#else
  static_cast<void>(n);
#endif
}

/// The [begin, end) share of `count` items that thread `thread` of `threads` takes under a static
/// schedule in contiguous blocks (the first count % threads threads take one more).
struct Range {
  std::size_t begin = 0;
  std::size_t end = 0;
};
[[nodiscard]] constexpr Range block_of(std::size_t count, int thread, int threads) noexcept {
  const auto t = static_cast<std::size_t>(thread);
  const auto nt = static_cast<std::size_t>(std::max(1, threads));
  const std::size_t base = count / nt, extra = count % nt;
  const std::size_t begin = t * base + std::min(t, extra);
  return Range{begin, begin + base + (t < extra ? 1 : 0)};
}

/// One buffer of `size` values per thread, for scatter sums (forces of pairs) that are reduced
/// afterwards in thread order, so that the total does not depend on which thread ran first.
/// Thread 0 may write straight into the destination instead (see `reduce_into`). The storage is
/// aligned for Eigen's widest packets: Eigen products over a buffer peel to alignment at run
/// time, so with AVX a buffer at a varying address would sum in a varying order.
template <class T>
class ThreadBuffers {
 public:
  /// Sizes `threads` buffers of `size` values each and zeroes them (keeps the capacity).
  void reset(int threads, std::size_t size, const T& zero) {
    threads_ = std::max(1, threads);
    size_ = size;
    data_.assign(static_cast<std::size_t>(threads_) * size, zero);
  }
  [[nodiscard]] int threads() const noexcept { return threads_; }
  [[nodiscard]] T* of(int thread) noexcept {
    return data_.data() + static_cast<std::size_t>(thread) * size_;
  }
  /// destination[k] += buffer_0[k] + buffer_1[k] + ... in thread order, for k in [begin, end).
  template <class Destination>
  void reduce_into(Destination& destination, std::size_t begin, std::size_t end) const noexcept {
    for (std::size_t k = begin; k < end; ++k) {
      T sum = data_[k];
      for (int t = 1; t < threads_; ++t) sum += data_[static_cast<std::size_t>(t) * size_ + k];
      destination[k] += sum;
    }
  }

 private:
  std::vector<T, Eigen::aligned_allocator<T>> data_;
  std::size_t size_ = 0;
  int threads_ = 1;
};

/// One flag buffer per thread: kernels running on thread t raise into `context(ctx, t)`, and
/// `merge_into(ctx)` hands the flags on to ctx's buffer in thread order after the loop (a
/// FlagBuffer is not safe to share between threads).
class ThreadFlags {
 public:
  void reset(int threads) { buffers_.assign(static_cast<std::size_t>(std::max(1, threads)), {}); }
  [[nodiscard]] StepContext context(const StepContext& ctx, int thread) noexcept {
    StepContext local = ctx;
    if (ctx.flags != nullptr) local.flags = &buffers_[static_cast<std::size_t>(thread)];
    return local;
  }
  void merge_into(const StepContext& ctx) const noexcept {
    if (ctx.flags == nullptr) return;
    for (const FlagBuffer& b : buffers_) {
      for (std::size_t k = 0; k < b.size(); ++k) ctx.flags->raise(b[k]);
    }
  }

 private:
  std::vector<FlagBuffer> buffers_;
};

/// Runs `body(begin, end, thread)` on `threads` threads, each over its contiguous static block of
/// [0, count) (block_of), and returns their results (a Sum, e.g. energies) added in thread order.
/// `partial` is the caller's scratch (one Sum per thread; no allocation once it has grown).
template <class Sum, class Body>
Sum for_blocks(std::size_t count, int threads, std::vector<Sum>& partial, Body&& body) {
  if (threads <= 1) return body(std::size_t{0}, count, 0);
  partial.assign(static_cast<std::size_t>(threads), Sum{});
  MRFLUID_OMP(parallel num_threads(threads))
  {
    const int thread = thread_id();
    const Range r = block_of(count, thread, thread_count());
    partial[static_cast<std::size_t>(thread)] = body(r.begin, r.end, thread);
  }
  Sum total = partial[0];
  for (std::size_t t = 1; t < partial.size(); ++t) total += partial[t];
  return total;
}

/// The thread count for a loop of `count` items: 1 below `min_count` (a parallel region costs a
/// few microseconds), else max_threads().
[[nodiscard]] inline int threads_for(std::size_t count, std::size_t min_count) noexcept {
  return count < min_count ? 1 : max_threads();
}

}  // namespace mrfluid::parallel
