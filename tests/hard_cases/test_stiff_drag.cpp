// Hard case 3 (issue 8): stiff drag (1 um iron spheres, a = 0.5 um) and light particles
// (rho_p = rho_f / 100, a = 5 um) in the paper's oil at Table 1's dt = 1e-7 s.
//  - Isolated: the relaxation time tau = (m_p + m_f/2) / (6 pi mu a) is 4.6e-8 s and 2.3e-7 s,
//    at or below dt; the kick integrates drag and added mass exactly, so a pulled sphere follows
//    v(t) = (F / gamma)(1 - exp(-t / tau)) and a spun one w(t) = (T / gamma_r)(1 - exp(-t /
//    tau_r)), tau_r = I / (8 pi mu a^3) = 1.4e-9 s for the light sphere, at every step; with the
//    paper's Schiller-Naumann law the terminal speed solves F = 6 pi mu a v (1 + 0.15 Re^0.687).
//  - In contact: the estimator refuses Table 1's spring (k = 3 N/m, c = 1e-6 N s/m) for both at
//    dt = 1e-7 s (the test's own evaluation of the limit agrees); an undamped spring just below
//    the limit the test computes is accepted (and just above refused), and two spheres pressed
//    together by a constant force F settle at the static overlap F / k.
#include "approx.hpp"
#include "hard_cases_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/fluid/stokes_drag.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <string>

using namespace hard_cases;
using mrfluid::test::relative;

namespace {

constexpr double kPi = constants::pi;

struct Sphere {
  const char* name;
  double radius_m;
  double density_kg_m3;
};
constexpr Sphere kSmallIron{"1 um iron", 0.5e-6, kIronDensity_kg_m3};
constexpr Sphere kLight{"light (rho_f / 100)", 5e-6, kOilDensity_kg_m3 / 100.0};

double mass_kg(const Sphere& s) {
  return s.density_kg_m3 * 4.0 / 3.0 * kPi * std::pow(s.radius_m, 3);
}
double displaced_mass_kg(const Sphere& s) {
  return kOilDensity_kg_m3 * 4.0 / 3.0 * kPi * std::pow(s.radius_m, 3);
}

/// A constant force and torque on every particle, or +F on particle 0 and -F on particle 1
/// (pressing them together along x).
struct Push {
  Vec3 force_N = Vec3::Zero();
  Vec3 torque_Nm = Vec3::Zero();
  bool opposite = false;
  BodyResult body_force(const Particles&, Index i, const StepContext&) const {
    const double sign = opposite && i == 1 ? -1.0 : 1.0;
    return BodyResult{sign * force_N, torque_Nm, 0.0, 0.0, 0.0};
  }
};

const Domain kOpenBox{Vec3::Constant(-1e-3), Vec3::Constant(1e-3), {false, false, false}};

Particles spheres(const Sphere& s, int n, double spacing_m) {
  Particles p;
  for (int k = 0; k < n; ++k) {
    p.add({.position_m = Vec3(k * spacing_m, 0, 0),
           .radius_m = s.radius_m,
           .density_kg_m3 = s.density_kg_m3});
  }
  return p;
}

/// The test's own contact stability limit [s] (docs/contact.md, resolved timing): the
/// tangential-rotational mode of two equal solid spheres, m_t = 2 m* / 7 (1/m_t = 2/m + 2 R^2/I,
/// I = (2/5) m R^2), and the normal mode on m* = m/2; omega dt < 2 (sqrt(1 + 4 zeta^2) - 2 zeta).
double contact_limit_s(double k_N_m, double c_N_s_m, double m_kg) {
  auto mode = [&](double mass) {
    const double omega = std::sqrt(k_N_m / mass), zeta = c_N_s_m / (2.0 * std::sqrt(k_N_m * mass));
    return 2.0 * (std::sqrt(1.0 + 4.0 * zeta * zeta) - 2.0 * zeta) / omega;
  };
  return std::min(mode(0.5 * m_kg), mode(2.0 * (0.5 * m_kg) / 7.0));
}

}  // namespace

