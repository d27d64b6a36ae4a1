#pragma once
/// \file added_mass.hpp
/// Added mass and the undisturbed-flow force of the Maxey-Riley equation (Maxey & Riley, Phys.
/// Fluids 26, 883, 1983, with the added-mass term in the Du/Dt form of Auton, Hunt & Prud'homme,
/// J. Fluid Mech. 197, 241, 1988), for a sphere of radius a [m] in fluid of density rho_f:
///   m_p dv/dt = F + m_f Du/Dt + (1/2) m_f (Du/Dt - dv/dt) + ...,   m_f = rho_f (4/3) pi a^3
/// i.e.
///   (m_p + m_f / 2) dv/dt = F + (3/2) m_f Du/Dt + ...
/// The (1/2) m_f dv/dt goes to the inertia (`added_mass` hook: m_f / 2), which the kick adds to
/// m_p; the (3/2) m_f Du/Dt (1 from the pressure gradient of the undisturbed flow, 1/2 from the
/// added mass) is a body force, present only when the flow is not still. In steady Couette flow
/// Du/Dt = 0 and this is the paper's Eq. (6) second term, -(2/3) pi rho_f a^3 dv/dt.
///
/// Why through the inertia: the explicit form F_am = -(m_f/2) a_prev with the previous step's
/// acceleration gives the recursion a_n = F / m_p - (m_f / (2 m_p)) a_(n-1), whose amplification
/// -m_f / (2 m_p) exceeds 1 in magnitude when rho_p < rho_f / 2: it diverges for light particles
/// (bubbles, hollow spheres; rho_p = rho_f / 100 gives a factor -50 per step). Through the
/// inertia it is implicit and exact for any density ratio. (Iron in oil: m_f / (2 m_p) = 0.053.)
///
/// Energy: the kick conserves (1/2)(m_p + m_f/2) v^2 + ..., the Simulation books the added-mass
/// part in EnergyLedger::kinetic_added_mass_J; the work of (3/2) m_f Du/Dt, done by whatever
/// drives the prescribed flow, is booked as boundary work.
/// Gravity and buoyancy are not included (the paper neglects gravity); a user's body force adds
/// (m_p - m_f) g.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/fluid/flow.hpp"
#include "mrfluid/fluid/fluid_properties.hpp"

#include <utility>

namespace mrfluid::fluid {

template <BackgroundFlow Flow = StillFluid>
class AddedMass {
 public:
  static constexpr double added_mass_coefficient = 0.5;  ///< C_A of a sphere
  /// m_f / 2 from the radius in any flow (core/concepts.hpp); the flow's acceleration is a body force.
  static constexpr bool depends_on_radius_only = true;

  explicit AddedMass(const FluidProperties& fluid, Flow flow = Flow{}) : fluid_(fluid), flow_(std::move(flow)) {
    fluid_.validate();
  }

  [[nodiscard]] const FluidProperties& fluid() const noexcept { return fluid_; }
  [[nodiscard]] const Flow& flow() const noexcept { return flow_; }
  /// What the added mass reads besides the radius.
  [[nodiscard]] const FluidProperties& coefficient_inputs() const noexcept { return fluid_; }

  /// m_f / 2 [kg].
  [[nodiscard]] double added_mass(const Particles& particles, Index i) const noexcept {
    return added_mass_coefficient * fluid_.displaced_mass_kg(particles.radius()[i]);
  }

  /// (3/2) m_f Du/Dt [N]; compiled only for flows that are not still.
  [[nodiscard]] BodyResult body_force(const Particles& particles, Index i, const StepContext& ctx) const
    requires(!is_still_v<Flow>)
  {
    const Vec3 acceleration = flow_.material_derivative(particles.position()[i], ctx.time_s);
    BodyResult r;
    r.force_N = (1.0 + added_mass_coefficient) * fluid_.displaced_mass_kg(particles.radius()[i]) * acceleration;
    r.boundary_work_J = r.force_N.dot(particles.velocity()[i]) * ctx.dt_s;
    return r;
  }

 private:
  FluidProperties fluid_;
  Flow flow_;
};

static_assert(ProvidesAddedMass<AddedMass<>> && !BodyForce<AddedMass<>>);

}  // namespace mrfluid::fluid
