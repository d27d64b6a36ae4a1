#pragma once
/// \file spring_dashpot_law.hpp
/// The linear spring-dashpot contact law with Coulomb friction (Tsujimoto et al. 2025, Eqs. 1-5),
/// the arithmetic shared by sphere-sphere contact (linear_spring_dashpot.hpp) and sphere-wall
/// contact (plane_walls.hpp). docs/contact.md derives and discusses every choice made here.
///
/// For body i touching body j (a sphere or a wall) with unit normal n (from i towards j),
/// overlap delta > 0 [m] and i's contact point moving at v_c relative to j's:
///
///   F_n = k_n delta + c_n d(delta)/dt            normal force on i is -F_n n       (Eq. 1)
///   F_n <- max(F_n, 0) unless allow_tension       no-tension rule (Schwager & Poschel 2007)
///   u_s <- |u_s| P(u_s) / |P(u_s)| + v_t dt       tangential displacement, rotated into the
///                                                 tangent plane (P projects onto it)
///   f_s = -k_s u_s - c_s v_t                      tangential force on i               (Eq. 2)
///   |f_s| > mu |F_n|: f_s <- mu |F_n| f_s / |f_s|, u_s <- -f_s / k_s  (sliding)      (Eq. 3)
///   F_c = -F_n n + f_s,  T_i = l_i n x f_s,  T_j = l_j n x f_s                       (Eqs. 4-5)
///
/// |F_n| in the Coulomb limit is the applied normal force, dashpot included (Eq. 3 of the paper
/// uses |f_n| of Eq. 1); while sliding the spring alone carries the Coulomb force. The lever arms
/// are l = R - delta/2 (LeverArm::contact_point, conserves angular momentum exactly) or l = R (the
/// paper's Eq. 5, LeverArm::radius). Under the no-tension rule the contact ends when F_n reaches
/// 0: the tangential history is reset then, and the normal spring energy then left is counted as
/// dissipated.
///
/// Timing. ContactTiming::resolved (default) makes the contact second order in dt inside
/// velocity Verlet, whose force pass sees the half-step velocity: (a) the dashpots act on the
/// contact velocity extrapolated to the force time, v + dt/(dt + dt_prev) (v - v_prev); (b) at
/// the onset, a fraction phi of the last step in contact, u_s starts at v_t phi dt, the dashpot
/// forces take the weight phi + 1/2 (their impulse since the onset) and the spring forces the
/// weight (1 + phi)/2 (their work equals their energy: no energy error from the kink at
/// delta = 0); (c) at the release, a fraction psi of the step still in contact, the non-spring
/// force F (extrapolated from the last two evaluations) is applied once more as
/// (psi - 1/2) F + (psi^2/2) dF, and the normal spring as (k_n/2) delta_prev (psi - 1) along -n. ContactTiming::plain is the textbook first-order kernel
/// (half-step velocity, a contact on or off for whole steps). The dt limit differs
/// (spring_dashpot_time_step_s); docs/contact.md has the measured orders and errors.
///
/// Energy. stored = k_n delta^2/2 (while the normal spring acts) + k_s |u_s|^2/2; dissipated
/// (per step) = minus the work of every force but the normal spring, in the kicks' trapezoidal
/// quadrature, minus the change of k_s |u_s|^2/2, plus the normal spring energy the no-tension
/// rule drops: dashpots, Coulomb slip and discarded spring energy, so that the ledger
/// (core/energy.hpp) closes up to the normal spring's own integration error.
///
/// Parameters (all required, no physical defaults; the paper's Table 1: k = 3.0 N/m,
/// c = 1e-6 N s/m, mu = 0.5 with k_s = k_n and c_s = c_n):
///   normal_stiffness_N_m k_n [N/m] > 0,   normal_damping_N_s_m c_n [N s/m] >= 0,
///   tangential_stiffness_N_m k_s [N/m] >= 0, tangential_damping_N_s_m c_s [N s/m] >= 0,
///   friction_coefficient mu [-] >= 0.

#include "mrfluid/core/error.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

