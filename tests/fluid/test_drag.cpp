// Translational drag laws against closed forms and independent solutions: Stokes terminal
// velocity, Schiller-Naumann terminal velocity from Re = 1e-3 to 500 (root found by bisection
// here), stiff drag (dt >> tau), transient accuracy against an RK4 solution, energy ledger.
#include <doctest/doctest.h>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/rotational_drag.hpp>
#include <mrfluid/fluid/schiller_naumann.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>

#include "fluid_test_support.hpp"

#include <array>
#include <cmath>
#include <vector>

using namespace mrfluid;
using namespace fluid_test;

namespace {

const fluid::FluidProperties oil{oil_density_kg_m3, oil_viscosity_Pa_s};

/// Paper Eq. (7), written here independently: C_D(Re).
double drag_coefficient(double re) { return re < 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44; }
/// Magnitude of the drag (1/2) pi C_D a^2 rho v^2 at speed v (Eqs. 6, 8).
double drag_magnitude(double a, double v) {
  const double re = 2.0 * v * oil_density_kg_m3 * a / oil_viscosity_Pa_s;
  if (re == 0.0) return 0.0;
  return 0.5 * pi * drag_coefficient(re) * a * a * oil_density_kg_m3 * v * v;
}
/// The root of drag_magnitude(v) = F by bisection (drag grows monotonically with v).
double terminal_speed(double a, double force) {
  double lo = 0.0, hi = 1.0;
  while (drag_magnitude(a, hi) < force) hi *= 2.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (drag_magnitude(a, mid) < force ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// P's drag and added-mass hooks without its depends_on_radius_only declaration, so that the
/// Simulation recomputes them at every evaluation (the reference for the computed-once path).
template <class P>
struct Recomputed {
  P policy;
  LinearDrag linear_drag(const Particles& p, Index i, const StepContext& c) const
    requires ProvidesLinearDrag<P>
  {
    return policy.linear_drag(p, i, c);
  }
  double added_mass(const Particles& p, Index i) const
    requires ProvidesAddedMass<P>
  {
    return policy.added_mass(p, i);
  }
};

}  // namespace

// Which sets compute their drag once: only those whose every drag (added mass) declares it.
static_assert(Forces<fluid::StokesDrag<>, fluid::RotationalDrag<>, fluid::AddedMass<>>::linear_drag_depends_on_radius_only);
static_assert(Forces<fluid::SchillerNaumannDrag<>, fluid::AddedMass<>>::added_mass_depends_on_radius_only);
static_assert(!Forces<fluid::SchillerNaumannDrag<>, fluid::AddedMass<>>::linear_drag_depends_on_radius_only);
static_assert(!Forces<fluid::StokesDrag<fluid::CouetteFlow>>::linear_drag_depends_on_radius_only);
static_assert(!Forces<fluid::RotationalDrag<fluid::CouetteFlow>>::linear_drag_depends_on_radius_only);
static_assert(!Forces<fluid::StokesDrag<>, Recomputed<fluid::RotationalDrag<>>>::linear_drag_depends_on_radius_only);

TEST_CASE("a drag and added mass that depend on the radius only, computed once: bit for bit the run that recomputes them every step") {
  // Three spheres of different radii and densities (one lighter than the oil), pushed and
  // spun by a constant force and torque from different initial velocities; reordered midway.
  Particles particles;
  const std::array<double, 3> radius_m{5e-6, 3e-6, 4e-6};
  const std::array<double, 3> density_kg_m3{iron_density_kg_m3, 0.1 * oil_density_kg_m3, 2000.0};
  for (int k = 0; k < 3; ++k) {
    particles.add({.position_m = Vec3(1e-4 * k, 0, 0), .velocity_m_s = Vec3(1e-3 * (k - 1), 2e-4 * k, 0),
                   .angular_velocity_rad_s = Vec3(0, 0, 30.0 * k), .radius_m = radius_m[k],
                   .density_kg_m3 = density_kg_m3[k]});
  }
  const ConstantForce push{Vec3(2e-9, -1e-9, 3e-9), Vec3(1e-18, 0, -2e-18)};
  const SimulationOptions options{.time_step_s = 1e-7};
  Sim<ConstantForce, fluid::StokesDrag<>, fluid::RotationalDrag<>, fluid::AddedMass<>> once{
      particles, open_box,
      Forces{push, fluid::StokesDrag<>{oil}, fluid::RotationalDrag<>{oil}, fluid::AddedMass<>{oil}}, options};
  Sim<ConstantForce, Recomputed<fluid::StokesDrag<>>, Recomputed<fluid::RotationalDrag<>>,
      Recomputed<fluid::AddedMass<>>>
      every{particles, open_box,
            Forces{push, Recomputed<fluid::StokesDrag<>>{fluid::StokesDrag<>{oil}},
                   Recomputed<fluid::RotationalDrag<>>{fluid::RotationalDrag<>{oil}},
                   Recomputed<fluid::AddedMass<>>{fluid::AddedMass<>{oil}}},
            options};
  const std::vector<Index> order{2, 0, 1};
  for (int half = 0; half < 2; ++half) {
    once.run(150);
    every.run(150);
    if (half == 0) {
      once.reorder(order);
      every.reorder(order);
    }
  }
  for (Index i = 0; i < 3; ++i) {
    CHECK(once.particles().id()[i] == every.particles().id()[i]);
    CHECK(once.particles().position()[i] == every.particles().position()[i]);
    CHECK(once.particles().velocity()[i] == every.particles().velocity()[i]);
    CHECK(once.particles().angular_velocity()[i] == every.particles().angular_velocity()[i]);
  }
  CHECK(once.energy().drag_work_J == every.energy().drag_work_J);
  CHECK(once.energy().drag_work_J < 0.0);
  // And the run did move: the light sphere is near its terminal velocity F / (6 pi mu a).
  const Index light = once.particles().id()[0] == 1 ? 0 : (once.particles().id()[1] == 1 ? 1 : 2);
  const Vec3 terminal = push.force_N / (6.0 * pi * oil_viscosity_Pa_s * radius_m[1]);
  CHECK((once.particles().velocity()[light] - terminal).norm() / terminal.norm() < 1e-9);
}

TEST_CASE("a drag policy replaced through forces() acts from the next evaluation, even through a reference kept from before") {
  // Free decay v = v0 exp(-gamma t / m), which the kick integrates exactly: policy 1 for the
  // first n1 steps and the half kick after them (the coefficients of the last evaluation),
  // policy 2 from the evaluation of step n1 + 1 on, policy 3 likewise after n1 + n2 steps.
  const double a = table1_radius_m;
  const Vec3 v0(1e-3, -2e-3, 5e-4);
  const double dt = 1e-7;
  Sim<fluid::StokesDrag<>> sim{one_sphere(a, iron_density_kg_m3, Vec3::Zero(), v0), open_box,
                               Forces{fluid::StokesDrag<>{oil}}, {.time_step_s = dt}};
  auto& drag = sim.forces().get<0>();  // kept: later changes go through it, not through forces()
  const double m = sim.particles().mass()[0];
  const double gamma_1 = 6.0 * pi * oil_viscosity_Pa_s * a;
  const int n1 = 20, n2 = 30, n3 = 25;
  sim.run(n1);
  CHECK((sim.particles().velocity()[0] - v0 * std::exp(-gamma_1 * n1 * dt / m)).norm() / v0.norm() < 1e-12);
  drag = fluid::StokesDrag<>{fluid::FluidProperties{oil_density_kg_m3, 3.0 * oil_viscosity_Pa_s}};
  sim.run(n2);
  double exponent = (gamma_1 * (n1 + 0.5) + 3.0 * gamma_1 * (n2 - 0.5)) * dt / m;
  Vec3 expected = v0 * std::exp(-exponent);
  CHECK((sim.particles().velocity()[0] - expected).norm() / expected.norm() < 1e-11);
  // The stale coefficients would have given exp(-gamma_1 (n1 + n2) dt / m), 4.6x larger here.
  CHECK(sim.linear_drag(0).translational_kg_s == rel(3.0 * gamma_1).epsilon(1e-14));
  // A second replacement through the same reference: viscosity 0.5 mu, gamma_1 / 2.
  drag = fluid::StokesDrag<>{fluid::FluidProperties{2.0 * oil_density_kg_m3, 0.5 * oil_viscosity_Pa_s}};
  sim.run(n3);
  exponent += (3.0 * gamma_1 * 0.5 + 0.5 * gamma_1 * (n3 - 0.5)) * dt / m;
  expected = v0 * std::exp(-exponent);
  CHECK((sim.particles().velocity()[0] - expected).norm() / expected.norm() < 1e-11);
}

namespace {
/// A user's own drag that depends on the radius only: gamma = c a^2 (not a law of nature).
struct RadiusSquaredDrag {
  static constexpr bool depends_on_radius_only = true;
  double coefficient_kg_m2_s = 1.0;
  [[nodiscard]] double coefficient_inputs() const noexcept { return coefficient_kg_m2_s; }
  LinearDrag linear_drag(const Particles& p, Index i, const StepContext&) const {
    const double r = p.radius()[i];
    return {coefficient_kg_m2_s * r * r, 0.0, Vec3::Zero(), Vec3::Zero()};
  }
};
}  // namespace

TEST_CASE("a user's drag that depends on the radius only: computed once, recomputed when its inputs change") {
  static_assert(Forces<RadiusSquaredDrag>::linear_drag_depends_on_radius_only);
  const double a = table1_radius_m;
  const Vec3 v0(0.0, 0.0, 1e-3);
  const double dt = 1e-7;
  const double c = 2.0;
  Sim<RadiusSquaredDrag> sim{one_sphere(a, iron_density_kg_m3, Vec3::Zero(), v0), open_box,
                             Forces{RadiusSquaredDrag{c}}, {.time_step_s = dt}};
  const double m = sim.particles().mass()[0];
  sim.run(40);
  CHECK(sim.particles().velocity()[0].z() == rel(v0.z() * std::exp(-c * a * a * 40 * dt / m)).epsilon(1e-12));
  sim.forces().get<0>().coefficient_kg_m2_s = 2.0 * c;
  sim.run(40);
  const double exponent = (c * 40.5 + 2.0 * c * 39.5) * a * a * dt / m;
  CHECK(sim.particles().velocity()[0].z() == rel(v0.z() * std::exp(-exponent)).epsilon(1e-12));
}

TEST_CASE("Stokes drag: terminal velocity F / (6 pi mu a) to 1e-12, along any direction") {
  const double a = table1_radius_m;
  const Vec3 force(2e-9, -1e-9, 3e-9);
  Sim<ConstantForce, fluid::StokesDrag<>> sim{one_sphere(a, iron_density_kg_m3), open_box,
                                              Forces{ConstantForce{force}, fluid::StokesDrag<>{oil}},
                                              {.time_step_s = 1e-6}};
  const double tau = sim.particles().mass()[0] / (6.0 * pi * oil_viscosity_Pa_s * a);
  CHECK(sim.time_step_s() / tau == rel(0.2287).epsilon(1e-3));  // 400 steps: 91 tau
  sim.run(400);  // 88 tau
  const Vec3 terminal = force / (6.0 * pi * oil_viscosity_Pa_s * a);
  CHECK((sim.particles().velocity()[0] - terminal).norm() / terminal.norm() < 1e-12);
}

TEST_CASE("Schiller-Naumann drag: terminal velocity to 1e-8 for Re from 1e-3 to 500, dt from 0.1 tau to 10 tau") {
  const double a = table1_radius_m;
  for (const double target_re : {1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 500.0}) {
    // The force that would give target_re; the test then solves for the speed itself.
    const double v_guess = target_re * oil_viscosity_Pa_s / (2.0 * oil_density_kg_m3 * a);
    const double force = drag_magnitude(a, v_guess);
    const double v_terminal = terminal_speed(a, force);
    const double re = 2.0 * v_terminal * oil_density_kg_m3 * a / oil_viscosity_Pa_s;
    const double gamma = force / v_terminal;  // secant drag at terminal speed
    const double mass = iron_density_kg_m3 * sphere_volume(a);
    const double tau = mass / gamma;
    for (const double dt_over_tau : {0.1, 1.0, 10.0}) {
      const Vec3 direction = Vec3(1.0, 2.0, -2.0) / 3.0;
      Sim<ConstantForce, fluid::SchillerNaumannDrag<>> sim{
          one_sphere(a, iron_density_kg_m3), open_box,
          Forces{ConstantForce{force * direction}, fluid::SchillerNaumannDrag<>{oil}},
          {.time_step_s = dt_over_tau * tau}};
      sim.run(dt_over_tau < 0.5 ? 400 : 80);
      const Vec3 v = sim.particles().velocity()[0];
      INFO("Re = " << re << ", dt / tau = " << dt_over_tau);
      CHECK(relative_error(v.norm(), v_terminal) < 1e-8);
      CHECK((v / v.norm() - direction).norm() < 1e-12);
    }
  }
}

TEST_CASE("Schiller-Naumann drag in the Newton regime (Re > 1000, C_D = 0.44) stays stable at dt >> tau") {
  const double a = table1_radius_m;
  const double v_terminal = 3000.0;  // Re ~ 2.5e3
  const double force = 0.5 * pi * 0.44 * a * a * oil_density_kg_m3 * v_terminal * v_terminal;
  const double tau = iron_density_kg_m3 * sphere_volume(a) / (force / v_terminal);
  Sim<ConstantForce, fluid::SchillerNaumannDrag<>> sim{
      one_sphere(a, iron_density_kg_m3), open_box,
      Forces{ConstantForce{Vec3(force, 0, 0)}, fluid::SchillerNaumannDrag<>{oil}}, {.time_step_s = 20.0 * tau}};
  sim.run(60);
  CHECK(relative_error(sim.particles().velocity()[0][0], v_terminal) < 1e-12);
}

TEST_CASE("Schiller-Naumann transient from rest against an RK4 solution: second order, error < 1e-4 at dt = tau / 20") {
  const double a = table1_radius_m;
  const double mass = iron_density_kg_m3 * sphere_volume(a);
  const double force = drag_magnitude(a, terminal_speed(a, drag_magnitude(a, 10.0 * 1.207)));  // Re ~ 10
  const double v_terminal = terminal_speed(a, force);
  const double tau = mass / (force / v_terminal);
  const double t_end = 2.0 * tau;
  // Reference: m dv/dt = F - D(v), classical RK4 with tau / 4000.
  auto rhs = [&](double v) { return (force - drag_magnitude(a, v)) / mass; };
  double v_ref = 0.0;
  const int n_ref = 8000;
  const double h = t_end / n_ref;
  for (int k = 0; k < n_ref; ++k) {
    const double k1 = rhs(v_ref), k2 = rhs(v_ref + 0.5 * h * k1), k3 = rhs(v_ref + 0.5 * h * k2),
                 k4 = rhs(v_ref + h * k3);
    v_ref += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  std::vector<double> errors;
  for (const int steps : {10, 20, 40, 80}) {
    Sim<ConstantForce, fluid::SchillerNaumannDrag<>> sim{
        one_sphere(a, iron_density_kg_m3), open_box,
        Forces{ConstantForce{Vec3(force, 0, 0)}, fluid::SchillerNaumannDrag<>{oil}},
        {.time_step_s = t_end / steps}};
    sim.run(static_cast<std::uint64_t>(steps));
    errors.push_back(relative_error(sim.particles().velocity()[0][0], v_ref));
  }
  const double order = std::log2(errors[2] / errors[3]);
  MESSAGE("Schiller-Naumann transient (Re ~ 10), relative error at t = 2 tau for dt = tau/5 .. tau/40: "
          << errors[0] << ", " << errors[1] << ", " << errors[2] << ", " << errors[3] << "; order " << order);
  CHECK(errors[2] < 1e-4);
  CHECK(order > 1.8);
}

TEST_CASE("Schiller-Naumann reduces to Stokes as Re -> 0 and matches Eq. (7) elsewhere") {
  const fluid::SchillerNaumann law;
  const double a = table1_radius_m;
  const auto stokes = 6.0 * pi * oil_viscosity_Pa_s * a;
  CHECK(law.coefficient(a, 0.0, oil).drag_kg_s == rel(stokes).epsilon(1e-15));
  CHECK(law.coefficient(a, 0.0, oil).log_slope == 0.0);
  CHECK(law.coefficient(a, 1e-12, oil).drag_kg_s == rel(stokes).epsilon(1e-9));
  for (const double v : {1e-3, 0.1, 10.0, 600.0, 2000.0}) {
    const auto c = law.coefficient(a, v, oil);
    CHECK(c.drag_kg_s * v == rel(drag_magnitude(a, v)).epsilon(1e-13));
    // log-slope against a central difference of ln gamma
    const double dv = 1e-6 * v;
    const double slope = (std::log(law.coefficient(a, v + dv, oil).drag_kg_s) -
                          std::log(law.coefficient(a, v - dv, oil).drag_kg_s)) /
                         (std::log(v + dv) - std::log(v - dv));
    CHECK(c.log_slope == rel(slope).epsilon(1e-6));
  }
}

TEST_CASE("drag work in the energy ledger balances the work of the applied force") {
  const double a = table1_radius_m;
  const Vec3 force(1e-9, 0, 0);
  Sim<ConstantForce, fluid::SchillerNaumannDrag<>> sim{one_sphere(a, iron_density_kg_m3), open_box,
                                                       Forces{ConstantForce{force}, fluid::SchillerNaumannDrag<>{oil}},
                                                       {.time_step_s = 2e-7}};
  const double e0 = sim.energy().total_J();
  sim.run(200);
  const auto& e = sim.energy();
  // kinetic + potential (-F.x) - drag work is constant up to the integration error; compare with
  // the work the force did, F.x.
  const double work = force.dot(sim.particles().position()[0]);
  CHECK(e.drag_work_J < 0.0);
  CHECK(std::abs(e.total_J() - e0) / work < 1e-3);
}

TEST_CASE("drag policies refuse bad fluid properties, naming the parameter") {
  CHECK_THROWS_WITH_AS(fluid::StokesDrag<>(fluid::FluidProperties{828.5, 0.0}),
                       doctest::Contains("FluidProperties::viscosity_Pa_s = 0"), InvalidArgument);
  CHECK_THROWS_WITH_AS(fluid::SchillerNaumannDrag<>(fluid::FluidProperties{-1.0, 0.01}),
                       doctest::Contains("FluidProperties::density_kg_m3 = -1"), InvalidArgument);
  CHECK_THROWS_AS(fluid::StokesDrag<>(fluid::FluidProperties{NAN, 0.01}), InvalidArgument);
}
