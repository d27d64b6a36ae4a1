#pragma once
/// \file volume_averaged_dipole.hpp
/// The overlap-regularised dipole interaction (Magnetics II, part 1a): the interaction of two
/// uniformly magnetized spheres averaged over their volumes. A DipoleKernel (dipole.hpp).
///
/// The field of sphere j (radius a_j, moment m_j, uniformly magnetized) is H_j = grad grad
/// Phi_j(x - x_j) m_j, with Phi_j the potential of a uniform ball of unit charge:
/// Phi_j(r) = 1/(4 pi r) for r >= a_j and (3 a_j^2 - r^2)/(8 pi a_j^3) inside (where
/// H_j = -M_j / 3, the sphere's demagnetizing field). Averaged over ball i,
///
///     T_ij(d) = (1/V_i) int_{B_i} grad grad Phi_j = grad grad W(d),
///     W(d)    = (1/(V_i V_j)) int int 1/(4 pi |x - y|) dx dy   (two uniform unit-charge balls),
///
/// so A = W'/d, B = W'' - W'/d, A' = B/d, B' = W''' - A'. For d >= a_i + a_j the ball i lies
/// where the field of j is harmonic, and the mean-value property makes T exactly the point-
/// dipole tensor. For |a_i - a_j| < d < a_i + a_j (derived by integrating shells, checked
/// symbolically):
///
///     4 pi W = k6 d^5 + k4 d^3 + k3 d^2 + k2 d + k1 + k0 / d,   with 1/(a^3 b^3) times
///     k6 = -1/160, k4 = 3 (a^2 + b^2)/32, k3 = -(a^3 + b^3)/4, k2 = 9 (a^2 - b^2)^2 / 32,
///     k1 = -3 (a + b)^3 (a^2 - 3ab + b^2)/20, k0 = (a - b)^4 (a^2 + 4ab + b^2)/32,
///
/// (equal radii: 4 pi a W = 6/5 - x^2/2 + 3 x^3/16 - x^5/160, x = d/a), and for one ball inside
/// the other (d <= |a - b|, R the larger radius) 4 pi W = (3 R^2 - d^2 - 3 rho^2/5)/(2 R^3):
/// A = -1/(4 pi R^3), B = 0. W is C^3 at both boundaries, so A, B, A', B' are continuous.
///
/// Why it keeps the mutual system positive definite for every configuration: with the self
/// terms T_ii = -I/(3 V_i), sum_ij m_i . T_ij m_j = -int |H|^2 dV <= 0 (H the field of the
/// superposed uniform magnetizations), so diag(1/alpha) - T = diag((1 - beta_i)/(3 V_i beta_i))
/// + a positive semi-definite matrix: in the scaled form I - S G S every eigenvalue is
/// >= 1 - beta_max, however collapsed the cluster. The same holds for the linearised saturating
/// law (dH/dm >= 1/(3V)). The energy it implies is the magnetostatic energy of overlapping
/// uniformly magnetized spheres, so forces stay conservative through overlap.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/magnetic/dipole.hpp"

#include <algorithm>
#include <cmath>

namespace mrfluid::magnetic {

struct VolumeAveragedDipole {
  [[nodiscard]] DipoleCoupling coupling(double distance_m, double radius_i_m,
                                        double radius_j_m) const noexcept {
    const double d = distance_m;
    const double a = radius_i_m, b = radius_j_m;
    if (d >= a + b) return PointDipole{}.coupling(d, a, b);
    const double inv_4pi = 1.0 / (4.0 * constants::pi);
    if (d <= std::abs(a - b)) {
      const double big = std::max(a, b);
      return DipoleCoupling{-inv_4pi / (big * big * big), 0.0, 0.0, 0.0};
    }
    const double a3b3 = a * a * a * b * b * b;
    const double k6 = -1.0 / (160.0 * a3b3);
    const double k4 = 3.0 * (a * a + b * b) / (32.0 * a3b3);
    const double k3 = -(a * a * a + b * b * b) / (4.0 * a3b3);
    const double k2 = 9.0 * (a * a - b * b) * (a * a - b * b) / (32.0 * a3b3);
    const double diff = a - b;
    const double k0 = diff * diff * diff * diff * (a * a + 4.0 * a * b + b * b) / (32.0 * a3b3);
    const double d2 = d * d;
    const double inv_d = 1.0 / d;
    const double inv_d3 = inv_d * inv_d * inv_d;
    // W'/d, W'' - W'/d and their d-derivatives, each times 4 pi (see the file comment).
    const double iso = 5.0 * k6 * d2 * d + 3.0 * k4 * d + 2.0 * k3 + k2 * inv_d - k0 * inv_d3;
    const double axial = 15.0 * k6 * d2 * d + 3.0 * k4 * d - k2 * inv_d + 3.0 * k0 * inv_d3;
    const double iso_slope = axial * inv_d;
    const double axial_slope =
        45.0 * k6 * d2 + 3.0 * k4 + k2 * inv_d * inv_d - 9.0 * k0 * inv_d3 * inv_d;
    return DipoleCoupling{inv_4pi * iso, inv_4pi * axial, inv_4pi * iso_slope,
                          inv_4pi * axial_slope};
  }
  /// The point dipole once the spheres no longer overlap, d >= a_i + a_j (near_block.hpp).
  [[nodiscard]] static constexpr double point_dipole_beyond_m(double radius_i_m, double radius_j_m) noexcept {
    return radius_i_m + radius_j_m;
  }
};

static_assert(DipoleKernel<VolumeAveragedDipole>);

}  // namespace mrfluid::magnetic