namespace mrfluid::contact {

/// Distance from a sphere's centre to the point where the tangential force acts (Eq. 5).
enum class LeverArm : std::uint8_t {
  contact_point,  ///< l_i = R_i - delta/2: torques balance the force couple, L conserved exactly
  radius          ///< l_i = R_i, the paper's Eq. 5: L drifts by O(delta/R) per contact
};

/// How the law sits in the time step (docs/contact.md, "Timing").
enum class ContactTiming : std::uint8_t {
  resolved,  ///< second order: dashpots at the extrapolated velocity, onset/release within the step
  plain      ///< first order: dashpots at the half-step velocity, contact on or off per whole step
};

/// The contact law's parameters. The physical values have no defaults: a NaN left in place is
/// refused by validate(), naming the field.
struct SpringDashpotParameters {
  double normal_stiffness_N_m = std::numeric_limits<double>::quiet_NaN();      ///< k_n [N/m]
  double normal_damping_N_s_m = std::numeric_limits<double>::quiet_NaN();      ///< c_n [N s/m]
  double tangential_stiffness_N_m = std::numeric_limits<double>::quiet_NaN();  ///< k_s [N/m]
  double tangential_damping_N_s_m = std::numeric_limits<double>::quiet_NaN();  ///< c_s [N s/m]
  double friction_coefficient = std::numeric_limits<double>::quiet_NaN();      ///< mu [-]
  bool allow_tension = false;  ///< false: F_n >= 0 and the contact ends at F_n = 0
  LeverArm lever_arm = LeverArm::contact_point;
  ContactTiming timing = ContactTiming::resolved;

  /// Throws InvalidArgument naming the first field outside its range.
  void validate(const char* owner = "SpringDashpotParameters") const {
    const std::string o = std::string(owner) + "::";
    check(o + "normal_stiffness_N_m", normal_stiffness_N_m, true);
    check(o + "normal_damping_N_s_m", normal_damping_N_s_m, false);
    check(o + "tangential_stiffness_N_m", tangential_stiffness_N_m, false);
    check(o + "tangential_damping_N_s_m", tangential_damping_N_s_m, false);
    check(o + "friction_coefficient", friction_coefficient, false);
  }

