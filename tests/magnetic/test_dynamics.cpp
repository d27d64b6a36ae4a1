// The magnetic models inside a Simulation: a lone sphere in the paper's magnets, two spheres
// released head to tail under Stokes drag (with inertia against an independent ODE integration,
// without against the overdamped closed form of PHYSICS.md), composition with a contact spring,
// and a failed solve stopping the run.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/integrate/forces.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/fixed_induced_dipoles.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include "dipole_test_support.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using mrfluid::test::relative;

namespace {
constexpr double kPi = constants::pi;
constexpr double kMu0 = constants::mu0;
constexpr double kA = 5e-6;          // radius [m] (Table 1: d = 10 um)
constexpr double kDensity = 7870.0;  // carbonyl iron [kg/m^3]
constexpr double kViscosity = 0.01;  // mineral oil [Pa s]
constexpr double kMuR = 3000.0;
const double kBeta = (kMuR - 1) / (kMuR + 2);
const double kAlpha = 4 * kPi * kA * kA * kA * kBeta;

/// Test-local Stokes drag through the linear-drag hook: gamma = 6 pi mu a, still fluid.
struct StokesDrag {
  double viscosity_Pa_s = kViscosity;
  [[nodiscard]] LinearDrag linear_drag(const Particles& p, Index i, const StepContext&) const {
    const double a = p.radius()[i];
    return LinearDrag{6 * kPi * viscosity_Pa_s * a, 8 * kPi * viscosity_Pa_s * a * a * a,
                      Vec3::Zero(), Vec3::Zero()};
  }
};

/// Test-local linear repulsive contact spring, F_i = -k delta n_ij while overlapping.
struct ContactSpring {
  double stiffness_N_m = 3.0;  // Table 1
  [[nodiscard]] double interaction_gap(const Particles&) const { return 0.0; }
  [[nodiscard]] PairResult pair_force(const PairKinematics& k, const StepContext&) const {
    PairResult r;
    if (k.overlap_m > 0) {
      r.force_i_N = -stiffness_N_m * k.overlap_m * k.normal;
      r.stored_energy_J = 0.5 * stiffness_N_m * k.overlap_m * k.overlap_m;
    }
    return r;
  }
};

const Domain kBox{Vec3::Constant(-2e-4), Vec3::Constant(2e-4), {false, false, false}};

Particles pair_along_z(double r0, double mass_kg = 0.0) {
  Particles p;
  p.add({.position_m = Vec3(0, 0, -0.5 * r0),
         .radius_m = kA,
         .density_kg_m3 = kDensity,
         .mass_kg = mass_kg,
         .relative_permeability = kMuR});
  p.add({.position_m = Vec3(0, 0, 0.5 * r0),
         .radius_m = kA,
         .density_kg_m3 = kDensity,
         .mass_kg = mass_kg,
         .relative_permeability = kMuR});
  return p;
}

/// Attraction [N] of a coaxial equal pair of mutual dipoles at distance r in H0 (PHYSICS.md).
double mutual_attraction(double r, double h0) {
  const double m = kAlpha * h0 / (1 - 2 * kBeta * std::pow(kA / r, 3));
  return 3 * kMu0 * m * m / (2 * kPi * std::pow(r, 4));
}
}  // namespace

TEST_CASE(
    "a lone sphere in the paper's magnets is pulled to the nearer wall with F = mu0 (m . grad) H") {
  for (double polarization : {0.1, 0.3, 0.5}) {
    const auto magnets = paper_magnets(polarization);
    const Domain cell{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
    for (const Vec3& x : {Vec3(5e-5, 5e-5, 2e-5), Vec3(3e-5, 7e-5, 2.5e-5), Vec3(5e-5, 5e-5, 8e-5),
                          Vec3(6e-5, 4e-5, 9e-5), Vec3(1e-5, 9e-5, 6e-6)}) {
      Particles p;
      p.add({.position_m = x,
             .radius_m = kA,
             .density_kg_m3 = kDensity,
             .relative_permeability = kMuR});
      MutualDipoles<CuboidMagnets> model{magnets};
      std::vector<Vec3> force(1, Vec3::Zero()), torque(1, Vec3::Zero()), moment(1, Vec3::Zero());
      FlagBuffer flags;
      FieldOutput out{force, torque, moment, 0.0};
      model.compute_field(p, cell, StepContext{0, 0, 0, &cell, &flags}, out);
      // Independent: grad H by central differences of the field, m = alpha H.
      const double step = 1e-9;
      Mat3 grad;
      for (int j = 0; j < 3; ++j) {
        const Vec3 e = step * Vec3::Unit(j);
        grad.col(j) = (magnets.H(x + e) - magnets.H(x - e)) / (2 * step);
      }
      const Vec3 m = kAlpha * magnets.H(x);
      const Vec3 expected = kMu0 * grad * m;
      CAPTURE(x.transpose());
      CHECK((moment[0] - m).norm() <= 1e-14 * m.norm());
      CHECK((force[0] - expected).norm() <= 1e-6 * expected.norm());
      const bool lower_nearer = x.z() < 5e-5;
      CHECK((lower_nearer ? force[0].z() < 0 : force[0].z() > 0));
      CHECK(std::abs(force[0].z()) > std::abs(force[0].x()));
    }
  }
}

TEST_CASE("two spheres head to tail under drag and inertia meet when an independent ODE says") {
  const double h0 = 5e4, r0 = 4 * kA, dt = 1e-8;
  Particles p = pair_along_z(r0);
  const double mass = p.mass()[0], gamma = 6 * kPi * kViscosity * kA;
  using Physics = Forces<MutualDipoles<UniformField>, StokesDrag>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, kBox, Physics{MutualDipoles<UniformField>{UniformField(Vec3(0, 0, h0))}, StokesDrag{}},
      SimulationOptions{.time_step_s = dt}};
  const double t_sim = test_support::time_to_contact(sim, 100000);
  REQUIRE(t_sim > 0);

  // Relative coordinate: m d^2r/dt^2 = -2 F(r) - gamma dr/dt, by RK4 with a step of dt/20.
  auto rhs = [&](const std::array<double, 2>& s) {
    return std::array<double, 2>{s[1], (-2 * mutual_attraction(s[0], h0) - gamma * s[1]) / mass};
  };
  std::array<double, 2> s{r0, 0.0};
  double t = 0.0;
  const double h = dt / 20;
  while (true) {
    auto add = [](const std::array<double, 2>& a, const std::array<double, 2>& b, double c) {
      return std::array<double, 2>{a[0] + c * b[0], a[1] + c * b[1]};
    };
    const auto k1 = rhs(s), k2 = rhs(add(s, k1, h / 2)), k3 = rhs(add(s, k2, h / 2)),
               k4 = rhs(add(s, k3, h));
    const std::array<double, 2> next{s[0] + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                                     s[1] + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])};
    if (next[0] <= 2 * kA) {
      t += h * (s[0] - 2 * kA) / (s[0] - next[0]);
      break;
    }
    s = next;
    t += h;
  }
  MESSAGE("contact: simulation " << t_sim << " s, ODE " << t << " s, relative difference "
                                 << (t_sim - t) / t);
  CHECK(t_sim == relative(t, 1e-6));
  // The overdamped limit of the same model would be noticeably different: inertia matters here.
  CHECK(mass / gamma > 0.03 * t);
  // Momentum: the two spheres move symmetrically.
  CHECK((sim.particles().velocity()[0] + sim.particles().velocity()[1]).norm() <=
        1e-9 * sim.particles().velocity()[0].norm());
}

