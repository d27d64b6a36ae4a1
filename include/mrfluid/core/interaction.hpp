#pragma once
/// \file interaction.hpp
/// The values that pass between the integrator's loops and the force policies: what a kernel is
/// given (StepContext, PairKinematics) and what it returns (PairResult, BodyResult, LinearDrag,
/// FieldOutput). Conventions (docs/conventions.md): r_ij = x_j - x_i, n_ij = r_ij / |r_ij|,
/// overlap = R_i + R_j - |r_ij|; a pair result is the force on i, and j receives its negative.

#include "mrfluid/core/diagnostics.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"

#include <cstdint>
#include <span>

namespace mrfluid {

/// What every kernel may know about the current step.
struct StepContext {
  double time_s = 0.0;        ///< simulated time at which forces are evaluated [s]
  double dt_s = 0.0;          ///< time step [s]
  std::uint64_t step = 0;     ///< steps completed before this evaluation
  const Domain* domain = nullptr;
  FlagBuffer* flags = nullptr;  ///< where kernels report problems (never null inside a run)
  /// This evaluation refreshes the slow field policies (every SimulationOptions::
  /// slow_interval_steps-th step and the initial evaluation); true outside a Simulation, where
  /// every evaluation is a full one. Multiple-time-step corrections key on it.
  bool slow_refresh = true;
  /// Between refreshes with SimulationOptions::extrapolate_slow_forces: the slow forces applied
  /// are F_k + f (F_k - F_{k-1}) with this f (integrate/slow_field_hold.hpp); 0 when they are
  /// held. A fast policy that corrects part of the slow forces takes that part out at the same f.
  double slow_extrapolation = 0.0;

  /// Reports a problem; the loop turns it into an exception or a warning after the pass.
  void flag(const char* cause, ParticleId id_i, ParticleId id_j, double value,
            Severity severity = Severity::warning) const noexcept {
    if (flags != nullptr) flags->raise(Flag{cause, id_i, id_j, value, severity});
  }
};

/// The geometry and motion of one pair, computed once by the pair loop and handed to every pair
/// policy. `particles` gives access to anything else (masses, moments) by index.
struct PairKinematics {
  Index i = 0;
  Index j = 0;
  ParticleId id_i = 0;
  ParticleId id_j = 0;
  Vec3 separation_m = Vec3::Zero();  ///< r_ij = x_j - x_i, minimum image [m]
  double distance_m = 0.0;           ///< |r_ij| [m], > 0
  Vec3 normal = Vec3::UnitX();       ///< n_ij, unit vector from i to j
  double radius_i_m = 0.0;
  double radius_j_m = 0.0;
  double overlap_m = 0.0;            ///< R_i + R_j - |r_ij| [m]; > 0 while the spheres overlap
  Vec3 velocity_i_m_s = Vec3::Zero();
  Vec3 velocity_j_m_s = Vec3::Zero();
  Vec3 angular_velocity_i_rad_s = Vec3::Zero();
  Vec3 angular_velocity_j_rad_s = Vec3::Zero();
  double effective_radius_m = 0.0;   ///< R_i R_j / (R_i + R_j)
  double effective_mass_kg = 0.0;    ///< m_i m_j / (m_i + m_j)
  const Particles* particles = nullptr;

  /// Velocity of j's surface relative to i's surface at the contact point [m/s], for lever arms
  /// (distances from each centre to the contact point) `lever_i_m` and `lever_j_m`.
  [[nodiscard]] Vec3 contact_velocity(double lever_i_m, double lever_j_m) const noexcept {
    const Vec3 surface_i = velocity_i_m_s + angular_velocity_i_rad_s.cross(lever_i_m * normal);
    const Vec3 surface_j = velocity_j_m_s + angular_velocity_j_rad_s.cross(-lever_j_m * normal);
    return surface_j - surface_i;
  }
};

/// What a pair policy returns: the force on i (j receives -force_i), the torques on both, and
/// its share of the energy ledger.
struct PairResult {
  Vec3 force_i_N = Vec3::Zero();
  Vec3 torque_i_Nm = Vec3::Zero();
  Vec3 torque_j_Nm = Vec3::Zero();
  double stored_energy_J = 0.0;     ///< energy held by the pair now (springs)
  double dissipated_energy_J = 0.0; ///< energy this pair dissipated during this step

  PairResult& operator+=(const PairResult& o) noexcept {
    force_i_N += o.force_i_N;
    torque_i_Nm += o.torque_i_Nm;
    torque_j_Nm += o.torque_j_Nm;
    stored_energy_J += o.stored_energy_J;
    dissipated_energy_J += o.dissipated_energy_J;
    return *this;
  }
};

/// What a body (per-particle) policy returns.
struct BodyResult {
  Vec3 force_N = Vec3::Zero();
  Vec3 torque_Nm = Vec3::Zero();
  double stored_energy_J = 0.0;     ///< potential or elastic energy held now
  double dissipated_energy_J = 0.0; ///< dissipated during this step
  double boundary_work_J = 0.0;     ///< work done on the particle by a moving boundary this step
};

/// A linear relaxation the integrator treats exactly: force = gamma (u - v), torque =
/// gamma_rot (Omega - omega). Several policies' drags add; their targets average by weight.
struct LinearDrag {
  double translational_kg_s = 0.0;     ///< gamma [kg/s] (Stokes: 6 pi mu a)
  double rotational_kg_m2_s = 0.0;     ///< gamma_rot [kg m^2/s] (Stokes: 8 pi mu a^3)
  Vec3 fluid_velocity_m_s = Vec3::Zero();          ///< u at the particle
  Vec3 fluid_angular_velocity_rad_s = Vec3::Zero();  ///< Omega = curl(u) / 2 at the particle
};

/// Where a field (global) policy writes: forces and torques add to what is there; moments are
/// overwritten with the policy's current solution.
struct FieldOutput {
  std::span<Vec3> force_N;
  std::span<Vec3> torque_Nm;
  std::span<Vec3> magnetic_moment_A_m2;
  double stored_energy_J = 0.0;  ///< the policy's potential energy, to be set by the policy
};

template <>
struct bitwise_serializable<LinearDrag> : std::true_type {};

/// Fast or slow, for multiple time stepping: a slow policy may be evaluated every K steps.
enum class TimeScale : std::uint8_t { fast, slow };

}  // namespace mrfluid
