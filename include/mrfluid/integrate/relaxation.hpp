#pragma once
/// \file relaxation.hpp
/// The factor of the exact drag kick (integrate/simulation.hpp): over a time h a velocity obeying
/// m dv/dt = F + gamma (u - v) with constant F, gamma and u changes by
///   v(h) - v(0) = phi(a) (h / m) (F + gamma (u - v(0))),   phi(a) = (1 - e^{-a}) / a,   a = gamma h / m,
/// which is the explicit kick for a -> 0 and the terminal velocity for a -> infinity.

#include <cmath>

namespace mrfluid::detail {

/// phi(a) = (1 - e^{-a}) / a for a >= 0 (dimensionless). Below a = 1/4, the range of the paper
/// scene's drag (a ~ 0.01 translational, 0.04 rotational per half step), the Taylor series
/// sum_n c_n x^n with x = -a, c_n = 1 / (n + 1)!, through n = 12: its truncation error
/// a^13 / 14! is below 2e-19, under the rounding of the expm1 form, and it costs a dozen
/// multiply-adds instead of a library call. They are grouped in Estrin's scheme (pairs, then
/// pairs of pairs in x^2, x^4, x^8) so that the dependency chain is four deep instead of twelve.
/// Above 1/4, -expm1(-a) / a (no cancellation at any a).
[[nodiscard]] inline double relaxation_factor(double a) noexcept {
  if (a < 0.25) {
    const double x = -a;
    const double x2 = x * x;
    const double x4 = x2 * x2;
    const double x8 = x4 * x4;
    const double p01 = 1.0 + x * 0.5;
    const double p23 = 1.0 / 6.0 + x * (1.0 / 24.0);
    const double p45 = 1.0 / 120.0 + x * (1.0 / 720.0);
    const double p67 = 1.0 / 5040.0 + x * (1.0 / 40320.0);
    const double p89 = 1.0 / 362880.0 + x * (1.0 / 3628800.0);
    const double p1011 = 1.0 / 39916800.0 + x * (1.0 / 479001600.0);
    const double p12 = 1.0 / 6227020800.0;
    const double q0 = p01 + x2 * p23;
    const double q1 = p45 + x2 * p67;
    const double q2 = p89 + x2 * p1011;
    return (q0 + x4 * q1) + x8 * (q2 + x4 * p12);
  }
  return -std::expm1(-a) / a;
}

/// A particle's kick over a half step h: v += velocity_s_kg (F + gamma (u - v)), the same for
/// rotation with angular_velocity_s_kg_m2.
struct KickGain {
  double velocity_s_kg = 0.0;           ///< phi(gamma h / m_eff) h / m_eff [s/kg]
  double angular_velocity_s_kg_m2 = 0.0;  ///< phi(gamma_rot h / I) h / I [s/(kg m^2)]
};

}  // namespace mrfluid::detail
