#pragma once
/// \file dipole.hpp
/// Point-dipole arithmetic, written once: the dipole field tensor, the field of a dipole, the
/// pair force and the pair energy, in the sign convention of docs/conventions.md
/// (r_ij = x_j - x_i, n_ij = r_ij / |r_ij|, results are for particle i).
///
/// Any isotropic (radial) dipole-dipole interaction has a coupling tensor of the form
///
///     T(d) = A(r) I + B(r) n n^T          [1/m^3],  r = |d|, n = d / r,
///
/// so that the field at x_i of the moment m_j is T(x_i - x_j) m_j (T is even in d, so
/// T(r_ij) = T(r_ji)). For point dipoles (PHYSICS.md; Jackson §5.6)
///
///     A = -1 / (4 pi r^3),   B = 3 / (4 pi r^3).
///
/// The pair energy at fixed moments is U_ij = -mu0 m_i . T m_j and the force on i is
/// F_i = -dU_ij/dx_i = mu0 (m_i . grad) H_j(x_i):
///
///     F_i = -mu0 [ A' (m_i.m_j) n + B' (m_i.n)(m_j.n) n + (B / r)((m_j.n) m_i + (m_i.n) m_j
///                  - 2 (m_i.n)(m_j.n) n) ],   n = n_ij,  A' = dA/dr, B' = dB/dr,
///
/// which for point dipoles is PHYSICS.md's
/// F_i = -3 mu0 / (4 pi r^4) [ (m_i.n) m_j + (m_j.n) m_i + (m_i.m_j) n - 5 (m_i.n)(m_j.n) n ].
/// The bracket is odd in n, so F_j = -F_i (momentum is conserved). A kernel policy (PointDipole
/// here; a regularised overlap kernel in Magnetics II) only supplies A, B, A', B'.
///
/// | expression (k: const K&)                     | type           | meaning                   |
/// |----------------------------------------------|----------------|---------------------------|
/// | `k.coupling(distance_m, radius_i_m, radius_j_m)` | DipoleCoupling | A, B, A', B' at r     |

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/types.hpp"

#include <cmath>
#include <concepts>

namespace mrfluid::magnetic {

/// The radial coefficients of a coupling tensor T = A I + B n n^T and their r-derivatives.
struct DipoleCoupling {
  double isotropic_per_m3 = 0.0;        ///< A [1/m^3]
  double axial_per_m3 = 0.0;            ///< B [1/m^3]
  double isotropic_slope_per_m4 = 0.0;  ///< dA/dr [1/m^4]
  double axial_slope_per_m4 = 0.0;      ///< dB/dr [1/m^4]

