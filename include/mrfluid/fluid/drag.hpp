#pragma once
/// \file drag.hpp
/// Translational drag on the velocity relative to the local fluid, integrated exactly by the
/// Simulation's kick (core/interaction.hpp LinearDrag): `Drag<Law, Flow>` composes a drag law
/// (stokes_drag.hpp, schiller_naumann.hpp) with a background flow (flow.hpp, couette_flow.hpp).
///
/// A drag law gives, for a sphere of radius a [m] moving at slip w = v - u(x, t) [m/s],
///   F_drag = -gamma(|w|) w,   gamma [kg/s],   and its log-slope  q = d ln gamma / d ln |w|.
/// Concept `DragLaw`: `law.coefficient(radius_m, slip_speed_m_s, fluid)` -> DragCoefficient.
///
/// Stiff drag (docs/fluid.md): the kick solves m_eff dv/dt = F + gamma_k (u_k - v) exactly over
/// each half step, so a relaxation time m/gamma far below dt is neither unstable nor inaccurate.
/// A linear law (Stokes) hands the kick gamma and u as they are. A nonlinear law is linearised
/// about the velocity v_e at which the forces are evaluated (the half-step velocity):
///   F_drag(v) ~ -gamma(|w_e|) w_e - gamma_t (v - v_e),   gamma_t = gamma (1 + q),
/// i.e. the kick relaxes at the tangent rate gamma_t towards u_t = v_e - (gamma / gamma_t) w_e.
/// Along the slip this is the exact Jacobian (a Newton step: in the stiff limit the velocity
/// converges quadratically to the terminal velocity); across it gamma_t overdamps by (1 + q),
/// which contracts by q / (1 + q) < 1/2 per step. The fixed point F = gamma(|w|) w is the drag
/// law itself, so terminal velocities are exact at any dt. (Feeding the secant gamma with the
/// fluid velocity instead converges only as (-q)^n in the stiff limit and not at all for
/// Re > 1000, where q = 1.) Consequence: for a nonlinear law LinearDrag::fluid_velocity_m_s is
/// the tangent target u_t, not the fluid velocity; `fluid_velocity()` gives u.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/fluid/flow.hpp"
#include "mrfluid/fluid/fluid_properties.hpp"

#include <concepts>
#include <type_traits>
#include <utility>

namespace mrfluid::fluid {

/// gamma(|w|) [kg/s] and q = d ln gamma / d ln |w| (0 for Stokes).
struct DragCoefficient {
  double drag_kg_s = 0.0;
  double log_slope = 0.0;
};

template <class L>
concept DragLaw = requires(const L& law, double radius_m, double speed_m_s, const FluidProperties& f) {
  { law.coefficient(radius_m, speed_m_s, f) } -> std::same_as<DragCoefficient>;
};

/// True for laws that declare `static constexpr bool is_linear = true` (gamma independent of |w|).
template <class L>
inline constexpr bool is_linear_law_v = [] {
  if constexpr (requires { L::is_linear; }) {
    return static_cast<bool>(L::is_linear);
  } else {
    return false;
  }
}();

template <DragLaw Law, BackgroundFlow Flow = StillFluid>
class Drag {
 public:
  /// A linear law without parameters of its own (Stokes) in a still fluid: gamma from the radius
  /// and the fluid, u = 0 (core/concepts.hpp).
  static constexpr bool depends_on_radius_only = is_still_v<Flow> && is_linear_law_v<Law> && std::is_empty_v<Law>;

  explicit Drag(const FluidProperties& fluid, Flow flow = Flow{}, Law law = Law{})
      : fluid_(fluid), flow_(std::move(flow)), law_(std::move(law)) {
    fluid_.validate();
  }

  [[nodiscard]] const FluidProperties& fluid() const noexcept { return fluid_; }
  [[nodiscard]] const Flow& flow() const noexcept { return flow_; }
  [[nodiscard]] const Law& law() const noexcept { return law_; }
  /// What the drag reads besides the radius, where it depends on the radius only.
  [[nodiscard]] const FluidProperties& coefficient_inputs() const noexcept { return fluid_; }

  /// The linear drag the kick integrates exactly (see the file comment).
  [[nodiscard]] LinearDrag linear_drag(const Particles& particles, Index i, const StepContext& ctx) const {
    const Vec3& x = particles.position()[i];
    const Vec3& v = particles.velocity()[i];
    const double radius = particles.radius()[i];
    if constexpr (is_still_v<Flow> && is_linear_law_v<Law>) {
      const DragCoefficient c = law_.coefficient(radius, 0.0, fluid_);
      return LinearDrag{c.drag_kg_s, 0.0, Vec3::Zero(), Vec3::Zero()};
    } else {
      const Vec3 u = fluid_velocity(x, ctx.time_s);
      if (!is_finite(u)) {
        ctx.flag("non-finite background flow velocity at a particle, u_x [m/s]", particles.id()[i], -1,
                 u[0], Severity::error);
        return LinearDrag{};
      }
      const Vec3 slip = v - u;
      const DragCoefficient c = law_.coefficient(radius, slip.norm(), fluid_);
      if constexpr (is_linear_law_v<Law>) {
        return LinearDrag{c.drag_kg_s, 0.0, u, Vec3::Zero()};
      } else {
        const double tangent = c.drag_kg_s * (1.0 + c.log_slope);
        return LinearDrag{tangent, 0.0, Vec3(v - (c.drag_kg_s / tangent) * slip), Vec3::Zero()};
      }
    }
  }

  /// u(x, t) [m/s] of the background flow.
  [[nodiscard]] Vec3 fluid_velocity(const Vec3& x_m, double t_s) const {
    if constexpr (is_still_v<Flow>) {
      return Vec3::Zero();
    } else {
      return flow_.velocity(x_m, t_s);
    }
  }

  /// The drag force -gamma(|w|) w [N] on particle i at time t (for diagnostics and tests).
  [[nodiscard]] Vec3 force(const Particles& particles, Index i, double t_s) const {
    const Vec3 slip = particles.velocity()[i] - fluid_velocity(particles.position()[i], t_s);
    return -law_.coefficient(particles.radius()[i], slip.norm(), fluid_).drag_kg_s * slip;
  }

 private:
  FluidProperties fluid_;
  Flow flow_;
  Law law_;
};

}  // namespace mrfluid::fluid
