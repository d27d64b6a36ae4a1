#pragma once
/// \file near_block.hpp
/// The per-step pair loops of NearFieldUpdate (near_field_update.hpp): each near pair's kernel
/// at the current separations, the Jacobi sweeps of the near block and the pairs' force and
/// energy changes. The physics (what is recorded at a solve, what the sweeps converge to) is
/// documented there; this file is about how the loops visit the pairs.
///
/// Two orders, chosen by the particle count alone (so that a run does not depend on the thread
/// count):
///  - below `gather_min_particles` (2048), **by pairs**, on one thread: each pair is read once,
///    in order, and adds to both of its particles. The pairs' data stream through the cache; the
///    per-particle arrays (N x 24 bytes) stay in L1. At the paper's 362 particles and ~6 k near
///    pairs this is 1.3x faster per step than the gather below on one thread (docs/performance.md).
///  - from `gather_min_particles` on, **by particles**: each particle gathers its partners'
///    fields and force changes through an adjacency (CSR) built when the pairs are set, so every
///    result is written by one iteration and the loops split over the OpenMP threads (static
///    schedule) with nothing shared.
/// The two orders add the same terms in different orders: they agree to rounding
/// (tests/magnetic/test_near_block.cpp).
///
/// The kernels are kept as a structure of arrays (one Eigen array per coefficient). For a kernel
/// that says where it becomes the point dipole (`point_dipole_beyond_m(a_i, a_j)`, as
/// PointDipole and VolumeAveragedDipole do), the point-dipole coefficients of all pairs are one
/// array expression, which Eigen vectorizes (sqrt and division included, which g++ does not
/// vectorize in a plain loop under the default -fmath-errno), and the few pairs inside that
/// distance are then redone by the kernel itself.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"

#include <Eigen/Core>

#include <cmath>
#include <concepts>
#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace mrfluid::magnetic::detail {

/// A kernel that is the point dipole (dipole.hpp) at and beyond a distance of the two radii [m].
template <class K>
concept PointDipoleBeyond = DipoleKernel<K> && requires(const K& k, double a_i, double a_j) {
  { k.point_dipole_beyond_m(a_i, a_j) } -> std::convertible_to<double>;
};

/// A near pair's ends and its force and energy at the solve.
struct NearPairAtSolve {
  std::uint32_t i = 0, j = 0;
  Vec3 force_on_i_N = Vec3::Zero();  ///< F_ij(m^0_i, m^0_j, r^0_ij) [N]
  double energy_J = 0.0;             ///< U_ij(m^0_i, m^0_j, r^0_ij) [J]
};

template <DipoleKernel Kernel>
class NearBlock {
 public:
  /// From this many particles on the loops gather per particle (and run on the threads).
  static constexpr std::size_t default_gather_min_particles = 2048;

  explicit NearBlock(std::size_t gather_min_particles = default_gather_min_particles)
      : gather_min_particles_(gather_min_particles) {}

  /// The pairs of a solve (or of a loaded checkpoint) among `n` particles; the first
  /// `sweep_pairs` of them (all by default) enter the sweeps.
  void set_pairs(std::span<const NearPairAtSolve> pairs, Index n, std::size_t sweep_pairs = std::numeric_limits<std::size_t>::max()) {
    pairs_.assign(pairs.begin(), pairs.end());
    sweep_pairs_ = std::min(sweep_pairs, pairs_.size());
    beyond_.clear();  // set at the next `couple`, which has the radii
    n_ = n;
    gather_ = n >= gather_min_particles_;
    if (gather_) build_adjacency(n);
  }
  [[nodiscard]] bool gathers() const noexcept { return gather_; }

