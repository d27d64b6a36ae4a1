#pragma once
/// \file slab_ewald_pairs.hpp
/// SlabEwaldSum's pair storage (slab_ewald_sum.hpp): the particles in order of height (the
/// table's locality), the interaction matrix G built in that order, every pair's force gradient
/// stored beside it, and the one loop over the stored pairs that the force, motion and fused
/// passes share. Pair (oi, oj > oi) of the order is stored at row_offset(oi, n) + (oj - oi - 1).

#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/slab_ewald_lattice.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

class SlabEwaldPairs {
 public:
  /// Sorts the particles by height z (stable for equal heights only as std::sort is).
  void sort_by_height(const Particles& particles) {
    const Index n = particles.size();
    order_.resize(n);
    for (Index i = 0; i < n; ++i) order_[i] = i;
    const auto x = particles.position();
    std::sort(order_.begin(), order_.end(), [&](Index u, Index v) { return x[u].z() < x[v].z(); });
  }
  /// The particles by height (set by `sort_by_height`).
  [[nodiscard]] std::span<const Index> order() const noexcept { return order_; }

  /// Per pair: the kernel's force gradient less grad R, or grad R alone where `generic` is set
  /// (coincident centres, a kernel gradient not symmetric in all indices). Valid after
  /// `build_with_gradients`.
  [[nodiscard]] const TensorGradient* gradients() const noexcept { return gradient_.data(); }
  [[nodiscard]] const unsigned char* generic() const noexcept { return generic_.data(); }

  /// G = T_kernel + R in the order of height (block (oi, oj) couples particles order[oi] and
  /// order[oj]): its lower triangle and diagonal blocks, column after column. Columns split
  /// over `threads`; every entry is written by one iteration, so the result does not depend on
  /// the thread count.
  template <DipoleKernel Kernel>
  void build(const Particles& particles, const SlabEwaldLattice& lattice, const Kernel& kernel, Eigen::MatrixXd& g,
             int threads) const {
    build_pairs(particles, lattice, kernel, g, threads, nullptr, nullptr);
  }
  /// `build`, and every pair's force gradient in the order `for_each_pair` visits them.
  template <DipoleKernel Kernel>
  void build_with_gradients(const Particles& particles, const SlabEwaldLattice& lattice, const Kernel& kernel,
                            Eigen::MatrixXd& g, int threads) {
    const Index n = particles.size();
    gradient_.resize(n * (n - 1) / 2 + 1);
    generic_.assign(n * (n - 1) / 2 + 1, 0);
    build_pairs(particles, lattice, kernel, g, threads, gradient_.data(), generic_.data());
  }

  /// The stored pairs' one loop (SlabEwaldSum's force, motion and fused passes): the pairs
  /// (oi, oj > oi) in the order of height, rows dealt round-robin over `threads`. Per pair
  /// visit(thread, out, row, i, j, pair index), `out` this thread's pointers into `buffers` and
  /// `row` (a copy of `zero` per row) gathering row i's sums; then finish_row(thread, out, row,
  /// i); after a barrier, reduce(rows), `rows` this thread's block of particles for the buffers'
  /// reduction in thread order. Each thread visits through its own copy of `visit`, so that its
  /// captures (by value) stay in registers: through a reference they are reloaded after every
  /// vector store, which may alias them (~10% slower passes).
  template <class RowSums, std::size_t Buffers, class Visit, class FinishRow, class Reduce>
  void for_each_pair(Index n, int threads, const RowSums& zero,
                     const std::array<parallel::ThreadBuffers<Vec3>*, Buffers>& buffers, const Visit& visit,
                     const FinishRow& finish_row, const Reduce& reduce) const {
    static_cast<void>(threads);  // used only by the pragma
    MRFLUID_OMP(parallel num_threads(threads))
    {
      const int thread = parallel::thread_id();
      const int thread_total = parallel::thread_count();
      std::array<Vec3*, Buffers> out{};
      for (std::size_t b = 0; b < Buffers; ++b) out[b] = buffers[b]->of(thread);
      const Index* const order = order_.data();
      Visit pair_visit = visit;
      for (Index oi = static_cast<Index>(thread); oi < n; oi += static_cast<Index>(thread_total)) {
        const Index i = order[oi];
        RowSums row = zero;
        std::size_t pair = row_offset(oi, n);
        for (Index oj = oi + 1; oj < n; ++oj) pair_visit(thread, out, row, i, order[oj], pair++);
        finish_row(thread, out, std::as_const(row), i);
      }
      MRFLUID_OMP(barrier)
      reduce(parallel::block_of(n, thread, thread_total));
    }
  }

  /// Pairs (oi, oj > oi) in order of height before row oi: sum_{k < oi} (n - 1 - k).
  [[nodiscard]] static std::size_t row_offset(Index oi, Index n) noexcept { return oi * (n - 1) - oi * (oi - 1) / 2; }

 private:
  template <DipoleKernel Kernel>
  void build_pairs(const Particles& particles, const SlabEwaldLattice& lattice, const Kernel& kernel,
                   Eigen::MatrixXd& g, int threads, TensorGradient* gradients, unsigned char* generic) const {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const auto size = static_cast<Eigen::Index>(3 * n);
    g.resize(size, size);
    const Mat3 self = lattice.self();
    static_cast<void>(threads);  // used only by the pragma
    MRFLUID_OMP(parallel for num_threads(threads) schedule(static, 1))
    for (Index oi = 0; oi < n; ++oi) {
      const Index i = order_[oi];
      const auto column = static_cast<Eigen::Index>(3 * oi);
      g.template block<3, 3>(column, column) = self;
      std::size_t pair = row_offset(oi, n);
      for (Index oj = oi + 1; oj < n; ++oj) {
        const Index j = order_[oj];
        const Vec3 d = lattice.separation(x[i], x[j]);
        Mat3 t;
        const std::size_t this_pair = pair++;
        TensorGradient* gradient = gradients != nullptr ? gradients + this_pair : nullptr;
        lattice.smooth(d, t, gradient);
        const double r = d.norm();
        bool whole = false;  // the pair's whole force gradient stored
        if (r > 0.0) {
          const DipoleCoupling c = kernel.coupling(r, a[i], a[j]);
          t += c.tensor(d / r);
          // The force pass then contracts the kernel's gradient less grad R in one; a pair whose
          // kernel gradient is not of that form keeps grad R and its kernel is evaluated there.
          TensorGradient kernel_gradient;
          if (gradient != nullptr && kernel_force_gradient(c, d / r, r, kernel_gradient)) {
            for (std::size_t k = 0; k < 10; ++k) {
              gradient->component[k] = kernel_gradient.component[k] - gradient->component[k];
            }
            whole = true;
          }
        }
        if (generic != nullptr && !whole) generic[this_pair] = 1;
        g.template block<3, 3>(static_cast<Eigen::Index>(3 * oj), column) = t;
      }
    }
  }

  std::vector<Index> order_;              ///< particles by height
  std::vector<TensorGradient> gradient_;  ///< per pair (see `gradients`)
  std::vector<unsigned char> generic_;    ///< [0/1] per pair
};

}  // namespace mrfluid::magnetic
