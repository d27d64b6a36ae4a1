// Added mass (Maxey-Riley, (m_p + m_f/2) dv/dt = F + (3/2) m_f Du/Dt) against closed forms:
// relaxation tau = (m + m_f/2) / (6 pi mu a) at Table 1 and for a light particle (rho_p = rho_f/100);
// the explicit form with the previous step's acceleration diverges for the light particle;
// the slip of a sphere in a uniformly accelerating fluid; the energy ledger closes.
#include <doctest/doctest.h>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>

#include "fluid_test_support.hpp"

#include <cmath>
#include <string>
#include <vector>

using namespace mrfluid;
using namespace fluid_test;

namespace {

const fluid::FluidProperties oil{oil_density_kg_m3, oil_viscosity_Pa_s};

/// The UNSTABLE reference form, local to this test: F_am = -(m_f / 2) a_prev with a_prev the
/// acceleration of the previous step, (v_now - v_prev) / dt from the velocities at successive
/// force evaluations.
struct ExplicitAddedMass {
  struct State {
    Vec3 previous_velocity_m_s = Vec3::Zero();
  };
  using particle_state_type = State;
  double fluid_density_kg_m3 = 0.0;
  BodyResult body_force(const Particles& p, Index i, State& s, const StepContext& ctx) const {
    BodyResult r;
    const Vec3 v = p.velocity()[i];
    if (ctx.dt_s > 0.0) {
      const double half_fluid_mass = 0.5 * fluid_density_kg_m3 * sphere_volume(p.radius()[i]);
      r.force_N = -half_fluid_mass * (v - s.previous_velocity_m_s) / ctx.dt_s;
    }
    s.previous_velocity_m_s = v;
    return r;
  }
};

}  // namespace

template <>
struct mrfluid::bitwise_serializable<ExplicitAddedMass::State> : std::true_type {};

TEST_CASE("relaxation from rest: v = v_inf (1 - exp(-t / tau)), tau = (m + m_f/2) / (6 pi mu a), to 1e-6, iron and a light particle") {
  const double a = table1_radius_m;
  const Vec3 force(1e-9, 0, -2e-9);
  for (const double density : {iron_density_kg_m3, oil_density_kg_m3 / 100.0}) {
    const double m = density * sphere_volume(a), m_f = oil_density_kg_m3 * sphere_volume(a);
    const double gamma = 6 * pi * oil_viscosity_Pa_s * a;
    const double tau = (m + 0.5 * m_f) / gamma;
    for (const double dt_over_tau : {0.05, 3.0}) {
      Sim<ConstantForce, fluid::StokesDrag<>, fluid::AddedMass<>> sim{
          one_sphere(a, density), open_box, Forces{ConstantForce{force}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil}},
          {.time_step_s = dt_over_tau * tau}};
      double worst = 0.0;
      for (int n = 0; n < 200; ++n) {
        sim.step();
        const Vec3 expected = force / gamma * (-std::expm1(-sim.time_s() / tau));
        worst = std::max(worst, (sim.particles().velocity()[0] - expected).norm() / expected.norm());
      }
      INFO("rho_p = " << density << " kg/m^3, m_f / 2 m_p = " << 0.5 * m_f / m << ", dt / tau = " << dt_over_tau);
      CHECK(worst < 1e-6);
    }
  }
}

TEST_CASE("the explicit added-mass form (previous step's acceleration) diverges for rho_p = rho_f / 100; the hook does not") {
  const double a = table1_radius_m;
  const Vec3 force(1e-9, 0, 0);
  const double gamma = 6 * pi * oil_viscosity_Pa_s * a;
  const double m_f = oil_density_kg_m3 * sphere_volume(a);
  SUBCASE("light particle: the deviation grows ~20-fold per step (-m_f / 2 m_p = -50 without drag); the run stops") {
    const double density = oil_density_kg_m3 / 100.0;
    const double m = density * sphere_volume(a);
    const double tau = (m + 0.5 * m_f) / gamma;
    // A bounded box: the diverging sphere leaves it and the drift stops the run (on periodic axes
    // a displacement of 2^31 box lengths would overflow the image counters first).
    const Domain closed_box{Vec3::Constant(-1e3), Vec3::Constant(1e3), {false, false, false}};
    Sim<ConstantForce, fluid::StokesDrag<>, ExplicitAddedMass> sim{
        one_sphere(a, density), closed_box,
        Forces{ConstantForce{force}, fluid::StokesDrag<>{oil}, ExplicitAddedMass{oil_density_kg_m3}},
        {.time_step_s = 0.05 * tau}};
    std::vector<double> deviation;
    for (int n = 0; n < 8; ++n) {
      sim.step();
      const double expected = force[0] / gamma * (-std::expm1(-sim.time_s() / tau));
      deviation.push_back(std::abs(sim.particles().velocity()[0][0] - expected) / (force[0] / gamma));
    }
    const double growth = deviation[7] / deviation[6];
    MESSAGE("explicit added mass, rho_p = rho_f/100: deviation from the exact solution after 4..8 steps "
            << deviation[3] << ", " << deviation[5] << ", " << deviation[7] << " (x v_inf); growth per step " << growth);
    CHECK(growth > 10.0);
    CHECK(deviation[7] > 1e3);
    std::string message;
    try {
      sim.run(1000);
    } catch (const SimulationError& e) {
      message = e.what();
    }
    MESSAGE("the diverging run stopped with: " << message);
    CHECK(message.find("(particle 0)") != std::string::npos);
  }
  SUBCASE("iron (m_f / 2 m_p = 0.053): the explicit form is stable but only first-order accurate") {
    const double m = iron_density_kg_m3 * sphere_volume(a);
    const double tau = (m + 0.5 * m_f) / gamma;
    std::vector<double> errors;
    for (const double dt_over_tau : {0.1, 0.05}) {
      Sim<ConstantForce, fluid::StokesDrag<>, ExplicitAddedMass> sim{
          one_sphere(a, iron_density_kg_m3), open_box,
          Forces{ConstantForce{force}, fluid::StokesDrag<>{oil}, ExplicitAddedMass{oil_density_kg_m3}},
          {.time_step_s = dt_over_tau * tau}};
      double worst = 0.0;
      const auto steps = static_cast<int>(std::lround(5.0 / dt_over_tau));
      for (int n = 0; n < steps; ++n) {
        sim.step();
        const double expected = force[0] / gamma * (-std::expm1(-sim.time_s() / tau));
        worst = std::max(worst, std::abs(sim.particles().velocity()[0][0] - expected) / (force[0] / gamma));
      }
      errors.push_back(worst);
      CHECK(sim.particles().velocity()[0][0] == rel(force[0] / gamma).epsilon(0.01));
    }
    MESSAGE("explicit added mass, iron: largest error over 5 tau (x v_inf) at dt = tau/10, tau/20: " << errors[0]
            << ", " << errors[1] << " (the hook: round-off)");
    CHECK(errors[0] > 1e-4);                                   // visibly wrong...
    CHECK(errors[1] == rel(0.5 * errors[0]).epsilon(0.15));  // ...to first order in dt
  }
}

