#pragma once
/// \file history_kernel.hpp
/// A sum of decaying exponentials that approximates the Basset kernel K(tau) = tau^(-1/2) for
/// tau >= T (the end of the history force's exact window), so that the old part of the history
/// integral is carried by M relaxation modes updated in O(1) per step (the idea of van Hinsberg,
/// ten Thije Boonkkamp & Clercx, J. Comput. Phys. 230, 1465, 2011; this construction differs).
///
/// In units of T (tau' = tau / T >= 1), from the integral representation
///   tau'^(-1/2) = pi^(-1/2) int_R exp(x/2 - e^x tau') dx
/// by the trapezoidal rule on M nodes x_k = ln 30 - k h, k = 0..M-1:
///   tau'^(-1/2) ~ sum_k alpha_k exp(-sigma_k tau'),  sigma_k = e^(x_k),  alpha_k = h e^(x_k/2) / sqrt(pi)
/// with the weight of the slowest node divided by (1 - e^(-h/2)), which adds the truncated nodes
/// below it in the limit sigma tau' -> 0 (so the error grows like (sigma_min tau')^(3/2), not
/// (sigma_min tau')^(1/2), beyond the slowest mode). The trapezoidal rule converges like
/// exp(-pi^2 / h) (the integrand is analytic in a strip of half-width pi/2); h balances that
/// against the truncation at the horizon H (the largest tau' to represent):
///   (3/2) (M - 1) h^2 - (3/2) ln(30 H) h - pi^2 = 0.
/// All weights are positive, so the approximated kernel stays completely monotone (positive,
/// decreasing, convex) and the history force stays dissipative and stable.
/// Measured max relative error on [1, H] (docs/fluid.md): M = 24: 3.9e-5 (H = 1e4), 1.0e-4
/// (H = 1e5), 2.1e-4 (H = 1e6); M = 32: 2.8e-6, 7.3e-6, 1.8e-5; beyond H it grows smoothly.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace mrfluid::fluid {

/// tau'^(-1/2) ~ sum_k weight[k] exp(-rate[k] tau') for 1 <= tau' <= horizon (dimensionless).
template <std::size_t Terms>
struct ExponentialKernel {
  std::array<double, Terms> weight{};
  std::array<double, Terms> rate{};
  double log_step = 0.0;  ///< h

  [[nodiscard]] double operator()(double tau) const noexcept {
    double k = 0.0;
    for (std::size_t i = 0; i < Terms; ++i) k += weight[i] * std::exp(-rate[i] * tau);
    return k;
  }
};

/// The construction above for a horizon H = tau_max / T >= 10.
template <std::size_t Terms>
[[nodiscard]] ExponentialKernel<Terms> inverse_sqrt_kernel(double horizon) {
  static_assert(Terms >= 2, "mrfluid: the exponential history tail needs at least 2 terms");
  require_in_range("inverse_sqrt_kernel horizon (tail_horizon_windows)", horizon, 10.0, 1e15);
  const double fastest_rate = 30.0;  // exp(-30) = 1e-13 at tau' = 1: faster modes are negligible
  const double a = 1.5 * static_cast<double>(Terms - 1);
  const double b = -1.5 * std::log(fastest_rate * horizon);
  const double c = -constants::pi * constants::pi;
  ExponentialKernel<Terms> k;
  k.log_step = (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
  const double inv_sqrt_pi = 0.56418958354775628695;
  for (std::size_t i = 0; i < Terms; ++i) {
    const double x = std::log(fastest_rate) - static_cast<double>(i) * k.log_step;
    k.rate[i] = std::exp(x);
    k.weight[i] = k.log_step * std::exp(0.5 * x) * inv_sqrt_pi;
  }
  k.weight[Terms - 1] /= -std::expm1(-0.5 * k.log_step);
  return k;
}

}  // namespace mrfluid::fluid