 private:
  static void check(const std::string& name, double value, bool strictly_positive) {
    if (std::isnan(value)) {
      throw InvalidArgument(name, "nan (not set)",
                            std::string("a finite number ") + (strictly_positive ? "> 0" : ">= 0") +
                                ": contact parameters are required, there are no defaults "
                                "(the paper's Table 1: k = 3 N/m, c = 1e-6 N s/m, mu = 0.5)");
    }
    if (strictly_positive) {
      require_positive(name, value);
    } else {
      require_non_negative(name, value);
    }
  }
};

/// What a contact remembers between steps (one per pair, one per particle and wall). Default
/// constructed = no contact. All vectors in the lab frame.
struct ContactHistory {
  /// u_s: accumulated tangential displacement of i's contact point relative to j's, in the current
  /// tangent plane [m].
  Vec3 tangential_displacement_m = Vec3::Zero();
  /// v_c at the last evaluation: i's contact point relative to j's, at the drift velocity [m/s].
  Vec3 contact_velocity_m_s = Vec3::Zero();
  /// The force on i at the last evaluation less its normal spring part [N] (for the work).
  Vec3 non_spring_force_N = Vec3::Zero();
  /// Its change since the evaluation before (zero at and just after the onset) [N].
  Vec3 non_spring_force_change_N = Vec3::Zero();
  Vec3 torque_i_Nm = Vec3::Zero();  ///< torque on i at the last evaluation [N m]
  Vec3 torque_j_Nm = Vec3::Zero();  ///< torque on j at the last evaluation [N m]
  double overlap_m = 0.0;           ///< delta at the last evaluation [m]
  double time_step_s = 0.0;         ///< dt of the last evaluation [s] (0: the initial one)
  bool touching = false;            ///< delta > 0 at the last evaluation
  bool pressed = false;             ///< the normal spring acted (touching and, no tension, F_n > 0)
  bool onset = false;               ///< the last evaluation weighted its forces for an onset
  /// The bytes the compiler would pad with, explicit and zero: checkpoints write the history
  /// bitwise, so that equal states give equal files (no indeterminate bytes).
  std::array<unsigned char, 5> unused{};
};
static_assert(sizeof(ContactHistory) == 6 * sizeof(Vec3) + 2 * sizeof(double) + 3 * sizeof(bool) + 5,
              "ContactHistory must have no implicit padding (it is written bitwise)");

/// One contact as the law sees it. j is a sphere, or a wall (angular_velocity_j = 0).
struct ContactInput {
  Vec3 normal = Vec3::UnitZ();              ///< n: unit vector from i's centre towards j
  double overlap_m = 0.0;                   ///< delta [m]; > 0 in contact
  Vec3 centre_velocity_m_s = Vec3::Zero();  ///< v_i - v_j (for a wall, v_i - wall velocity) [m/s]
  Vec3 angular_velocity_i_rad_s = Vec3::Zero();
  Vec3 angular_velocity_j_rad_s = Vec3::Zero();
  double radius_i_m = 0.0;
  double radius_j_m = 0.0;  ///< unused for a wall (its angular velocity is zero)
};

/// What the law returns for one contact and one step.
struct ContactOutcome {
  Vec3 force_i_N = Vec3::Zero();
  Vec3 torque_i_Nm = Vec3::Zero();
  Vec3 torque_j_Nm = Vec3::Zero();
  double stored_energy_J = 0.0;      ///< springs now [J]
  double dissipated_energy_J = 0.0;  ///< dashpots, slip and discarded spring energy, this step [J]
  /// The non-spring force whose work over this step is (work_force . v) dt [N]: a moving wall's
  /// boundary work is (work_force . v_wall) dt.
  Vec3 work_force_N = Vec3::Zero();
};

namespace detail {

/// Rotates u into the plane normal to n keeping its length (a displacement the tangent plane
/// has turned away from is carried along with it).
inline Vec3 rotate_into_tangent_plane(const Vec3& u, const Vec3& n) noexcept {
  const double length_sq = u.squaredNorm();
  if (length_sq == 0.0) return Vec3::Zero();
  const Vec3 projected = u - u.dot(n) * n;
  const double projected_sq = projected.squaredNorm();
  if (!(projected_sq > 1e-24 * length_sq)) return Vec3::Zero();
  return projected * std::sqrt(length_sq / projected_sq);
}

/// Work over the step [J] of a force and torques held as `work_*` times dt, on bodies moving at
/// the drift velocities of `in`.
inline double work_J(const ContactInput& in, const Vec3& force, const Vec3& torque_i,
                     const Vec3& torque_j, double dt_s) noexcept {
  return dt_s * (force.dot(in.centre_velocity_m_s) + torque_i.dot(in.angular_velocity_i_rad_s) +
                 torque_j.dot(in.angular_velocity_j_rad_s));
}

}  // namespace detail

/// Evaluates one contact over one step of length dt_s [s] (0 for the initial evaluation, which
/// sets forces and stored energy and dissipates nothing), updating its history. Call it for a
/// contact that touches, and once more for the first evaluation after it separated (delta <= 0),
/// so that the history is forgotten and the last half step is booked. noexcept, no allocation.
///
/// The dissipated energy of a step is the work of the non-spring forces in the integrator's own
/// quadrature (trapezoidal in the velocity Verlet kicks) less the change of the tangential
/// spring's energy, so that kinetic + stored + dissipated (- boundary work) is conserved up to
/// the normal spring's integration error (docs/contact.md, "Energy").
inline ContactOutcome evaluate_contact(const SpringDashpotParameters& p, const ContactInput& in,
                                       ContactHistory& history, double dt_s) noexcept {
  ContactOutcome out;
  const bool resolved = p.timing == ContactTiming::resolved;
  const double k_s = p.tangential_stiffness_N_m;
  const double delta = in.overlap_m;
  const double previous_tangential_energy =
      0.5 * k_s * history.tangential_displacement_m.squaredNorm();

  if (!(delta > 0.0)) {
    if (!history.touching) return out;
    // Release: the surfaces parted during this step, a fraction psi of it still in contact.
    // Resolved timing applies once more what the contact would have given until the release,
    // less what the last evaluation's second half kick already gives: for the non-spring force,
    // extrapolated linearly from the last two evaluations, (psi - 1/2) F + (psi^2/2) dF; for the
    // normal spring, which vanishes at the release, (k_n/2) delta_prev (psi - 1) along -n (this
    // also makes its work over the last two half kicks its energy: no energy error from the kink
    // of the force at delta = 0). The half step after this evaluation is booked now: the
    // history is forgotten.
    const double psi = history.overlap_m / (history.overlap_m - delta);
    out.force_i_N = resolved ? Vec3((psi - 0.5) * history.non_spring_force_N +
                                    0.5 * psi * psi * history.non_spring_force_change_N)
                             : Vec3::Zero();
    const Vec3 spring_release =
        resolved && history.pressed
            ? Vec3(0.5 * p.normal_stiffness_N_m * history.overlap_m * (1.0 - psi) * in.normal)
            : Vec3::Zero();
    // Torques at the present geometry, so that they balance the force couple as in contact.
    const bool contact_point = p.lever_arm == LeverArm::contact_point;
    const double lever_i = contact_point ? in.radius_i_m - 0.5 * delta : in.radius_i_m;
    const double lever_j = contact_point ? in.radius_j_m - 0.5 * delta : in.radius_j_m;
    out.torque_i_Nm = lever_i * in.normal.cross(out.force_i_N);
    out.torque_j_Nm = lever_j * in.normal.cross(out.force_i_N);
    out.work_force_N = 0.5 * history.non_spring_force_N + out.force_i_N;
    const Vec3 work_torque_i = 0.5 * history.torque_i_Nm + out.torque_i_Nm;
    const Vec3 work_torque_j = 0.5 * history.torque_j_Nm + out.torque_j_Nm;
    out.force_i_N += spring_release;  // along n: no torque; its work belongs to the spring
    out.dissipated_energy_J =
        -detail::work_J(in, out.work_force_N, work_torque_i, work_torque_j, dt_s) +
        previous_tangential_energy;
    history = ContactHistory{};
    return out;
  }

  const Vec3& n = in.normal;
  const bool contact_point = p.lever_arm == LeverArm::contact_point;
  const double lever_i = contact_point ? in.radius_i_m - 0.5 * delta : in.radius_i_m;
  const double lever_j = contact_point ? in.radius_j_m - 0.5 * delta : in.radius_j_m;
  // v_c: i's contact point relative to j's, at the velocities of the drift that led here.
  const Vec3 contact_velocity = in.centre_velocity_m_s +
                                in.angular_velocity_i_rad_s.cross(lever_i * n) +
                                in.angular_velocity_j_rad_s.cross(lever_j * n);
  // The velocity at the force time: the drift velocity is half a step old; extrapolate it from
  // the previous evaluation's, a step (or, after a change of dt, (dt + dt_prev)/2) earlier.
  Vec3 force_velocity = contact_velocity;
  if (resolved && history.touching && dt_s > 0.0) {
    force_velocity +=
        (dt_s / (dt_s + history.time_step_s)) * (contact_velocity - history.contact_velocity_m_s);
  }
  // Onset within this step, a fraction phi of it in contact (the previous evaluation saw
  // none): the tangential displacement is v_t phi dt; the dashpots take the weight phi + 1/2,
  // which gives their impulse since the onset, and the springs the weight (1 + phi)/2, which
  // makes their work over the first two half kicks their energy (no energy error from the kink
  // of the force at delta = 0).
  double dashpot_weight = 1.0;
  double spring_weight = 1.0;
  double contact_time_s = dt_s;
  const double approach_m = contact_velocity.dot(n) * dt_s;
  const bool onset = resolved && !history.touching && approach_m > delta;
  if (onset) {
    const double phi = delta / approach_m;
    dashpot_weight = phi + 0.5;
    spring_weight = 0.5 * (1.0 + phi);
    contact_time_s = phi * dt_s;
  }

  const double spring_N = spring_weight * p.normal_stiffness_N_m * delta;
  double normal_N = spring_N + dashpot_weight * p.normal_damping_N_s_m * force_velocity.dot(n);
  const bool pressed = p.allow_tension || normal_N > 0.0;
  if (!pressed) normal_N = 0.0;

  Vec3 displacement = Vec3::Zero();
  Vec3 tangential_force = Vec3::Zero();
  if (pressed) {
    const Vec3 drift_tangential = contact_velocity - contact_velocity.dot(n) * n;
    const Vec3 force_tangential = force_velocity - force_velocity.dot(n) * n;
    if (k_s > 0.0) {  // without a spring there is no displacement to remember
      displacement = detail::rotate_into_tangent_plane(history.tangential_displacement_m, n) +
                     contact_time_s * drift_tangential;
    }
    tangential_force = -spring_weight * k_s * displacement -
                       dashpot_weight * p.tangential_damping_N_s_m * force_tangential;
    const double limit_N = p.friction_coefficient * std::abs(normal_N);
    const double trial_sq = tangential_force.squaredNorm();
    if (trial_sq > limit_N * limit_N) {  // sliding: cut back to the Coulomb limit (Eq. 3)
      tangential_force *= limit_N / std::sqrt(trial_sq);
      displacement = k_s > 0.0 ? Vec3(-tangential_force / k_s) : Vec3::Zero();
    }
  }

  out.force_i_N = -normal_N * n + tangential_force;
  out.torque_i_Nm = lever_i * n.cross(tangential_force);
  out.torque_j_Nm = lever_j * n.cross(tangential_force);
  const Vec3 spring_force = pressed ? Vec3(-spring_N * n) : Vec3::Zero();
  const Vec3 non_spring_force = out.force_i_N - spring_force;
  const double normal_energy = pressed ? 0.5 * p.normal_stiffness_N_m * delta * delta : 0.0;
  const double tangential_energy = 0.5 * k_s * displacement.squaredNorm();
  out.stored_energy_J = normal_energy + tangential_energy;

  // Energy: trapezoidal work of the non-spring forces (previous and present evaluation, as the
  // two half kicks apply them) less the tangential spring's gain.
  out.work_force_N = 0.5 * (history.non_spring_force_N + non_spring_force);
  const Vec3 work_torque_i = 0.5 * (history.torque_i_Nm + out.torque_i_Nm);
  const Vec3 work_torque_j = 0.5 * (history.torque_j_Nm + out.torque_j_Nm);
  double dissipated = -detail::work_J(in, out.work_force_N, work_torque_i, work_torque_j, dt_s) -
                      (tangential_energy - previous_tangential_energy);
  if (history.touching && pressed != history.pressed) {
    // The no-tension rule switched the normal spring off (or back on) while the spheres overlap:
    // the spring energy it drops (or takes back) is dissipated (or recovered).
    const double previous_spring_N =
        history.pressed ? p.normal_stiffness_N_m * history.overlap_m : 0.0;
    const double previous_energy =
        history.pressed ? 0.5 * previous_spring_N * history.overlap_m : 0.0;
    const double spring_now_N = pressed ? p.normal_stiffness_N_m * delta : 0.0;
    const Vec3 mean_spring_force = -0.5 * (previous_spring_N + spring_now_N) * n;
    dissipated +=
        -dt_s * mean_spring_force.dot(in.centre_velocity_m_s) - (normal_energy - previous_energy);
  }
  out.dissipated_energy_J = dissipated;

  history.tangential_displacement_m = displacement;
  history.contact_velocity_m_s = contact_velocity;
  history.non_spring_force_change_N = history.touching && !history.onset
                                          ? Vec3(non_spring_force - history.non_spring_force_N)
                                          : Vec3::Zero();
  history.non_spring_force_N = non_spring_force;
  history.torque_i_Nm = out.torque_i_Nm;
  history.torque_j_Nm = out.torque_j_Nm;
  history.overlap_m = delta;
  history.time_step_s = dt_s;
  history.touching = true;
  history.pressed = pressed;
  history.onset = onset;
  return out;
}

/// The largest stable time step [s] of a spring k [N/m] with a dashpot c [N s/m] on a mass m [kg]
/// under velocity Verlet with this law's timing: omega dt < 2 (sqrt(1 + zeta^2) - zeta) for the
/// plain kernel (central differences), omega dt < 2 (sqrt(1 + 4 zeta^2) - 2 zeta) with the
/// extrapolated dashpot velocity (resolved), omega = sqrt(k/m), zeta = c / (2 sqrt(k m)).
/// Infinity when k = c = 0. docs/contact.md, "Stability".
inline double spring_dashpot_time_step_s(double k_N_m, double c_N_s_m, double mass_kg,
                                         ContactTiming timing) noexcept {
  const double damping_rate = (timing == ContactTiming::resolved ? 1.0 : 0.5) * c_N_s_m / mass_kg;
  const double rate = std::sqrt(k_N_m / mass_kg + damping_rate * damping_rate) + damping_rate;
  return rate > 0.0 ? 2.0 / rate : std::numeric_limits<double>::infinity();
}

}  // namespace mrfluid::contact

namespace mrfluid {
template <>
struct bitwise_serializable<contact::ContactHistory> : std::true_type {};
}  // namespace mrfluid