TEST_CASE(
    "overdamped fixed dipoles head to tail meet at t = mu (r0^5/a^5 - 32) / (40 mu0 beta^2 H0^2)") {
  const double h0 = 5e4, r0 = 4 * kA;
  const double closed_form =
      kViscosity * (std::pow(r0 / kA, 5) - 32) / (40 * kMu0 * kBeta * kBeta * h0 * h0);
  // Negligible inertia: m / gamma = 1e-22 / 9.4e-7 s, far below dt; the exact exponential kick
  // then sets v = F / gamma each step.
  Particles p = pair_along_z(r0, 1e-22);
  using Physics = Forces<FixedInducedDipoles<UniformField>, StokesDrag>;
  const double dt = closed_form / 4e4;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, kBox,
      Physics{FixedInducedDipoles<UniformField>{UniformField(Vec3(0, 0, h0))}, StokesDrag{}},
      SimulationOptions{.time_step_s = dt}};
  const double t_sim = test_support::time_to_contact(sim, 100000);
  MESSAGE("contact: simulation " << t_sim << " s, closed form " << closed_form
                                 << " s, relative difference "
                                 << (t_sim - closed_form) / closed_form);
  CHECK(t_sim == relative(closed_form, 1e-4));  // first order in dt: 2.5e-5
}

TEST_CASE(
    "magnetics composes with a contact law and drag: a touching pair settles at k delta = F_mag") {
  const double h0 = 2e4, stiffness = 3.0;
  Particles p = pair_along_z(2.2 * kA);
  using Physics = Forces<ContactSpring, MutualDipoles<UniformField>, StokesDrag>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, kBox,
      Physics{ContactSpring{stiffness}, MutualDipoles<UniformField>{UniformField(Vec3(0, 0, h0))},
              StokesDrag{}},
      SimulationOptions{.time_step_s = 1e-8}};
  sim.run(30000);
  const double r = (sim.particles().position()[1] - sim.particles().position()[0]).norm();
  // Independent static balance: k (2a - r) = F_mag(r), by bisection on r in [1.9 a, 2 a].
  double lo = 1.9 * kA, hi = 2 * kA;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (stiffness * (2 * kA - mid) > mutual_attraction(mid, h0) ? lo : hi) = mid;
  }
  const double overlap_ref = 2 * kA - 0.5 * (lo + hi);
  MESSAGE("settled overlap " << 2 * kA - r << " m, balance " << overlap_ref << " m");
  CHECK(2 * kA - r == relative(overlap_ref, 1e-6));
  CHECK(sim.particles().velocity()[0].norm() < 1e-9);
  // The magnetic energy is in the ledger: U = -(mu0/2) sum m . H0, plus the spring's.
  const double m = sim.particles().magnetic_moment()[0].z();
  CHECK(
      sim.energy().stored_J ==
      relative(-kMu0 * m * h0 + 0.5 * stiffness * overlap_ref * overlap_ref, 1e-6));
}

TEST_CASE("a mutual solve that does not converge stops the simulation with an error saying so") {
  Particles p;
  for (int k = 0; k < 20; ++k) {
    p.add({.position_m = Vec3(2.3 * kA * (k % 5), 2.3 * kA * (k / 5), 0),
           .radius_m = kA,
           .density_kg_m3 = kDensity,
           .relative_permeability = kMuR});
  }
  MutualSolverParameters params;
  params.solver = MutualSolver::conjugate_gradient;
  params.max_iterations = 1;
  using Physics = Forces<MutualDipoles<UniformField>>;
  auto build = [&] {
    return Simulation<VelocityVerlet, neighbour::AllPairs, Physics>{
        p, kBox, Physics{MutualDipoles<UniformField>{UniformField(Vec3(1e4, 0, 5e4)), {}, params}},
        SimulationOptions{.time_step_s = 1e-8}};
  };
  CHECK_THROWS_WITH_AS(build(), doctest::Contains("did not converge"), SimulationError);
}
