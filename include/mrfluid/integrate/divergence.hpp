#pragma once
/// \file divergence.hpp
/// The Simulation's per-step checks that a run has not diverged: every position finite and
/// inside the bounded extent after a drift, every force, torque and velocity finite after an
/// evaluation. A failure throws a SimulationError that names the step, the particle (its id) and
/// the cause; a run never goes on with NaN. The forces' check screens first (`all_finite`,
/// vectorized) and searches particle by particle only when that fails; the positions are
/// screened by the drift itself, in its own loop (Simulation::drift), which calls
/// check_positions only when the screen fails (a separate screening pass measured slower).

#include "mrfluid/core/diagnostics.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"

#include <cstdint>
#include <limits>

namespace mrfluid::detail {

/// The first coordinate [m] of x outside [lo, hi] on a bounded axis (0 when there is none).
[[nodiscard]] inline double outside_coordinate(const Domain& domain, const Vec3& x) noexcept {
  for (int k = 0; k < 3; ++k) {
    if (!domain.periodic(k) && !(x[k] >= domain.lo()[k] && x[k] <= domain.hi()[k])) return x[k];
  }
  return 0.0;
}

/// After a drift to time time_s [s] in step `step`: throws for the first particle whose centre is
/// not finite or has left the bounded extent (tunnelled through a wall).
inline void check_positions(const Particles& particles, const Domain& domain, std::uint64_t step,
                            double time_s) {
  const auto x = particles.position();
  for (Index i = 0; i < particles.size(); ++i) {
    if (!is_finite(x[i])) {
      throw SimulationError(step, describe(Flag{"non-finite position of a particle (diverging run), x [m]",
                                                particles.id()[i], -1, x[i].norm(), Severity::error},
                                           step, time_s));
    }
    if (!domain.inside_bounded_extent(x[i])) {
      throw SimulationError(step, describe(Flag{"particle centre left the bounded extent of the domain "
                                                "(tunnelled through a wall); its coordinate [m]",
                                                particles.id()[i], -1, outside_coordinate(domain, x[i]),
                                                Severity::error},
                                           step, time_s));
    }
  }
}

/// After an evaluation: throws for the first particle with a non-finite force, torque or
/// velocity.
inline void check_finite_state(const Particles& particles, const StepContext& ctx) {
  const auto f = particles.force();
  const auto t = particles.torque();
  const auto v = particles.velocity();
  if (all_finite(f) && all_finite(t) && all_finite(v)) return;
  for (Index i = 0; i < particles.size(); ++i) {
    const char* cause = nullptr;
    if (!is_finite(f[i])) cause = "non-finite force on a particle (diverging run), |F| [N]";
    else if (!is_finite(t[i])) cause = "non-finite torque on a particle (diverging run), |T| [N m]";
    else if (!is_finite(v[i])) cause = "non-finite velocity of a particle (diverging run), |v| [m/s]";
    if (cause != nullptr) {
      throw SimulationError(ctx.step, describe(Flag{cause, particles.id()[i], -1,
                                                    std::numeric_limits<double>::quiet_NaN(), Severity::error},
                                               ctx.step, ctx.time_s));
    }
  }
}

}  // namespace mrfluid::detail
