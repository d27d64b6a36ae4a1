#pragma once
/// \file rotational_drag.hpp
/// Viscous torque on a sphere of radius a [m] spinning at omega [rad/s] in a flow whose local
/// angular velocity is Omega = (1/2) curl u (Stokes flow; Kirby, Micro- and Nanoscale Fluid
/// Mechanics, 2010; Happel & Brenner, Low Reynolds Number Hydrodynamics, 1965):
///   T = -8 pi mu a^3 (omega - Omega),   gamma_rot = 8 pi mu a^3 [kg m^2/s]
/// Integrated exactly by the kick (LinearDrag::rotational_kg_m2_s), so the spin relaxation time
/// tau_rot = I / (8 pi mu a^3) = 0.3 m / (6 pi mu a) for a solid sphere (I = 2/5 m a^2) may be
/// far below dt: 1.3e-8 s for a 1 um iron sphere in the paper's oil, against dt = 1e-7 s.
/// A sphere has no rotational added mass in potential flow, so the inertia stays I.
/// In simple shear (CouetteFlow) Omega = (0, U / (2 h), 0): a free sphere spins at half the shear
/// rate about y.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/fluid/flow.hpp"
#include "mrfluid/fluid/fluid_properties.hpp"

#include <utility>

namespace mrfluid::fluid {

template <BackgroundFlow Flow = StillFluid>
class RotationalDrag {
 public:
  /// In a still fluid: gamma_rot from the radius, Omega = 0 (core/concepts.hpp).
  static constexpr bool depends_on_radius_only = is_still_v<Flow>;

  explicit RotationalDrag(const FluidProperties& fluid, Flow flow = Flow{})
      : fluid_(fluid), flow_(std::move(flow)) {
    fluid_.validate();
  }

  [[nodiscard]] const FluidProperties& fluid() const noexcept { return fluid_; }
  [[nodiscard]] const Flow& flow() const noexcept { return flow_; }
  /// What the drag reads besides the radius, where it depends on the radius only.
  [[nodiscard]] const FluidProperties& coefficient_inputs() const noexcept { return fluid_; }

  [[nodiscard]] LinearDrag linear_drag(const Particles& particles, Index i, const StepContext& ctx) const {
    const double gamma_rot = fluid_.stokes_rotational_drag_kg_m2_s(particles.radius()[i]);
    if constexpr (is_still_v<Flow>) {
      return LinearDrag{0.0, gamma_rot, Vec3::Zero(), Vec3::Zero()};
    } else {
      const Vec3 omega = half_vorticity(flow_.velocity_gradient(particles.position()[i], ctx.time_s));
      if (!is_finite(omega)) {
        ctx.flag("non-finite background flow vorticity at a particle, Omega_y [rad/s]", particles.id()[i],
                 -1, omega[1], Severity::error);
        return LinearDrag{};
      }
      return LinearDrag{0.0, gamma_rot, Vec3::Zero(), omega};
    }
  }

 private:
  FluidProperties fluid_;
  Flow flow_;
};

static_assert(ProvidesLinearDrag<RotationalDrag<>>);

}  // namespace mrfluid::fluid
