#pragma once
/// \file energy.hpp
/// The energy ledger: where a run's energy is now and where it went.
///
/// Closure: kinetic + stored + dissipated - drag work - boundary work stays equal to its initial
/// value up to the integrator's error. Dissipated energy counts dashpots, friction (including
/// spring energy discarded when the tangential spring is cut back or a contact is forgotten);
/// drag work is the work of the linear (exactly integrated) drag on the particles, negative when
/// it dissipates; boundary work is the work moving walls do on the particles.

#include "mrfluid/core/particles.hpp"

namespace mrfluid {

struct EnergyLedger {
  double kinetic_translational_J = 0.0;  ///< sum 1/2 m v^2, now
  double kinetic_rotational_J = 0.0;     ///< sum 1/2 I omega^2, now
  /// sum 1/2 m_added v^2, now: the inertia the added-mass hooks put into the kick (fluid carried
  /// along, the history force's implicit part); 0 without them. Set by Simulation::energy().
  double kinetic_added_mass_J = 0.0;
  double stored_J = 0.0;                 ///< springs and potentials of all policies, now
  double dissipated_J = 0.0;             ///< cumulative, by contact dashpots and friction
  double drag_work_J = 0.0;              ///< cumulative work of linear drag (< 0: dissipation)
  double boundary_work_J = 0.0;          ///< cumulative work of moving walls

  [[nodiscard]] double kinetic_J() const noexcept {
    return kinetic_translational_J + kinetic_rotational_J + kinetic_added_mass_J;
  }
  /// The conserved total: constant up to integration error.
  [[nodiscard]] double total_J() const noexcept {
    return kinetic_J() + stored_J + dissipated_J - drag_work_J - boundary_work_J;
  }
};

/// Translational and rotational kinetic energy [J] of all particles.
inline void measure_kinetic_energy(const Particles& p, EnergyLedger& ledger) noexcept {
  double translational = 0.0;
  double rotational = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    translational += 0.5 * p.mass()[i] * p.velocity()[i].squaredNorm();
    rotational += 0.5 * p.inertia()[i] * p.angular_velocity()[i].squaredNorm();
  }
  ledger.kinetic_translational_J = translational;
  ledger.kinetic_rotational_J = rotational;
}

}  // namespace mrfluid