TEST_CASE(
    "stiff drag and light particles, isolated, dt = 1e-7 s: the exact relaxation at every step") {
  for (const Sphere& s : {kSmallIron, kLight}) {
    const std::string name = s.name;
    CAPTURE(name);
    const double m_eff = mass_kg(s) + 0.5 * displaced_mass_kg(s);
    const double gamma = 6.0 * kPi * kOilViscosity_Pa_s * s.radius_m;
    const double tau = m_eff / gamma;
    const double inertia = 0.4 * mass_kg(s) * s.radius_m * s.radius_m;
    const double gamma_rot = 8.0 * kPi * kOilViscosity_Pa_s * std::pow(s.radius_m, 3);
    const double tau_rot = inertia / gamma_rot;
    MESSAGE(name << ": tau = " << tau << " s, tau_rot = " << tau_rot
                 << " s, dt / tau = " << kTableTimeStep_s / tau);
    CHECK(tau < 3.0 * kTableTimeStep_s);
    const double force = 1e-9, torque = 1e-18;
    using Physics = Forces<fluid::StokesDrag<>, fluid::AddedMass<>, fluid::RotationalDrag<>, Push>;
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
        spheres(s, 1, 0.0),
        kOpenBox,
        Physics{fluid::StokesDrag<>{kOil}, fluid::AddedMass<>{kOil}, fluid::RotationalDrag<>{kOil},
                Push{Vec3(force, 0, 0), Vec3(0, 0, torque)}},
        {.time_step_s = kTableTimeStep_s}};
    for (int n = 0; n < 50; ++n) {
      sim.step();
      const double t = sim.time_s();
      REQUIRE(sim.particles().velocity()[0].x() ==
              relative(force / gamma * (1.0 - std::exp(-t / tau)), 1e-12));
      REQUIRE(sim.particles().angular_velocity()[0].z() ==
              relative(torque / gamma_rot * (1.0 - std::exp(-t / tau_rot)), 1e-12));
    }
    // The position is the integral of v(t) in the kick-drift-kick quadrature: bounded by the
    // exact one and within one step's travel of it.
    const double t = sim.time_s();
    const double exact_x = force / gamma * (t - tau * (1.0 - std::exp(-t / tau)));
    CHECK(std::abs(sim.particles().position()[0].x() - exact_x) < force / gamma * kTableTimeStep_s);
  }
}

TEST_CASE(
    "stiff drag and light particles with the paper's Schiller-Naumann law: the exact terminal "
    "speed") {
  for (const Sphere& s : {kSmallIron, kLight}) {
    const std::string name = s.name;
    CAPTURE(name);
    const double force = 2e-7;  // large enough for Re ~ 1 on the light sphere
    // v_T from F = 6 pi mu a v (1 + 0.15 Re^0.687), Re = 2 a rho_f v / mu, by bisection.
    double lo = 0.0, hi = force / (6.0 * kPi * kOilViscosity_Pa_s * s.radius_m);
    for (int it = 0; it < 200; ++it) {
      const double v = 0.5 * (lo + hi);
      const double re = 2.0 * s.radius_m * kOilDensity_kg_m3 * v / kOilViscosity_Pa_s;
      (6.0 * kPi * kOilViscosity_Pa_s * s.radius_m * v * (1.0 + 0.15 * std::pow(re, 0.687)) < force
           ? lo
           : hi) = v;
    }
    const double terminal = 0.5 * (lo + hi);
    using Physics = Forces<fluid::SchillerNaumannDrag<>, fluid::AddedMass<>, Push>;
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
        spheres(s, 1, 0.0),
        kOpenBox,
        Physics{fluid::SchillerNaumannDrag<>{kOil}, fluid::AddedMass<>{kOil},
                Push{Vec3(force, 0, 0)}},
        {.time_step_s = kTableTimeStep_s}};
    double fastest = 0.0;
    for (int n = 0; n < 100; ++n) {  // 10 us: over 40 relaxation times
      sim.step();
      fastest = std::max(fastest, sim.particles().velocity()[0].x());
    }
    const double final_speed = sim.particles().velocity()[0].x();
    MESSAGE(name << ": terminal speed " << terminal << " m/s (Re = "
                 << 2.0 * s.radius_m * kOilDensity_kg_m3 * terminal / kOilViscosity_Pa_s << ")");
    CHECK(fastest <= terminal * (1.0 + 1e-6));  // no overshoot at dt > tau
    CHECK(final_speed == relative(terminal, 1e-10));
  }
}

