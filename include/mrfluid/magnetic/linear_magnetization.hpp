#pragma once
/// \file linear_magnetization.hpp
/// Linear magnetization of a permeable sphere, with its self-demagnetization.
///
/// A sphere of relative permeability mu_r in a uniform local field H_loc magnetizes uniformly:
///
///     M = 3 beta H_loc,   beta = (mu_r - 1) / (mu_r + 2)   (Clausius-Mossotti factor)
///     m = alpha H_loc,    alpha = 4 pi a^3 beta  [m^3]
///
/// which is the magnetic-moment-method element of the paper (Tsujimoto et al. 2025, Eq. 10) with
/// the sphere's own demagnetizing field -M/3 included: chi (H_loc - M/3) = M gives M = 3 beta H.
/// Using chi = mu_r - 1 on H_loc alone (a literal reading of Eq. 10) gives m = (4/3) pi a^3 chi H,
/// (mu_r - 1) / (3 beta) = 1000.7 times too large at mu_r = 3000, and makes the mutual solve
/// diverge (docs/magnetics.md). Source: Jackson, Classical Electrodynamics, §5.11; PHYSICS.md.
///
/// Energy: mu0 int_0^m H_loc . dm' = mu0 |m|^2 / (2 alpha).

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/magnetization.hpp"

namespace mrfluid::magnetic {

/// beta = (mu_r - 1) / (mu_r + 2), in [0, 1) for mu_r >= 1.
[[nodiscard]] constexpr double clausius_mossotti_factor(double relative_permeability) noexcept {
  return (relative_permeability - 1.0) / (relative_permeability + 2.0);
}

/// alpha = 4 pi a^3 beta [m^3]: the moment per unit local field of a linear sphere.
[[nodiscard]] constexpr double sphere_polarizability_m3(double radius_m,
                                                        double relative_permeability) noexcept {
  return 4.0 * constants::pi * radius_m * radius_m * radius_m *
         clausius_mossotti_factor(relative_permeability);
}

/// m = alpha H_loc (no parameters: each particle's mu_r and radius come from Particles).
struct LinearMagnetization {
  static constexpr bool is_linear = true;

  [[nodiscard]] static constexpr double polarizability_m3(double radius_m, double mu_r) noexcept {
    return sphere_polarizability_m3(radius_m, mu_r);
  }
  [[nodiscard]] Vec3 moment(double radius_m, double mu_r,
                            const Vec3& local_field_A_m) const noexcept {
    return polarizability_m3(radius_m, mu_r) * local_field_A_m;
  }
  [[nodiscard]] MomentResponse response(double radius_m, double mu_r,
                                        const Vec3& local_field_A_m) const noexcept {
    const double alpha = polarizability_m3(radius_m, mu_r);
    const double h = local_field_A_m.norm();
    MomentResponse r;
    r.moment_A_m2 = alpha * local_field_A_m;
    if (h > 0.0) r.direction = local_field_A_m / h;
    r.parallel_m3 = alpha;
    r.perpendicular_m3 = alpha;
    return r;
  }
  [[nodiscard]] double magnetization_energy_J(double radius_m, double mu_r,
                                              const Vec3& moment_A_m2) const noexcept {
    const double alpha = polarizability_m3(radius_m, mu_r);
    return alpha > 0.0 ? constants::mu0 * moment_A_m2.squaredNorm() / (2.0 * alpha) : 0.0;
  }
};

static_assert(LinearMagnetizationLaw<LinearMagnetization>);

}  // namespace mrfluid::magnetic
