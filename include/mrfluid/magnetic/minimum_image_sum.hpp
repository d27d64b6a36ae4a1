#pragma once
/// \file minimum_image_sum.hpp
/// Minimum image with a cutoff: every pair interacts once, through the minimum-image separation
/// d_ij = domain.minimum_image(x_j - x_i) on the periodic axes, if |d_ij| < r_c. No other images,
/// no self images (G_ii = 0). A DipoleSum (dipole_sum.hpp); O(N^2) per prepare, O(N n_c) per pass.
///
///     field_i = sum_{j != i, |d_ij| < r_c} T_kernel(d_ij) m_j,   F_i = sum_j F_ij,
///     U = -(mu0 / 2) sum_{i != j, |d_ij| < r_c} m_i . T m_j.
///
/// Cheap and continuous across the cell faces (unlike IsolatedSum), but it misses the images
/// beyond r_c and the slab's demagnetization: the error of the 2D sum is of order 1/r_c
/// (PHYSICS.md); measured against SlabEwaldSum in docs/long_range_report.md. The pair forces
/// jump where a pair crosses r_c (a truncated, not a shifted, interaction).
///
/// Parameter: cutoff_m r_c [m] > 0, or 0 (default) for half the smallest period of the domain's
/// periodic axes (every pair without periodic axes).
///
/// Candidates: with a finite r_c, `prepare` lists for each i the j > i within 1.05 r_c (a
/// branchless scan of all pairs on a copy of the positions, several times faster than the
/// minimum image's branches; the margin keeps the list exact while no particle has moved 2.5% of
/// r_c since `prepare`), and the three passes visit only those, in the same order and with the
/// same exact test as the full scan, so the results are the same bit for bit. Every pair is
/// visited (no list) when Parameters::candidate_list is false, when r_c is infinite, when a
/// position lies outside the box on a periodic axis (the branchless image assumes wrapped
/// positions), when the list would pass 4 Mi pairs, or when the particle count differs from the
/// prepared one.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

template <DipoleKernel Kernel = VolumeAveragedDipole>
class MinimumImageSum {
 public:
  using kernel_type = Kernel;
  struct Parameters {
    double cutoff_m = 0.0;  ///< r_c [m] >= 0; 0: half the smallest period
    /// List the candidates at `prepare` (the header's "Candidates"); false: every pass scans
    /// every pair. The results are the same bit for bit either way.
    bool candidate_list = true;
  };

  MinimumImageSum() = default;
  explicit MinimumImageSum(const Parameters& parameters, Kernel kernel = Kernel{})
      : parameters_(parameters), kernel_(std::move(kernel)) {
    require_in_range("MinimumImageSum::Parameters::cutoff_m", parameters.cutoff_m, 0.0, 1e300);
  }
  [[nodiscard]] const Kernel& kernel() const noexcept { return kernel_; }