  /// Each pair's kernel at the positions `x` [m] (radii `a` [m]).
  void couple(std::span<const Vec3> x, std::span<const double> a, const Domain& domain, const Kernel& kernel,
              int threads) {
    const auto pairs = static_cast<Eigen::Index>(pairs_.size());
    for (auto* column : {&dx_, &dy_, &dz_, &distance_, &iso_, &axial_, &iso_slope_, &axial_slope_}) {
      column->resize(pairs);
    }
    static_cast<void>(threads);  // used only by the pragmas
    MRFLUID_OMP(parallel for num_threads(gather_ ? threads : 1) schedule(static))
    for (Eigen::Index k = 0; k < pairs; ++k) {
      const NearPairAtSolve& p = pairs_[static_cast<std::size_t>(k)];
      const Vec3 d = domain.minimum_image(x[p.j] - x[p.i]);
      dx_[k] = d[0];
      dy_[k] = d[1];
      dz_[k] = d[2];
    }
    if constexpr (PointDipoleBeyond<Kernel>) {
      if (beyond_.size() != pairs_.size()) {
        beyond_.resize(pairs_.size());
        for (std::size_t k = 0; k < pairs_.size(); ++k) {
          beyond_[k] = kernel.point_dipole_beyond_m(a[pairs_[k].i], a[pairs_[k].j]);
        }
      }
      // The point dipole for every pair (dipole.hpp: A = -1/(4 pi r^3), B = -3 A, A' = -3 A / r,
      // B' = 9 A / r), then the pairs inside the kernel's own range (and coincident centres).
      constexpr double inv_4pi = 1.0 / (4.0 * constants::pi);
      distance_ = (dx_.square() + dy_.square() + dz_.square()).sqrt();
      inverse_ = distance_.inverse();
      dx_ *= inverse_;  // now the unit vector n_ij
      dy_ *= inverse_;
      dz_ *= inverse_;
      iso_ = -inv_4pi * inverse_.cube();
      axial_ = -3.0 * iso_;
      iso_slope_ = -3.0 * iso_ * inverse_;
      axial_slope_ = 9.0 * iso_ * inverse_;
      for (Eigen::Index k = 0; k < pairs; ++k) {
        if (distance_[k] > 0.0 && distance_[k] >= beyond_[static_cast<std::size_t>(k)]) continue;
        const NearPairAtSolve& p = pairs_[static_cast<std::size_t>(k)];
        if (distance_[k] > 0.0) {
          store(k, kernel.coupling(distance_[k], a[p.i], a[p.j]));
        } else {  // coincident: no coupling, and a zero unit vector instead of 0 * infinity
          store(k, DipoleCoupling{});
          dx_[k] = dy_[k] = dz_[k] = 0.0;
        }
      }
    } else {
      MRFLUID_OMP(parallel for num_threads(gather_ ? threads : 1) schedule(static))
      for (Eigen::Index k = 0; k < pairs; ++k) {
        const NearPairAtSolve& p = pairs_[static_cast<std::size_t>(k)];
        const double r = std::sqrt(dx_[k] * dx_[k] + dy_[k] * dy_[k] + dz_[k] * dz_[k]);
        distance_[k] = r;
        if (r > 0.0) {
          dx_[k] /= r;
          dy_[k] /= r;
          dz_[k] /= r;
        }
        store(k, r > 0.0 ? kernel.coupling(r, a[p.i], a[p.j]) : DipoleCoupling{});
      }
    }
  }

  /// One Jacobi sweep: next_i = alpha_i (base_i + sum_{j near i} T_ij m_j) [A m^2], with
  /// `base` [A/m] and the polarizabilities `alpha` [m^3], over the pairs of the sweeps.
  void sweep(std::span<const Vec3> base, std::span<const double> alpha, std::span<const Vec3> m,
             std::span<Vec3> next, int threads) const {
    const Index n = n_;
    if (!gather_) {
      for (Index i = 0; i < n; ++i) next[i] = base[i];
      for (std::size_t k = 0; k < sweep_pairs_; ++k) {
        const NearPairAtSolve& p = pairs_[k];
        const auto e = static_cast<Eigen::Index>(k);
        const DipoleCoupling c = coupling(e);
        const Vec3 n_ij = unit(e);
        next[p.i] += c.field(n_ij, m[p.j]);
        next[p.j] += c.field(n_ij, m[p.i]);
      }
      for (Index i = 0; i < n; ++i) next[i] = alpha[i] * next[i];
      return;
    }
    static_cast<void>(threads);
    MRFLUID_OMP(parallel for num_threads(threads) schedule(static))
    for (Index i = 0; i < n; ++i) {
      Vec3 field = base[i];
      for (std::size_t e = adjacency_offset_[i]; e < adjacency_offset_[i + 1]; ++e) {
        const Neighbour& nb = adjacency_[e];
        if (nb.pair >= sweep_pairs_) break;  // in pair order: the rest are beyond the sweeps
        field += coupling(nb.pair).field(unit(nb.pair), m[nb.other]);
      }
      next[i] = alpha[i] * field;
    }
  }

