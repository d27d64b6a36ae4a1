#pragma once
/// \file velocity_verlet.hpp
/// Steppers are small classes that orchestrate the Simulation's primitives, in the manner of
/// Boost.Odeint: a stepper decides the splitting, the Simulation owns the data.
///
/// | expression              | meaning                                                        |
/// |-------------------------|----------------------------------------------------------------|
/// | `stepper.step(sys, dt)` | advance sys by dt using `sys.kick(h)`, `sys.drift(h)`,          |
/// |                         | `sys.compute_forces()`                                          |
///
/// `kick(h)` advances velocities and spins over h under the stored forces plus the exactly
/// integrated linear drag (exponential update, core/interaction.hpp LinearDrag) with the added
/// mass in the inertia; `drift(h)` moves positions and wraps them; `compute_forces()` evaluates
/// every policy at the new positions.

namespace mrfluid {

/// Velocity Verlet (kick-drift-kick), second order, symplectic without drag. Translation and
/// rotation of spheres (no orientation is tracked: spheres are isotropic).
struct VelocityVerlet {
  template <class System>
  void step(System& system, double dt_s) const {
    system.kick(0.5 * dt_s);
    system.drift(dt_s);
    system.compute_forces();
    system.kick(0.5 * dt_s);
  }
};

}  // namespace mrfluid
