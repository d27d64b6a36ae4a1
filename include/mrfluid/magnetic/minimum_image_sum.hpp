#pragma once
/// \file minimum_image_sum.hpp
/// Minimum image with a cutoff: every pair interacts once, through the minimum-image separation
/// d_ij = domain.minimum_image(x_j - x_i) on the periodic axes, if |d_ij| < r_c. No other images,
/// no self images (G_ii = 0). A DipoleSum (dipole_sum.hpp); O(N^2) per apply.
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
#include <limits>
#include <span>
#include <utility>

namespace mrfluid::magnetic {

template <DipoleKernel Kernel = VolumeAveragedDipole>
class MinimumImageSum {
 public:
  using kernel_type = Kernel;
  struct Parameters {
    double cutoff_m = 0.0;  ///< r_c [m] >= 0; 0: half the smallest period
  };

  MinimumImageSum() = default;
  explicit MinimumImageSum(const Parameters& parameters, Kernel kernel = Kernel{})
      : parameters_(parameters), kernel_(std::move(kernel)) {
    require_in_range("MinimumImageSum::Parameters::cutoff_m", parameters.cutoff_m, 0.0, 1e300);
  }
  [[nodiscard]] const Kernel& kernel() const noexcept { return kernel_; }

  void prepare(const Particles& /*particles*/, const Domain& domain,
               const StepContext& /*ctx*/) noexcept {
    double cutoff = parameters_.cutoff_m;
    if (cutoff == 0.0) {
      cutoff = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) {
        if (domain.periodic(k)) cutoff = std::min(cutoff, 0.5 * domain.length()[k]);
      }
    }
    cutoff_sq_ = cutoff * cutoff;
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
      for (Index j = i + 1; j < n; ++j) {
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0 || r_sq >= cutoff_sq_) continue;
        const double r = std::sqrt(r_sq);
        const Vec3 unit = d / r;
        const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
        field_i += c.field(unit, moment_A_m2[j]);
        field_A_m[j] += c.field(unit, moment_A_m2[i]);
      }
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
      for (Index j = i + 1; j < n; ++j) {
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0 || r_sq >= cutoff_sq_) continue;
        const double r = std::sqrt(r_sq);
        const Mat3 t = kernel_.coupling(r, a[i], a[j]).tensor(d / r);
        const auto bi = static_cast<Eigen::Index>(3 * i);
        const auto bj = static_cast<Eigen::Index>(3 * j);
        g.template block<3, 3>(bi, bj) = t;
        g.template block<3, 3>(bj, bi) = t;
      }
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
      for (Index j = i + 1; j < n; ++j) {
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0) {
          if (moment_A_m2[i].squaredNorm() > 0.0 || moment_A_m2[j].squaredNorm() > 0.0) {
            ctx.flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j], 0.0,
                     Severity::error);
          }
          continue;
        }
        if (r_sq >= cutoff_sq_) continue;
        const double r = std::sqrt(r_sq);
        const Vec3 unit = d / r;
        const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
        const Vec3 f = c.force_on_i(unit, r, moment_A_m2[i], moment_A_m2[j]);
        force_i += f;
        force_N[j] -= f;
        energy_J += c.energy(unit, moment_A_m2[i], moment_A_m2[j]);
      }
      force_N[i] += force_i;
    }
    return energy_J;
  }

 private:
  Parameters parameters_{};
  [[no_unique_address]] Kernel kernel_{};
  double cutoff_sq_ = std::numeric_limits<double>::infinity();
};

static_assert(DipoleSum<MinimumImageSum<PointDipole>>);

}  // namespace mrfluid::magnetic