  /// Adds each pair's force change F_ij(m_i, m_j, r_ij) - F_ij at the solve to `force` [N] of
  /// i (and its negative to j's); returns the sum of the pairs' energy changes at the moments
  /// `held`, U_ij(held_i, held_j, r_ij) - U_ij at the solve [J] (summed in pair order).
  double add_force_changes(std::span<const Vec3> m, std::span<const Vec3> held, std::span<Vec3> force,
                           int threads) {
    const std::size_t pairs = pairs_.size();
    double energy_J = 0.0;
    if (!gather_) {
      for (std::size_t k = 0; k < pairs; ++k) {
        const NearPairAtSolve& p = pairs_[k];
        const auto e = static_cast<Eigen::Index>(k);
        if (!(distance_[e] > 0.0)) continue;
        const DipoleCoupling c = coupling(e);
        const Vec3 n_ij = unit(e);
        const Vec3 df = c.force_on_i(n_ij, distance_[e], m[p.i], m[p.j]) - p.force_on_i_N;
        force[p.i] += df;
        force[p.j] -= df;
        energy_J += c.energy(n_ij, held[p.i], held[p.j]) - p.energy_J;
      }
      return energy_J;
    }
    force_change_.resize(pairs);
    energy_change_.resize(pairs);
    static_cast<void>(threads);
    MRFLUID_OMP(parallel for num_threads(threads) schedule(static))
    for (std::size_t k = 0; k < pairs; ++k) {
      const NearPairAtSolve& p = pairs_[k];
      const auto e = static_cast<Eigen::Index>(k);
      if (!(distance_[e] > 0.0)) {
        force_change_[k].setZero();
        energy_change_[k] = 0.0;
        continue;
      }
      const DipoleCoupling c = coupling(e);
      const Vec3 n_ij = unit(e);
      force_change_[k] = c.force_on_i(n_ij, distance_[e], m[p.i], m[p.j]) - p.force_on_i_N;
      energy_change_[k] = c.energy(n_ij, held[p.i], held[p.j]) - p.energy_J;
    }
    const Index n = n_;
    MRFLUID_OMP(parallel for num_threads(threads) schedule(static))
    for (Index i = 0; i < n; ++i) {
      Vec3 df = Vec3::Zero();
      for (std::size_t e = adjacency_offset_[i]; e < adjacency_offset_[i + 1]; ++e) {
        const Neighbour& nb = adjacency_[e];
        if (nb.first) {
          df += force_change_[nb.pair];
        } else {
          df -= force_change_[nb.pair];
        }
      }
      force[i] += df;
    }
    for (const double e : energy_change_) energy_J += e;
    return energy_J;
  }

 private:
  [[nodiscard]] DipoleCoupling coupling(Eigen::Index k) const noexcept {
    return {iso_[k], axial_[k], iso_slope_[k], axial_slope_[k]};
  }
  [[nodiscard]] Vec3 unit(Eigen::Index k) const noexcept { return {dx_[k], dy_[k], dz_[k]}; }
  void store(Eigen::Index k, const DipoleCoupling& c) noexcept {
    iso_[k] = c.isotropic_per_m3;
    axial_[k] = c.axial_per_m3;
    iso_slope_[k] = c.isotropic_slope_per_m4;
    axial_slope_[k] = c.axial_slope_per_m4;
  }
  /// A particle's near pair: its index, the partner, and whether the particle is its i.
  struct Neighbour {
    std::uint32_t pair = 0;
    std::uint32_t other = 0;
    bool first = true;
  };

  /// Each particle's near pairs in pair order (CSR).
  void build_adjacency(Index n) {
    adjacency_offset_.assign(n + 1, 0);
    for (const NearPairAtSolve& p : pairs_) {
      ++adjacency_offset_[p.i + 1];
      ++adjacency_offset_[p.j + 1];
    }
    for (Index i = 0; i < n; ++i) adjacency_offset_[i + 1] += adjacency_offset_[i];
    adjacency_.resize(2 * pairs_.size());
    std::vector<std::size_t> fill(adjacency_offset_.begin(), adjacency_offset_.end() - 1);
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      const NearPairAtSolve& p = pairs_[k];
      adjacency_[fill[p.i]++] = Neighbour{static_cast<std::uint32_t>(k), p.j, true};
      adjacency_[fill[p.j]++] = Neighbour{static_cast<std::uint32_t>(k), p.i, false};
    }
  }

  std::size_t gather_min_particles_;
  Index n_ = 0;
  std::size_t sweep_pairs_ = 0;  ///< the first this many pairs enter the sweeps
  bool gather_ = false;
  std::vector<NearPairAtSolve> pairs_;
  std::vector<double> beyond_;  ///< per pair: the kernel is the point dipole from here on [m]
  // The kernels at the current step, one array per coefficient (structure of arrays):
  Eigen::ArrayXd dx_, dy_, dz_;  ///< the separation r_ij [m], then the unit vector n_ij
  Eigen::ArrayXd distance_;      ///< |r_ij| [m]; 0: coincident centres, skipped
  Eigen::ArrayXd inverse_;       ///< 1 / |r_ij| [1/m] (scratch)
  Eigen::ArrayXd iso_, axial_, iso_slope_, axial_slope_;  ///< A, B [1/m^3], A', B' [1/m^4]
  std::vector<std::size_t> adjacency_offset_;
  std::vector<Neighbour> adjacency_;
  std::vector<Vec3> force_change_;     ///< per pair, this step (gather only) [N]
  std::vector<double> energy_change_;  ///< per pair, this step (gather only) [J]
};

}  // namespace mrfluid::magnetic::detail
