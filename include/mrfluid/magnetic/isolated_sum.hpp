#pragma once
/// \file isolated_sum.hpp
/// No images: every pair of particles interacts once, through the plain separation
/// x_j - x_i of their stored (wrapped) positions, whatever the domain's periodicity. The
/// reference long-range treatment (an isolated cell or droplet); O(N^2) per apply.
///
/// field_i = sum_{j != i} T(x_i - x_j) m_j,   F_i = sum_{j != i} F_ij (dipole.hpp),
/// U = -(mu0 / 2) sum_{i != j} m_i . T m_j.
/// In a periodic domain a particle crossing a face jumps to the other side of the cell, and its
/// interactions jump with it: use a periodic treatment (Magnetics II) there.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"

#include <Eigen/Core>

#include <cmath>
#include <span>
#include <utility>

namespace mrfluid::magnetic {

template <DipoleKernel Kernel = PointDipole>
class IsolatedSum {
 public:
  using kernel_type = Kernel;

  IsolatedSum() = default;
  explicit IsolatedSum(Kernel kernel) : kernel_(std::move(kernel)) {}
  [[nodiscard]] const Kernel& kernel() const noexcept { return kernel_; }

  void prepare(const Particles& /*particles*/, const Domain& /*domain*/,
               const StepContext& /*ctx*/) noexcept {}

  void apply(const Particles& particles, const Domain& /*domain*/,
             std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m) const noexcept {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    for (Index i = 0; i < n; ++i) field_A_m[i].setZero();
    for (Index i = 0; i < n; ++i) {
      Vec3 field_i = Vec3::Zero();
      for (Index j = i + 1; j < n; ++j) {
        const Vec3 d = x[j] - x[i];
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0) continue;  // coincident centres: flagged by add_forces
        const double r = std::sqrt(r_sq);
        const Vec3 unit = d / r;
        const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
        field_i += c.field(unit, moment_A_m2[j]);
        field_A_m[j] += c.field(unit, moment_A_m2[i]);
      }
      field_A_m[i] += field_i;
    }
  }

  void assemble(const Particles& particles, const Domain& /*domain*/, Eigen::MatrixXd& g) const {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const auto size = static_cast<Eigen::Index>(3 * n);
    g.setZero(size, size);
    for (Index i = 0; i < n; ++i) {
      for (Index j = i + 1; j < n; ++j) {
        const Vec3 d = x[j] - x[i];
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0) continue;
        const double r = std::sqrt(r_sq);
        const Mat3 t = kernel_.coupling(r, a[i], a[j]).tensor(d / r);
        const auto bi = static_cast<Eigen::Index>(3 * i);
        const auto bj = static_cast<Eigen::Index>(3 * j);
        g.template block<3, 3>(bi, bj) = t;
        g.template block<3, 3>(bj, bi) = t;
      }
    }
  }

  double add_forces(const Particles& particles, const Domain& /*domain*/,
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
        const Vec3 d = x[j] - x[i];
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0) {
          if (moment_A_m2[i].squaredNorm() > 0.0 || moment_A_m2[j].squaredNorm() > 0.0) {
            ctx.flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j], 0.0,
                     Severity::error);
          }
          continue;
        }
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

  /// field[i] += the first-order change of field_i [A/m] when the particles move by
  /// `displacement_m` [m]: sum_j (dT / dd)(x_j - x_i) . (dx_j - dx_i) m_j (dipole.hpp,
  /// DipoleCoupling::field_change; the optional DipoleSum member, dipole_sum.hpp).
  void add_motion_field(const Particles& particles, const Domain& /*domain*/, std::span<const Vec3> displacement_m,
                        std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m) const noexcept {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    for (Index i = 0; i < n; ++i) {
      Vec3 field_i = Vec3::Zero();
      for (Index j = i + 1; j < n; ++j) {
        const Vec3 d = x[j] - x[i];
        const double r_sq = d.squaredNorm();
        if (r_sq == 0.0) continue;
        const double r = std::sqrt(r_sq);
        const Vec3 unit = d / r;
        const Vec3 delta = displacement_m[j] - displacement_m[i];
        const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
        field_i += c.field_change(unit, r, moment_A_m2[j], delta);
        field_A_m[j] += c.field_change(unit, r, moment_A_m2[i], delta);
      }
      field_A_m[i] += field_i;
    }
  }

 private:
  [[no_unique_address]] Kernel kernel_{};
};

static_assert(DipoleSum<IsolatedSum<PointDipole>>);

}  // namespace mrfluid::magnetic
