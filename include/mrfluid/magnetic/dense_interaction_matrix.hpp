#pragma once
/// \file dense_interaction_matrix.hpp
/// A dense symmetric interaction matrix of N dipoles, G (3N x 3N, H = G m), stored as its lower
/// triangle with the particles in a chosen order (block (oi, oj) couples particles order[oi] and
/// order[oj]; SlabEwaldSum orders them by height for its table's locality), and the product
/// field = G m that a mutual solve repeats every iteration.
///
/// The product runs in panels of `panel_columns` columns dealt to the threads in turn: a panel's
/// diagonal square as a selfadjoint product, the rectangle P below it as P m (the rows below) and
/// P^T m (its own rows, while P is still in cache), each thread into its own buffer; the buffers
/// are added in thread order, so a fixed thread count repeats bit for bit (core/parallel.hpp).
/// The last product is kept: the same moments again (a solve's final field, then the force
/// pass's energy) give the same field without the product. Writing the matrix (`write`) drops it.

#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/types.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <span>
#include <vector>

namespace mrfluid::magnetic {

class DenseInteractionMatrix {
 public:
  /// The matrix to (re)write for the particles in `order` (size N): resized to 3N x 3N, only
  /// its lower triangle (diagonal blocks included) is read. The kept product is dropped.
  [[nodiscard]] Eigen::MatrixXd& write(std::span<const Index> order) {
    order_.assign(order.begin(), order.end());
    const auto size = static_cast<Eigen::Index>(3 * order_.size());
    g_.resize(size, size);
    product_kept_ = false;
    return g_;
  }
  /// The stored matrix (the particles in `order()`, lower triangle).
  [[nodiscard]] const Eigen::MatrixXd& stored() const noexcept { return g_; }
  [[nodiscard]] std::span<const Index> order() const noexcept { return order_; }

  /// field[i] = (G m)_i for every particle i [A/m], m the moments in the particles' own order
  /// [A m^2]. Runs on one thread below `parallel_min_particles`.
  void multiply(std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m,
                std::size_t parallel_min_particles) const noexcept {
    const Index n = order_.size();
    if (n == 0) return;  // nothing to multiply (and no buffers to map)
    if (product_kept_ && last_moments_.size() == n &&
        std::equal(moment_A_m2.begin(), moment_A_m2.begin() + static_cast<std::ptrdiff_t>(n), last_moments_.begin(),
                   [](const Vec3& u, const Vec3& v) { return (u.array() == v.array()).all(); })) {
      std::copy(last_field_.begin(), last_field_.end(), field_A_m.begin());
      return;
    }
    const auto size = static_cast<Eigen::Index>(3 * n);
    sorted_moments_.resize(n);
    for (Index o = 0; o < n; ++o) sorted_moments_[o] = moment_A_m2[order_[o]];
    const int threads = parallel::threads_for(n, parallel_min_particles);
    field_buffers_.reset(threads, n, Vec3::Zero());
    Eigen::Map<const Eigen::VectorXd> m(flat_data(sorted_moments_), size);
    const Eigen::Index panels = (size + panel_columns - 1) / panel_columns;
    MRFLUID_OMP(parallel num_threads(threads))
    {
      const int thread = parallel::thread_id();
      const int thread_total = parallel::thread_count();
      Eigen::Map<Eigen::VectorXd> h(field_buffers_.of(thread)->data(), size);
      for (Eigen::Index k = thread; k < panels; k += thread_total) {
        const Eigen::Index c = k * panel_columns;
        const Eigen::Index width = std::min(panel_columns, size - c);
        const Eigen::Index below = size - c - width;
        h.segment(c, width).noalias() +=
            g_.block(c, c, width, width).template selfadjointView<Eigen::Lower>() * m.segment(c, width);
        if (below > 0) {
          const auto lower = g_.block(c + width, c, below, width);
          h.segment(c + width, below).noalias() += lower * m.segment(c, width);
          h.segment(c, width).noalias() += lower.transpose() * m.segment(c + width, below);
        }
      }
      MRFLUID_OMP(barrier)
      const parallel::Range rows = parallel::block_of(n, thread, thread_total);
      for (std::size_t o = rows.begin; o < rows.end; ++o) {
        Vec3 sum = field_buffers_.of(0)[o];
        for (int t = 1; t < field_buffers_.threads(); ++t) sum += field_buffers_.of(t)[o];
        field_A_m[order_[o]] = sum;
      }
    }
    last_moments_.assign(moment_A_m2.begin(), moment_A_m2.begin() + static_cast<std::ptrdiff_t>(n));
    last_field_.assign(field_A_m.begin(), field_A_m.begin() + static_cast<std::ptrdiff_t>(n));
    product_kept_ = true;
  }

  /// Columns per panel of the product (a multiple of 3; 48 x 1086 doubles = 0.4 MB at N = 362).
  static constexpr Eigen::Index panel_columns = 48;

 private:
  Eigen::MatrixXd g_;
  std::vector<Index> order_;
  /// Aligned for Eigen's widest packets, so that the products sum in one order (parallel.hpp).
  mutable std::vector<Vec3, Eigen::aligned_allocator<Vec3>> sorted_moments_;
  mutable std::vector<Vec3> last_moments_, last_field_;  ///< the kept product
  mutable bool product_kept_ = false;
  mutable parallel::ThreadBuffers<Vec3> field_buffers_;
};

}  // namespace mrfluid::magnetic
