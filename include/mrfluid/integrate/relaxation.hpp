#pragma once
/// \file relaxation.hpp
/// The exact drag kick of the Simulation (integrate/simulation.hpp): over a time h a velocity
/// obeying m dv/dt = F + gamma (u - v) with constant F, gamma and u changes by
///   v(h) - v(0) = phi(a) (h / m) (F + gamma (u - v(0))),   phi(a) = (1 - e^{-a}) / a,   a = gamma h / m,
/// which is the explicit kick for a -> 0 and the terminal velocity for a -> infinity; the same
/// for the spin with the rotational drag and the moment of inertia.

#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"

#include <cmath>
#include <cstddef>
#include <functional>
#include <span>
#include <utility>
#include <vector>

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

/// The kick of all particles, with the per-particle gains cached: they depend only on the drag
/// and added mass of the last evaluation and on h, so the two half kicks around an evaluation
/// share one computation (the divisions and phi are most of a kick's cost). `invalidate()` after
/// every evaluation and restart; the cache is derived state, not checkpointed.
class DragKick {
 public:
  void invalidate() noexcept { valid_ = false; }

  /// Advances velocities and spins over h [s] with the particles' forces and torques, the added
  /// mass (empty: none) in the inertia and, when WithDrag, the linear drag integrated exactly.
  /// Returns the drag's work [J]. Per particle, so split over the threads in static blocks
  /// (from `min_parallel_items` particles up); the work is summed per block, the blocks in order.
  template <bool WithDrag>
  double kick(Particles& particles, std::span<const LinearDrag> drag, std::span<const double> added_mass,
              double h, std::size_t min_parallel_items) {
    refresh<WithDrag>(particles, drag, added_mass, h);
    auto v = particles.velocity();
    auto w = particles.angular_velocity();
    const auto f = std::as_const(particles).force();
    const auto t = std::as_const(particles).torque();
    const int threads = parallel::threads_for(particles.size(), min_parallel_items);
    return parallel::for_blocks(particles.size(), threads, partial_, [&](Index begin, Index end, int) {
      double work = 0.0;
      for (Index i = begin; i < end; ++i) {
        const KickGain& g = gain_[i];
        if constexpr (WithDrag) {
          const LinearDrag& d = drag[i];
          const Vec3 v_old = v[i];
          v[i] += g.velocity_s_kg * (f[i] + d.translational_kg_s * (d.fluid_velocity_m_s - v[i]));
          const Vec3 v_mid = 0.5 * (v_old + v[i]);
          work += d.translational_kg_s * (d.fluid_velocity_m_s - v_mid).dot(v_mid) * h;
          const Vec3 w_old = w[i];
          w[i] += g.angular_velocity_s_kg_m2 * (t[i] + d.rotational_kg_m2_s * (d.fluid_angular_velocity_rad_s - w[i]));
          const Vec3 w_mid = 0.5 * (w_old + w[i]);
          work += d.rotational_kg_m2_s * (d.fluid_angular_velocity_rad_s - w_mid).dot(w_mid) * h;
        } else {
          v[i] += g.velocity_s_kg * f[i];
          w[i] += g.angular_velocity_s_kg_m2 * t[i];
        }
      }
      return work;
    });
  }

 private:
  /// Gains phi(a) h / m_eff with a = gamma h / m_eff, and the same for rotation.
  template <bool WithDrag>
  void refresh(const Particles& particles, std::span<const LinearDrag> drag, std::span<const double> added_mass,
               double h) {
    if (valid_ && !std::not_equal_to<>{}(h, h_s_)) return;  // exact: the same half step
    const auto m = particles.mass();
    const auto inertia = particles.inertia();
    const Index n = particles.size();
    gain_.resize(n);
    for (Index i = 0; i < n; ++i) {
      const double m_eff = added_mass.empty() ? m[i] : m[i] + added_mass[i];
      const double h_per_mass = h / m_eff;          // [s/kg]
      const double h_per_inertia = h / inertia[i];  // [s/(kg m^2)]
      double a_v = 0.0, a_w = 0.0;
      if constexpr (WithDrag) {
        a_v = drag[i].translational_kg_s * h_per_mass;
        a_w = drag[i].rotational_kg_m2_s * h_per_inertia;
      }
      gain_[i] = KickGain{relaxation_factor(a_v) * h_per_mass, relaxation_factor(a_w) * h_per_inertia};
    }
    h_s_ = h;
    valid_ = true;
  }

  std::vector<KickGain> gain_;
  std::vector<double> partial_;  ///< per-thread drag work (scratch)
  double h_s_ = 0.0;             ///< the half step gain_ was computed for [s]
  bool valid_ = false;
};

}  // namespace mrfluid::detail
