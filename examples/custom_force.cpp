// custom_force: adding your own physics to mrfluid without touching a library file.
//
// Two user-written laws are combined at compile time with a library-style linear drag:
//   * BuoyantGravity: F = (m - rho_f V) g, a body force (one small class, one member function);
//   * HarmonicTrap:   F = -k (x - x_trap), e.g. an optical trap, with its own stability limit;
//   * QuiescentStokes: a linear drag gamma = 6 pi mu a towards a still fluid, given through the
//     `linear_drag` hook so the integrator treats it exactly (no time-step limit from it).
// Each class satisfies a concept of <mrfluid/core/concepts.hpp>; a class that lacks a member gets
// a static_assert that names it. The particle relaxes to the trap centre displaced by the
// buoyant weight, x_eq = x_trap + (m - rho_f V) g / k, which the program checks.
#include <mrfluid/core/concepts.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <cstdio>

using mrfluid::BodyResult;
using mrfluid::Index;
using mrfluid::LinearDrag;
using mrfluid::Particles;
using mrfluid::StepContext;
using mrfluid::Vec3;

/// Gravity minus buoyancy in a fluid of density rho_f [kg/m^3].
struct BuoyantGravity {
  Vec3 gravity_m_s2{0.0, 0.0, -9.81};
  double fluid_density_kg_m3 = 828.5;

  [[nodiscard]] BodyResult body_force(const Particles& p, Index i, const StepContext&) const {
    const double a = p.radius()[i];
    const double displaced_mass = fluid_density_kg_m3 * 4.0 / 3.0 * mrfluid::constants::pi * a * a * a;
    BodyResult result;
    result.force_N = (p.mass()[i] - displaced_mass) * gravity_m_s2;
    return result;
  }
};

/// An isotropic harmonic trap of stiffness k [N/m] centred at x_trap [m].
struct HarmonicTrap {
  double stiffness_N_m = 1e-6;
  Vec3 centre_m = Vec3::Zero();

  [[nodiscard]] BodyResult body_force(const Particles& p, Index i, const StepContext&) const {
    const Vec3 displacement = p.position()[i] - centre_m;
    BodyResult result;
    result.force_N = -stiffness_N_m * displacement;
    result.stored_energy_J = 0.5 * stiffness_N_m * displacement.squaredNorm();
    return result;
  }
  /// Verlet is stable for omega dt < 2 with omega = sqrt(k / m).
  [[nodiscard]] double max_time_step(const Particles& p) const {
    double lightest = INFINITY;
    for (const double m : p.mass()) lightest = std::min(lightest, m);
    return 2.0 / std::sqrt(stiffness_N_m / lightest);
  }
};

/// Stokes drag towards a fluid at rest, integrated exactly by the stepper.
struct QuiescentStokes {
  double viscosity_Pa_s = 0.01;
  [[nodiscard]] LinearDrag linear_drag(const Particles& p, Index i, const StepContext&) const {
    const double a = p.radius()[i];
    return LinearDrag{6.0 * mrfluid::constants::pi * viscosity_Pa_s * a,
                      8.0 * mrfluid::constants::pi * viscosity_Pa_s * a * a * a, Vec3::Zero(),
                      Vec3::Zero()};
  }
};

static_assert(mrfluid::BodyForce<BuoyantGravity>);
static_assert(mrfluid::BodyForce<HarmonicTrap> && mrfluid::LimitsTimeStep<HarmonicTrap>);
static_assert(mrfluid::ProvidesLinearDrag<QuiescentStokes>);

int main() {
  const mrfluid::Domain box{Vec3::Constant(-1e-3), Vec3::Constant(1e-3), {true, true, true}};
  Particles particles;
  particles.add({.position_m = Vec3(1e-4, 0.0, 0.0), .radius_m = 5e-6, .density_kg_m3 = 7870.0});

  const BuoyantGravity gravity;
  const HarmonicTrap trap{.stiffness_N_m = 1e-3, .centre_m = Vec3::Zero()};
  using Physics = mrfluid::Forces<BuoyantGravity, HarmonicTrap, QuiescentStokes>;
  mrfluid::Simulation<mrfluid::VelocityVerlet, mrfluid::neighbour::AllPairs, Physics> sim{
      particles, box, Physics{gravity, trap, QuiescentStokes{}}, {.time_step_s = 1e-5}};

  // The drag relaxes the particle in tau = 6 pi mu a / k ~ 0.94 ms (overdamped); run 40 ms.
  sim.run(4000);

  const Particles& p = sim.particles();
  const double a = p.radius()[0];
  const double buoyant_mass = p.mass()[0] - gravity.fluid_density_kg_m3 * 4.0 / 3.0 * mrfluid::constants::pi * a * a * a;
  const Vec3 expected = trap.centre_m + buoyant_mass * gravity.gravity_m_s2 / trap.stiffness_N_m;
  const double error = (p.position()[0] - expected).norm() / expected.norm();
  std::printf("custom_force: particle at (%.4e, %.4e, %.4e) m after %.0f ms\n", p.position()[0][0],
              p.position()[0][1], p.position()[0][2], 1e3 * sim.time_s());
  std::printf("expected equilibrium z = %.6e m; relative error %.2e\n", expected[2], error);
  return error < 1e-6 ? 0 : 1;
}
