#pragma once
// The xz stress of the paper scenes, split by contribution (analysis/stress.hpp conventions):
//
//   sigma_xz = contact + magnetic + drag + kinetic + mu gamma_dot
//
// contact   pair virial of the particle-particle contact forces (the snapshot's pair records);
// magnetic  body form -(1/V) sum_i F_i,x (z_i - z_mid) of the magnetic forces of each particle
//           as applied: the held ones of the last solve (the solver's own law: regularised
//           kernel, every lateral periodic image and the magnets' field gradient) plus the
//           near-field update's correction. Lateral images share the pair's z separation, so for
//           the z columns this equals the image-by-image pair virial exactly (test_stress.cpp);
// drag      body form of the fluid force gamma (u - v) on each particle;
// kinetic   -(1/V) sum m v'_x v'_z relative to the Couette profile;
// fluid     the oil's own mu gamma_dot.
// The wall forces are left out: they are the boundary. The virial theorem then says that in a
// steady state the time average of the particle part (all but the fluid) equals
// (1/2 - a/H) (tau_lower - tau_upper) for wall contacts at centre height a, with tau the
// particles' x force on each wall over its area (docs/paper_reproduction.md, "Stress").

#include <mrfluid/analysis/stress.hpp>
#include <mrfluid/core/types.hpp>
#include <mrfluid/integrate/observer.hpp>

#include <span>
#include <vector>

namespace paper {

struct StressXz {
  double contact_Pa = 0.0;
  double magnetic_Pa = 0.0;
  double drag_Pa = 0.0;
  double kinetic_Pa = 0.0;
  double fluid_Pa = 0.0;
  [[nodiscard]] double total_Pa() const noexcept {
    return contact_Pa + magnetic_Pa + drag_Pa + kinetic_Pa + fluid_Pa;
  }
};

/// sigma_xz of snapshot `s` of `sim` [Pa]; `flow` gives u(x, t) [m/s], viscosity [Pa s] and
/// shear rate [1/s] the fluid's own part; `magnetic_correction_N`, if not empty, what a fast
/// policy added to the held magnetic forces at the last step (magnetic::NearFieldUpdate) [N].
template <class Sim, class Flow>
[[nodiscard]] StressXz stress_xz(const Sim& sim, const mrfluid::Snapshot& s, const Flow& flow,
                                 double viscosity_Pa_s, double shear_rate_1_s,
                                 std::span<const mrfluid::Vec3> magnetic_correction_N = {}) {
  namespace an = mrfluid::analysis;
  using mrfluid::Index;
  using mrfluid::Vec3;
  const double volume = s.domain.volume();
  const Vec3 mid_plane(0.0, 0.0, 0.5 * (s.domain.lo().z() + s.domain.hi().z()));
  const auto v = s.particles.velocity();
  std::vector<Vec3> drag(s.particles.size());
  for (Index i = 0; i < s.particles.size(); ++i) {
    const mrfluid::LinearDrag d = sim.linear_drag(i);
    drag[i] = d.translational_kg_s * (d.fluid_velocity_m_s - v[i]);
  }
  StressXz out;
  out.contact_Pa = an::pair_virial_stress_Pa(s.particles, s.domain, s.pairs, volume)(0, 2);
  std::vector<Vec3> magnetic(sim.slow_field_force_N().size());
  for (Index i = 0; i < magnetic.size(); ++i) magnetic[i] = sim.applied_slow_force_N(i);
  if (magnetic_correction_N.size() == magnetic.size()) {
    for (Index i = 0; i < magnetic.size(); ++i) magnetic[i] += magnetic_correction_N[i];
  }
  if (magnetic.size() == s.particles.size()) {
    out.magnetic_Pa = an::body_force_virial_stress_Pa(s.particles, magnetic, mid_plane, volume)(0, 2);
  }
  out.drag_Pa = an::body_force_virial_stress_Pa(s.particles, drag, mid_plane, volume)(0, 2);
  out.kinetic_Pa = an::kinetic_stress_Pa(s.particles, volume, [&](const Vec3& x) {
                     return Vec3(flow.velocity(x, s.time_s));
                   })(0, 2);
  out.fluid_Pa = viscosity_Pa_s * shear_rate_1_s;
  return out;
}

}  // namespace paper
