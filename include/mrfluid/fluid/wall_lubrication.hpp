#pragma once
/// \file wall_lubrication.hpp
/// Squeeze-film force between a sphere of radius a and a plane wall at gap h, the lubrication
/// limit of Brenner's exact solution (Chem. Eng. Sci. 16, 242, 1961; Cox & Brenner 1967), i.e.
/// lubrication.hpp with a* = a (a wall is a sphere of infinite radius):
///   F_z = -6 pi mu a^2 (dh/dt) / h  towards the fluid,   dh/dt the rate of change of the gap
/// Units: mu [Pa s], a, h [m], force [N]. The walls are the domain's z bounds (where the contact
/// walls are), both at rest along z (a wall that slides in x, y does not change h).
/// Parameters (required): minimum_gap_m, maximum_gap_m, with the cut-offs of Lubrication (the
/// jump at h_max is a / h_max of the Stokes drag unless vanish_at_maximum_gap is set).
/// Explicit, stable for dt < 2 m h_min / (6 pi mu a^2) (max_time_step reports it). With Stokes
/// drag 6 pi mu a the combined resistance is the Brenner lubrication asymptote
/// 6 pi mu a (1 + a / h), so a sphere pushed by F approaches at dh/dt = -F / (6 pi mu a (1 + a / h)).
/// Needs a bounded z axis: a periodic z stops the run with an error flag.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/fluid/fluid_properties.hpp"
#include "mrfluid/fluid/lubrication.hpp"

namespace mrfluid::fluid {

class WallLubrication {
 public:
  using Parameters = LubricationGaps;

  WallLubrication(const FluidProperties& fluid, const Parameters& p) : fluid_(fluid), p_(p) {
    fluid_.validate();
    p_.validate("WallLubrication::minimum_gap_m", "WallLubrication::maximum_gap_m");
  }

  [[nodiscard]] const Parameters& parameters() const noexcept { return p_; }
  [[nodiscard]] double max_time_step(const Particles& particles) const noexcept {
    return p_.stable_time_step_s(particles, fluid_.viscosity_Pa_s);
  }

  /// 6 pi mu a^2 / h [kg/s] at gap h (h_min below h_min, 0 above h_max; see LubricationGaps).
  [[nodiscard]] double resistance_kg_s(double radius_m, double gap_m) const noexcept {
    return p_.resistance_kg_s(fluid_.viscosity_Pa_s, radius_m, gap_m);
  }

  [[nodiscard]] BodyResult body_force(const Particles& particles, Index i, const StepContext& ctx) const noexcept {
    BodyResult r;
    if (ctx.domain == nullptr || ctx.domain->periodic(axis::z)) {
      ctx.flag("WallLubrication needs a bounded z axis (walls at the z bounds); periodic z", particles.id()[i],
               -1, 1.0, Severity::error);
      return r;
    }
    const double z = particles.position()[i][axis::z];
    const double a = particles.radius()[i];
    const double v_z = particles.velocity()[i][axis::z];
    // dh/dt = v_z at the lower wall and -v_z at the upper one; both resist v_z.
    const double gamma = resistance_kg_s(a, z - a - ctx.domain->lo()[axis::z]) +
                         resistance_kg_s(a, ctx.domain->hi()[axis::z] - z - a);
    r.force_N = Vec3(0.0, 0.0, -gamma * v_z);
    r.dissipated_energy_J = gamma * v_z * v_z * ctx.dt_s;
    return r;
  }

 private:
  FluidProperties fluid_;
  Parameters p_;
};

static_assert(BodyForce<WallLubrication> && LimitsTimeStep<WallLubrication>);

}  // namespace mrfluid::fluid