  /// T m [A/m] for the unit vector n between the two centres (either orientation).
  [[nodiscard]] Vec3 field(const Vec3& n, const Vec3& m) const noexcept {
    return isotropic_per_m3 * m + (axial_per_m3 * n.dot(m)) * n;
  }
  /// The 3x3 tensor T [1/m^3].
  [[nodiscard]] Mat3 tensor(const Vec3& n) const noexcept {
    return isotropic_per_m3 * Mat3::Identity() + axial_per_m3 * (n * n.transpose());
  }
  /// Force on i [N] from j at distance r [m] along n = n_ij, at fixed moments.
  [[nodiscard, gnu::always_inline]] Vec3 force_on_i(const Vec3& n, double distance_m, const Vec3& m_i,
                                const Vec3& m_j) const noexcept {
    const double mi_n = m_i.dot(n);
    const double mj_n = m_j.dot(n);
    const double b_over_r = axial_per_m3 / distance_m;
    const Vec3 bracket = (isotropic_slope_per_m4 * m_i.dot(m_j) + axial_slope_per_m4 * mi_n * mj_n -
                          2.0 * b_over_r * mi_n * mj_n) *
                             n +
                         b_over_r * (mj_n * m_i + mi_n * m_j);
    return -constants::mu0 * bracket;
  }
  /// The first-order change of T m [A/m] when the separation d = r n (either orientation, with
  /// delta along it) changes by `delta_m` [m]: sum_bc (dT_ab / dd_c) m_b delta_c,
  ///     A' (n . delta) m + (B / r) [(n . m) delta + (m . delta) n] + (B' - 2 B / r) (n . m) (n . delta) n
  /// (T = A I + B n n^T, dn/dd = (I - n n^T) / r), for any kernel.
  [[nodiscard]] Vec3 field_change(const Vec3& n, double distance_m, const Vec3& m, const Vec3& delta_m) const noexcept {
    const double m_n = m.dot(n);
    const double delta_n = delta_m.dot(n);
    const double b_over_r = axial_per_m3 / distance_m;
    return (isotropic_slope_per_m4 * delta_n) * m + b_over_r * (m_n * delta_m + m.dot(delta_m) * n) +
           ((axial_slope_per_m4 - 2.0 * b_over_r) * m_n * delta_n) * n;
  }
  /// Pair energy -mu0 m_i . T m_j [J].
  [[nodiscard]] double energy(const Vec3& n, const Vec3& m_i, const Vec3& m_j) const noexcept {
    return -constants::mu0 *
           (isotropic_per_m3 * m_i.dot(m_j) + axial_per_m3 * m_i.dot(n) * m_j.dot(n));
  }
};

template <class K>
concept DipoleKernel = requires(const K& k, double r, double a_i, double a_j) {
  { k.coupling(r, a_i, a_j) } -> std::same_as<DipoleCoupling>;
};

/// The point-dipole interaction: exact for non-overlapping uniformly magnetized spheres (the
/// field outside a uniformly magnetized sphere is that of a point dipole), singular as r -> 0.
struct PointDipole {
  [[nodiscard]] DipoleCoupling coupling(double distance_m, double /*radius_i_m*/,
                                        double /*radius_j_m*/) const noexcept {
    constexpr double inv_4pi = 1.0 / (4.0 * constants::pi);
    const double inv_r = 1.0 / distance_m;
    const double c3 = inv_r * inv_r * inv_r * inv_4pi;
    const double c4 = c3 * inv_r;
    return DipoleCoupling{-c3, 3.0 * c3, 3.0 * c4, -9.0 * c4};
  }
  /// The point dipole at every distance (near_block.hpp).
  [[nodiscard]] static constexpr double point_dipole_beyond_m(double /*radius_i_m*/, double /*radius_j_m*/) noexcept {
    return 0.0;
  }
};

static_assert(DipoleKernel<PointDipole>);

/// T(r) = (3 r r^T - r^2 I) / (4 pi r^5) [1/m^3], r != 0.
[[nodiscard]] inline Mat3 dipole_field_tensor(const Vec3& r) noexcept {
  const double distance = r.norm();
  return PointDipole{}.coupling(distance, 0.0, 0.0).tensor(r / distance);
}

/// Field [A/m] at a point displaced by r [m] from a point dipole of moment m [A m^2].
[[nodiscard]] inline Vec3 dipole_field(const Vec3& r, const Vec3& moment_A_m2) noexcept {
  const double distance = r.norm();
  return PointDipole{}.coupling(distance, 0.0, 0.0).field(r / distance, moment_A_m2);
}

/// Force [N] on point dipole i from point dipole j, r_ij = x_j - x_i [m].
[[nodiscard]] inline Vec3 dipole_pair_force(const Vec3& r_ij, const Vec3& m_i,
                                            const Vec3& m_j) noexcept {
  const double distance = r_ij.norm();
  return PointDipole{}.coupling(distance, 0.0, 0.0).force_on_i(r_ij / distance, distance, m_i, m_j);
}

/// Interaction energy [J] of two point dipoles at fixed moments, -mu0 m_i . T(r_ij) m_j.
[[nodiscard]] inline double dipole_pair_energy(const Vec3& r_ij, const Vec3& m_i,
                                               const Vec3& m_j) noexcept {
  const double distance = r_ij.norm();
  return PointDipole{}.coupling(distance, 0.0, 0.0).energy(r_ij / distance, m_i, m_j);
}

}  // namespace mrfluid::magnetic