TEST_CASE(
    "stiff drag and light particles in contact: Table 1's spring refused; an accepted spring holds "
    "the static overlap") {
  for (const Sphere& s : {kSmallIron, kLight}) {
    const std::string name = s.name;
    CAPTURE(name);
    const double m = mass_kg(s), d = 2.0 * s.radius_m;
    const double safety = SimulationOptions{}.time_step_safety;
    using Physics = Forces<contact::LinearSpringDashpot, fluid::StokesDrag<>, fluid::AddedMass<>,
                           fluid::RotationalDrag<>, Push>;
    using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;
    auto physics = [&](const contact::SpringDashpotParameters& law, double push_N) {
      return Physics{contact::LinearSpringDashpot{law}, fluid::StokesDrag<>{kOil},
                     fluid::AddedMass<>{kOil}, fluid::RotationalDrag<>{kOil},
                     Push{Vec3(push_N, 0, 0), Vec3::Zero(), true}};
    };
    // Table 1's spring: the test's limit is far below 1e-7 s, and the Simulation refuses it.
    const double table_limit = contact_limit_s(kTableStiffness_N_m, kTableDamping_N_s_m, m);
    MESSAGE(name << ", Table 1's spring: allowed dt " << safety * table_limit << " s");
    CHECK(safety * table_limit < kTableTimeStep_s);
    CHECK_THROWS_WITH_AS(Sim(spheres(s, 2, d), kOpenBox, physics(table1_contact(), 0.0),
                             {.time_step_s = kTableTimeStep_s}),
                         doctest::Contains("time_step_s"), InvalidArgument);

    // Undamped (c = 0) spring: limit 2 / omega_t, so k_max = m_t (2 safety / dt)^2.
    const double k_max = (2.0 * (0.5 * m) / 7.0) * std::pow(2.0 * safety / kTableTimeStep_s, 2);
    auto spring = [&](double k) {
      contact::SpringDashpotParameters law = table1_contact(k);
      law.normal_damping_N_s_m = 0.0;
      law.tangential_damping_N_s_m = 0.0;
      return law;
    };
    CHECK_THROWS_AS(Sim(spheres(s, 2, d), kOpenBox, physics(spring(1.001 * k_max), 0.0),
                        {.time_step_s = kTableTimeStep_s}),
                    InvalidArgument);
    const double k = 0.99 * k_max;
    MESSAGE(name << ": largest accepted stiffness " << k_max << " N/m (Table 1: 3 N/m)");
    // Pressed together by F with F / k = 2% of d: they settle at the static overlap F / k.
    const double push = k * 0.02 * d;
    Sim sim(spheres(s, 2, d), kOpenBox, physics(spring(k), push),
            {.time_step_s = kTableTimeStep_s});
    double largest = 0.0;
    // The slow relative mode relaxes at k / (gamma / 2) = 3.3e4 /s for the light pair (1 um
    // iron: 10 times faster): 0.8 ms leaves e^-26 of the initial error.
    for (int n = 0; n < 8000; ++n) {
      sim.step();
      const Particles& p = sim.particles();
      largest = std::max(largest, d - (p.position()[1] - p.position()[0]).norm());
      REQUIRE(p.velocity()[0].allFinite());
    }
    const Particles& p = sim.particles();
    const double overlap = d - (p.position()[1] - p.position()[0]).norm();
    MESSAGE(name << ": overlap " << overlap / d << " of d (static " << push / k / d << "), largest "
                 << largest / d);
    CHECK(overlap == relative(push / k, 1e-6));
    // A suddenly applied constant load overshoots at most to twice the static overlap.
    CHECK(largest <= 2.0 * push / k);
  }
}