  void prepare(const Particles& particles, const Domain& domain, const StepContext& /*ctx*/) {
    double cutoff = parameters_.cutoff_m;
    if (cutoff == 0.0) {
      cutoff = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) {
        if (domain.periodic(k)) cutoff = std::min(cutoff, 0.5 * domain.length()[k]);
      }
    }
    cutoff_sq_ = cutoff * cutoff;
    list_candidates(particles, domain);
  }
  /// r_c^2 [m^2] in use (after `prepare`).
  [[nodiscard]] double cutoff_sq_m2() const noexcept { return cutoff_sq_; }

  void apply(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
             std::span<Vec3> field_A_m) const noexcept {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    for (Index i = 0; i < n; ++i) field_A_m[i].setZero();
    for (Index i = 0; i < n; ++i) {
      Vec3 field_i = Vec3::Zero();
      for_each_partner(i, n, [&](Index j) {
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0 || r_sq >= cutoff_sq_) return;
        const double r = std::sqrt(r_sq);
        const Vec3 unit = d / r;
        const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
        field_i += c.field(unit, moment_A_m2[j]);
        field_A_m[j] += c.field(unit, moment_A_m2[i]);
      });
      field_A_m[i] += field_i;
    }
  }

  void assemble(const Particles& particles, const Domain& domain, Eigen::MatrixXd& g) const {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const auto size = static_cast<Eigen::Index>(3 * n);
    g.setZero(size, size);
    for (Index i = 0; i < n; ++i) {
      for_each_partner(i, n, [&](Index j) {
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0 || r_sq >= cutoff_sq_) return;
        const double r = std::sqrt(r_sq);
        const Mat3 t = kernel_.coupling(r, a[i], a[j]).tensor(d / r);
        const auto bi = static_cast<Eigen::Index>(3 * i);
        const auto bj = static_cast<Eigen::Index>(3 * j);
        g.template block<3, 3>(bi, bj) = t;
        g.template block<3, 3>(bj, bi) = t;
      });
    }
  }

  double add_forces(const Particles& particles, const Domain& domain,
                    std::span<const Vec3> moment_A_m2, std::span<Vec3> force_N,
                    const StepContext& ctx) const noexcept {
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto id = particles.id();
    const Index n = particles.size();
    double energy_J = 0.0;
    for (Index i = 0; i < n; ++i) {
      Vec3 force_i = Vec3::Zero();
      for_each_partner(i, n, [&](Index j) {
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0) {
          if (moment_A_m2[i].squaredNorm() > 0.0 || moment_A_m2[j].squaredNorm() > 0.0) {
            ctx.flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j], 0.0,
                     Severity::error);
          }
          return;
        }
        if (r_sq >= cutoff_sq_) return;
        const double r = std::sqrt(r_sq);
        const Vec3 unit = d / r;
        const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
        const Vec3 f = c.force_on_i(unit, r, moment_A_m2[i], moment_A_m2[j]);
        force_i += f;
        force_N[j] -= f;
        energy_J += c.energy(unit, moment_A_m2[i], moment_A_m2[j]);
      });
      force_N[i] += force_i;
    }
    return energy_J;
  }

  /// True when the passes visit the prepared candidate list (the header's "Candidates").
  [[nodiscard]] bool uses_candidate_list() const noexcept { return listed_; }
  /// The listed candidate pairs (0 without a list).
  [[nodiscard]] std::size_t candidate_count() const noexcept {
    return listed_ ? partners_.size() : 0;
  }

 private:
  static constexpr double kListMargin = 1.05;                           ///< the list's reach / r_c
  static constexpr std::size_t kMaxListedPairs = std::size_t{1} << 22;  ///< 4 Mi pairs, 32 MiB

  /// visit(j) for each j > i that may lie within r_c: i's listed candidates, or every j > i.
  template <class Visit>
  void for_each_partner(Index i, Index n, Visit&& visit) const {
    if (listed_ && first_.size() == n + 1) {
      for (std::size_t k = first_[i]; k < first_[i + 1]; ++k) visit(partners_[k]);
    } else {
      for (Index j = i + 1; j < n; ++j) visit(j);
    }
  }

  /// The candidate list (CSR: partners_[first_[i] .. first_[i + 1]) are i's), found by a
  /// branchless scan: positions in [lo, hi] on a periodic axis differ by less than a period L, so
  /// the minimum image's magnitude is min(|dx|, L - |dx|) (L = infinity on the other axes). Per
  /// particle, the squared distances to all later ones first (a loop that vectorizes), then the
  /// compaction of those within reach (no branch to mispredict).
  void list_candidates(const Particles& particles, const Domain& domain) {
    listed_ = false;
    if (!parameters_.candidate_list || !std::isfinite(cutoff_sq_)) return;
    const auto x = particles.position();
    const Index n = particles.size();
    double period[3];
    for (int k = 0; k < 3; ++k) {
      const bool periodic = domain.periodic(k);
      period[k] = periodic ? domain.length()[k] : std::numeric_limits<double>::infinity();
      if (!periodic) continue;
      for (Index i = 0; i < n; ++i) {
        if (!(x[i][k] >= domain.lo()[k] && x[i][k] <= domain.hi()[k])) return;  // NaN too
      }
    }
    for (int k = 0; k < 3; ++k) {
      coordinate_[k].resize(n);
      for (Index i = 0; i < n; ++i) coordinate_[k][i] = x[i][k];
    }
    const double reach_sq = kListMargin * kListMargin * cutoff_sq_;
    distance_sq_.resize(n);
    first_.assign(n + 1, 0);
    partners_.clear();
    const double* cx = coordinate_[0].data();
    const double* cy = coordinate_[1].data();
    const double* cz = coordinate_[2].data();
    double* r_sq = distance_sq_.data();
    row_.resize(n);
    Index* row = row_.data();
    for (Index i = 0; i < n; ++i) {
      first_[i] = partners_.size();
      const double xi = cx[i], yi = cy[i], zi = cz[i];
      for (Index j = i + 1; j < n; ++j) {
        double ax = std::abs(cx[j] - xi), ay = std::abs(cy[j] - yi), az = std::abs(cz[j] - zi);
        const double bx = period[0] - ax, by = period[1] - ay, bz = period[2] - az;
        ax = bx < ax ? bx : ax;
        ay = by < ay ? by : ay;
        az = bz < az ? bz : az;
        r_sq[j] = ax * ax + ay * ay + az * az;
      }
      std::size_t count = 0;
      for (Index j = i + 1; j < n; ++j) {
        row[count] = j;
        count += r_sq[j] < reach_sq ? 1 : 0;
      }
      partners_.insert(partners_.end(), row, row + count);
      if (partners_.size() > kMaxListedPairs) return;
    }
    first_[n] = partners_.size();
    listed_ = true;
  }

  Parameters parameters_{};
  [[no_unique_address]] Kernel kernel_{};
  double cutoff_sq_ = std::numeric_limits<double>::infinity();
  bool listed_ = false;
  std::vector<std::size_t> first_;     ///< CSR offsets, n + 1
  std::vector<Index> partners_;        ///< the candidates j > i of each i in turn
  std::vector<double> distance_sq_;    ///< scratch: one particle's squared distances [m^2]
  std::vector<Index> row_;             ///< scratch: one particle's candidates
  std::vector<double> coordinate_[3];  ///< scratch: the positions by axis [m]
};

static_assert(DipoleSum<MinimumImageSum<PointDipole>>);

}  // namespace mrfluid::magnetic
