#pragma once
/// \file lubrication.hpp
/// Squeeze-film (normal lubrication) force between two nearly touching spheres, the leading term
/// of the exact two-sphere solution as the gap h -> 0 (Reynolds lubrication theory; Brenner,
/// Chem. Eng. Sci. 16, 242, 1961; Jeffrey, Mathematika 29, 58, 1982; Kim & Karrila,
/// Microhydrodynamics, 1991, §9.3):
///   F_i = 6 pi mu a*^2 (dh/dt) / h  n_ij,   a* = R_i R_j / (R_i + R_j),   dh/dt = (v_j - v_i) . n_ij
/// (equal spheres: (3/2) pi mu a^2 / h; it resists approach and separation alike). Units: mu
/// [Pa s], radii, gaps [m], velocities [m/s], force [N]. Only the normal 1/h term: the tangential
/// and rotational lubrication terms (~ ln(1/h)) and the O(1) far-field terms are left out.
///
/// Parameters (required): minimum_gap_m h_min > 0, maximum_gap_m h_max > h_min [m]; optional
/// vanish_at_maximum_gap (below).
///   h > h_max: no force (interaction_gap = h_max: the neighbour list reaches that far);
///   h_min <= h <= h_max: the law above;
///   h < h_min, overlap included: h is held at h_min, a finite resistance (surface roughness, the
///   breakdown of continuum lubrication; the contact law takes over).
/// At h_max the resistance jumps to 0 from a*^2 / (a h_max) of the Stokes drag 6 pi mu a (1/4 for
/// equal spheres at h_max = a); the force is dissipative, so the jump costs no energy. With
/// vanish_at_maximum_gap = true the resistance is 6 pi mu a*^2 (1/h - 1/h_max) instead, continuous
/// at h_max and still the same 1/h asymptote (the next terms of the exact solution are O(ln h)).
///
/// Explicit (it couples pairs, so the exact drag update does not apply): stable for
/// dt < 2 m* / gamma with gamma = 6 pi mu a*^2 / h_min. max_time_step reports the bound
/// 2 h_min / (6 pi mu max_i(R_i^2 / m_i)), which holds for every pair (a*^2 / m* <= max R^2/m).
/// For 10 um iron spheres in the paper's oil at dt = 1e-7 s and safety 0.25 that needs
/// h_min >= 0.05 a. The energy it dissipates, gamma (dh/dt)^2 dt per step, goes to the ledger.
/// The wall version is WallLubrication (wall_lubrication.hpp).

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/fluid/fluid_properties.hpp"

#include <algorithm>
#include <limits>

namespace mrfluid::fluid {

/// Shared by Lubrication and WallLubrication: validated gap range [m].
struct LubricationGaps {
  double minimum_gap_m = 0.0;  ///< h_min [m], > 0
  double maximum_gap_m = 0.0;  ///< h_max [m], > h_min
  bool vanish_at_maximum_gap = false;  ///< true: 1/h - 1/h_max, continuous at h_max

  void validate(const char* who_min, const char* who_max) const {
    require_positive(who_min, minimum_gap_m);
    require_finite(who_max, maximum_gap_m);
    if (!(maximum_gap_m > minimum_gap_m)) {
      throw InvalidArgument(who_max, mrfluid::detail::format_value(maximum_gap_m),
                            "a gap > minimum_gap_m = " + mrfluid::detail::format_value(minimum_gap_m) + " m");
    }
  }
  /// The resistance 6 pi mu r^2 (1/h [- 1/h_max]) [kg/s] for radius r (a* or a) at gap h [m].
  [[nodiscard]] double resistance_kg_s(double viscosity_Pa_s, double r, double gap_m) const noexcept {
    if (gap_m > maximum_gap_m) return 0.0;
    const double h = std::max(gap_m, minimum_gap_m);
    const double inverse_gap = vanish_at_maximum_gap ? 1.0 / h - 1.0 / maximum_gap_m : 1.0 / h;
    return 6.0 * constants::pi * viscosity_Pa_s * r * r * inverse_gap;
  }
  /// 2 h_min / (6 pi mu max_i R_i^2 / m_i) [s]: the explicit stability bound.
  [[nodiscard]] double stable_time_step_s(const Particles& particles, double viscosity_Pa_s) const noexcept {
    double worst = 0.0;  // max R^2 / m [m^2/kg]
    for (Index i = 0; i < particles.size(); ++i) {
      const double r = particles.radius()[i];
      worst = std::max(worst, r * r / particles.mass()[i]);
    }
    if (worst == 0.0) return std::numeric_limits<double>::infinity();
    return 2.0 * minimum_gap_m / (6.0 * constants::pi * viscosity_Pa_s * worst);
  }
};

class Lubrication {
 public:
  using Parameters = LubricationGaps;

  Lubrication(const FluidProperties& fluid, const Parameters& p) : fluid_(fluid), p_(p) {
    fluid_.validate();
    p_.validate("Lubrication::minimum_gap_m", "Lubrication::maximum_gap_m");
  }

  [[nodiscard]] const Parameters& parameters() const noexcept { return p_; }
  [[nodiscard]] double interaction_gap(const Particles&) const noexcept { return p_.maximum_gap_m; }
  [[nodiscard]] double max_time_step(const Particles& particles) const noexcept {
    return p_.stable_time_step_s(particles, fluid_.viscosity_Pa_s);
  }

  /// The resistance 6 pi mu a*^2 / h [kg/s] at gap h (h_min below h_min, 0 above h_max).
  [[nodiscard]] double resistance_kg_s(double reduced_radius_m, double gap_m) const noexcept {
    return p_.resistance_kg_s(fluid_.viscosity_Pa_s, reduced_radius_m, gap_m);
  }

  [[nodiscard]] PairResult pair_force(const PairKinematics& k, const StepContext& ctx) const noexcept {
    const double gamma = resistance_kg_s(k.effective_radius_m, -k.overlap_m);
    const double closing_rate = (k.velocity_j_m_s - k.velocity_i_m_s).dot(k.normal);  // dh/dt
    PairResult r;
    r.force_i_N = gamma * closing_rate * k.normal;
    r.dissipated_energy_J = gamma * closing_rate * closing_rate * ctx.dt_s;
    return r;
  }

 private:
  FluidProperties fluid_;
  Parameters p_;
};

static_assert(PairForce<Lubrication> && LimitsTimeStep<Lubrication>);

}  // namespace mrfluid::fluid