TEST_CASE("uniformly accelerating fluid: slip -> (m_f - m_p) A / (6 pi mu a) as (1 - exp(-t / tau)), second order in dt") {
  const double accel = 2.0;  // [m/s^2]
  auto accelerating = [=](const Vec3&, double t) {
    fluid::FlowSample s;
    s.velocity_m_s = Vec3(accel * t, 0, 0);
    s.material_derivative_m_s2 = Vec3(accel, 0, 0);
    return s;
  };
  using Flow = fluid::UserFlow<decltype(accelerating)>;
  const Flow flow{accelerating};
  const double a = table1_radius_m;
  const double m_f = oil_density_kg_m3 * sphere_volume(a), gamma = 6 * pi * oil_viscosity_Pa_s * a;
  for (const double density : {iron_density_kg_m3, oil_density_kg_m3 / 100.0}) {
    const double m = density * sphere_volume(a);
    const double tau = (m + 0.5 * m_f) / gamma;
    const double slip_inf = (m_f - m) * accel / gamma;
    std::vector<double> errors;
    for (const double dt_over_tau : {0.1, 0.05, 0.025}) {
      Sim<fluid::StokesDrag<Flow>, fluid::AddedMass<Flow>> sim{
          one_sphere(a, density), open_box, Forces{fluid::StokesDrag<Flow>{oil, flow}, fluid::AddedMass<Flow>{oil, flow}},
          {.time_step_s = dt_over_tau * tau}};
      sim.run(static_cast<std::uint64_t>(std::lround(3.0 / dt_over_tau)));
      const double t = sim.time_s();
      const double slip = sim.particles().velocity()[0][0] - accel * t;
      errors.push_back(relative_error(slip, slip_inf * (-std::expm1(-t / tau))));
    }
    const double order = std::log2(errors[1] / errors[2]);
    MESSAGE("accelerating fluid, rho_p = " << density << ": slip error at 3 tau for dt = tau/10, /20, /40: " << errors[0]
            << ", " << errors[1] << ", " << errors[2] << "; order " << order);
    CHECK(errors[2] < 1e-3);
    CHECK(order > 1.8);
  }
}

TEST_CASE("with added mass the energy ledger closes: (1/2)(m + m_f/2) v^2 - F.x - drag work is conserved") {
  const double a = table1_radius_m;
  const Vec3 force(1e-9, 0, 0);
  const double density = oil_density_kg_m3 / 100.0;
  const double m = density * sphere_volume(a), m_f = oil_density_kg_m3 * sphere_volume(a);
  const double tau = (m + 0.5 * m_f) / (6 * pi * oil_viscosity_Pa_s * a);
  Sim<ConstantForce, fluid::StokesDrag<>, fluid::AddedMass<>> sim{
      one_sphere(a, density), open_box, Forces{ConstantForce{force}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil}},
      {.time_step_s = 0.02 * tau}};
  const double e0 = sim.energy().total_J();
  double worst = 0.0;  // largest |total - total_0| over the run [J]
  for (int n = 0; n < 300; ++n) {
    sim.step();
    worst = std::max(worst, std::abs(sim.energy().total_J() - e0));
  }
  const double work = force.dot(sim.particles().position()[0]);  // work of F over the run (6 tau)
  const auto& e = sim.energy();
  CHECK(e.kinetic_added_mass_J == rel(0.5 * 0.5 * m_f * sim.particles().velocity()[0].squaredNorm()).epsilon(1e-14));
  CHECK(e.kinetic_added_mass_J > 10.0 * e.kinetic_translational_J);
  MESSAGE("energy ledger with added mass (light particle, dt = tau/50): largest |Delta total| / work over 6 tau = "
          << worst / work);
  CHECK(worst / work < 1e-4);
}
