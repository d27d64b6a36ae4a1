#pragma once
/// \file linear_spring_dashpot.hpp
/// Sphere-sphere DEM contact: the linear spring-dashpot law with Coulomb friction of Tsujimoto et
/// al. 2025, Eqs. (1)-(5) (the equations, units and choices: spring_dashpot_law.hpp and
/// docs/contact.md). A pair policy with a per-pair tangential history.
///
///   contact::LinearSpringDashpot contact{{.normal_stiffness_N_m = 3.0,        // Table 1
///                                         .normal_damping_N_s_m = 1e-6,
///                                         .tangential_stiffness_N_m = 3.0,
///                                         .tangential_damping_N_s_m = 1e-6,
///                                         .friction_coefficient = 0.5}};
///
/// Conventions (docs/conventions.md): n = n_ij points from i to j, overlap delta = R_i + R_j -
/// |r_ij|; the result is the force on i (j receives its negative) and the torques on both.
/// Effective mass m* = m_i m_j / (m_i + m_j) and radius R* = R_i R_j / (R_i + R_j) enter through
/// PairKinematics and the stability limit; the linear law itself needs neither.

#include "mrfluid/contact/spring_dashpot_law.hpp"
#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"

#include <algorithm>
#include <limits>

namespace mrfluid::contact {

class LinearSpringDashpot {
 public:
  using Parameters = SpringDashpotParameters;
  using pair_state_type = ContactHistory;

  /// A separating pair is evaluated once more, within this surface gap (a fraction of the
  /// largest radius), so that the law forgets its history and books its last half step itself.
  static constexpr double release_gap_fraction = 0.05;

  explicit LinearSpringDashpot(const Parameters& parameters) : parameters_(parameters) {
    parameters_.validate("LinearSpringDashpot::Parameters");
  }

  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }

  /// The surface gap [m] the neighbour list must cover: contact plus the release margin.
  [[nodiscard]] double interaction_gap(const Particles& particles) const noexcept {
    return release_gap_fraction * particles.max_radius();
  }

  /// The pair pass skips a pair that neither overlaps nor remembers a contact (SkipsIdlePairs):
  /// pair_force below returns nothing for it, and a history that is not touching is the default
  /// one (evaluate_contact forgets the whole history at a release).
  [[nodiscard]] bool acts_on(const PairKinematics& k) const noexcept { return k.overlap_m > 0.0; }
  [[nodiscard]] static bool remembers(const pair_state_type& history) noexcept { return history.touching; }

  /// Force on i, torques on i and j, spring energy and this step's dissipation for one pair.
  /// Always inlined into the pair loop: returned through memory, its result stalled the loop's
  /// reads of it (11% of a sheared contact step).
  [[nodiscard, gnu::always_inline]] PairResult pair_force(const PairKinematics& k, pair_state_type& history,
                                                          const StepContext& ctx) const noexcept {
    if (!(k.overlap_m > 0.0) && !history.touching) return {};
    const ContactInput input{k.normal,
                             k.overlap_m,
                             k.velocity_i_m_s - k.velocity_j_m_s,
                             k.angular_velocity_i_rad_s,
                             k.angular_velocity_j_rad_s,
                             k.radius_i_m,
                             k.radius_j_m};
    const ContactOutcome o = evaluate_contact(parameters_, input, history, ctx.dt_s);
    if (k.overlap_m >= std::min(k.radius_i_m, k.radius_j_m)) {
      ctx.flag(
          "contact overlap reached the smaller radius (time step too large, stiffness too "
          "low or forces too strong); overlap [m]",
          k.id_i, k.id_j, k.overlap_m, Severity::error);
    } else if (history.touching && ctx.dt_s > 0.0 &&
               k.overlap_m + history.contact_velocity_m_s.dot(k.normal) * ctx.dt_s <
                   -release_gap_fraction * std::max(k.radius_i_m, k.radius_j_m)) {
      ctx.flag(
          "contact separating faster than the release margin per step: its last half step "
          "is missing from the energy ledger; overlap [m]",
          k.id_i, k.id_j, k.overlap_m, Severity::warning);
    }
    return PairResult{o.force_i_N, o.torque_i_Nm, o.torque_j_Nm, o.stored_energy_J,
                      o.dissipated_energy_J};
  }

  /// The explicit stability limit [s] over the lightest pairs present: the normal mode
  /// sqrt(k_n / m*) and the tangential-rotational mode sqrt(k_s / m_t), 1/m_t = 1/m_i + 1/m_j +
  /// R_i^2/I_i + R_j^2/I_j (2 m*/7 for equal solid spheres), each with its dashpot
  /// (spring_dashpot_time_step_s). Infinity with fewer than two particles.
  [[nodiscard]] double max_time_step(const Particles& particles) const noexcept {
    const auto m = particles.mass();
    const auto r = particles.radius();
    const auto inertia = particles.inertia();
    if (particles.size() < 2) return std::numeric_limits<double>::infinity();
    // The two lightest masses give the smallest m*; the two largest 1/m + R^2/I the smallest m_t.
    double light_1 = std::numeric_limits<double>::infinity(), light_2 = light_1;
    double mobile_1 = 0.0, mobile_2 = 0.0;
    for (Index i = 0; i < particles.size(); ++i) {
      if (m[i] < light_1) {
        light_2 = light_1;
        light_1 = m[i];
      } else if (m[i] < light_2) {
        light_2 = m[i];
      }
      const double mobility = 1.0 / m[i] + r[i] * r[i] / inertia[i];
      if (mobility > mobile_1) {
        mobile_2 = mobile_1;
        mobile_1 = mobility;
      } else if (mobility > mobile_2) {
        mobile_2 = mobility;
      }
    }
    const double normal_mass = light_1 * light_2 / (light_1 + light_2);
    const double tangential_mass = 1.0 / (mobile_1 + mobile_2);
    return std::min(spring_dashpot_time_step_s(parameters_.normal_stiffness_N_m,
                                               parameters_.normal_damping_N_s_m, normal_mass,
                                               parameters_.timing),
                    spring_dashpot_time_step_s(parameters_.tangential_stiffness_N_m,
                                               parameters_.tangential_damping_N_s_m,
                                               tangential_mass, parameters_.timing));
  }

 private:
  Parameters parameters_;
};

static_assert(PairForce<LinearSpringDashpot> && LimitsTimeStep<LinearSpringDashpot> &&
              SkipsIdlePairs<LinearSpringDashpot>);

}  // namespace mrfluid::contact
