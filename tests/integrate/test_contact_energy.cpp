// Conservation through the Simulation: the energy of a frictionless elastic impact over a dt
// study, the energy ledger of frictional impacts (dashpots, slip, discarded spring energy, the
// moving wall's work), linear and angular momentum with both lever arms, the stability limit
// the contact law declares, and the time-step check with the paper's Table 1.
#include <doctest/doctest.h>

#include "test_contact_support.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

using namespace contact_test;

namespace {

using PairSim =
    Simulation<VelocityVerlet, neighbour::AllPairs, Forces<contact::LinearSpringDashpot>>;
using WallSim = Simulation<VelocityVerlet, neighbour::AllPairs, Forces<contact::PlaneWalls>>;
const Domain open_box{Vec3::Constant(-1e-3), Vec3::Constant(1e-3), {false, false, false}};

/// An oblique, spinning collision of spheres r_i and r_j: i comes from -x moving +x with a
/// tangential (y, z) component, j is hit off-centre; both spin. `phase` sets the onset in the step.
Particles oblique_pair(double r_i, double r_j, double dt, double phase) {
  const Vec3 v_i(0.08, 0.05, -0.02), v_j(-0.02, -0.01, 0.01);
  const Vec3 offset(0.0, 0.3 * r_j, 0.1 * r_j);  // impact parameter
  const double centre_distance = r_i + r_j;
  const Vec3 contact_direction =
      Vec3(std::sqrt(centre_distance * centre_distance - offset.squaredNorm()), offset[1],
           offset[2])
          .normalized();
  const double approach = (v_i - v_j).dot(contact_direction);
  Particles p;
  p.add({.position_m = Vec3::Zero(),
         .velocity_m_s = v_i,
         .angular_velocity_rad_s = Vec3(2e3, -1e3, 4e3),
         .radius_m = r_i,
         .density_kg_m3 = density});
  // Place j so that the spheres touch after (5 + phase) steps of approach (to first order).
  const Vec3 x_j =
      centre_distance * contact_direction + (5.0 + phase) * dt * approach * contact_direction;
  p.add({.position_m = x_j,
         .velocity_m_s = v_j,
         .angular_velocity_rad_s = Vec3(-3e3, 2e3, 1e3),
         .radius_m = r_j,
         .density_kg_m3 = density});
  return p;
}

Vec3 momentum(const Particles& p) {
  Vec3 total = Vec3::Zero();
  for (Index i = 0; i < p.size(); ++i) total += p.mass()[i] * p.velocity()[i];
  return total;
}
Vec3 angular_momentum(const Particles& p) {  // about the origin (non-periodic box)
  Vec3 total = Vec3::Zero();
  for (Index i = 0; i < p.size(); ++i) {
    total += p.mass()[i] * p.position()[i].cross(p.velocity()[i]) +
             p.inertia()[i] * p.angular_velocity()[i];
  }
  return total;
}

/// Runs until the pair has separated and the contact is forgotten.
template <class Sim>
void run_until_apart(Sim& sim, double gap_m) {
  bool touched = false;
  for (int step = 0; step < 100000; ++step) {
    sim.step();
    const auto x = sim.particles().position();
    const double surface_gap =
        (x[1] - x[0]).norm() - sim.particles().radius()[0] - sim.particles().radius()[1];
    if (surface_gap < 0.0) touched = true;
    if (touched && surface_gap > gap_m) return;
  }
}

}  // namespace

TEST_CASE(
    "head-on frictionless elastic impact: the energy error shrinks with dt, < 5e-4 at 1e-7 s") {
  auto law = table1();
  law.normal_damping_N_s_m = law.tangential_damping_N_s_m = 0.0;
  law.friction_coefficient = 0.0;
  constexpr double v0 = 0.1;
  const double m = sphere_mass(radius);
  const double kinetic_in = 0.25 * m * v0 * v0;  // relative motion of two equal spheres, m* = m/2
  double previous = 1.0;
  std::string table;
  for (const double dt : {2e-7, 1e-7, 5e-8, 2.5e-8, 1.25e-8}) {
    double worst = 0.0;
    for (int k = 0; k < 8; ++k) {  // onsets spread over a step
      const ImpactResult r = pair_impact(law, radius, radius, v0, dt, (k + 0.5) / 8);
      worst = std::max(worst, std::abs(r.restitution * r.restitution - 1.0));  // KE_out/KE_in - 1
    }
    std::ostringstream line;
    line << "  dt = " << dt << " s: max |dE/E| = " << worst << "\n";
    table += line.str();
    CHECK(worst < previous);
    if (dt == 1e-7) CHECK(worst < 5e-4);
    previous = worst;
  }
  // Nothing is dissipated in a frictionless elastic contact: the ledger shows the integration
  // error. Zero to rounding (exactly 0 without FMA contraction; an -march=native build leaves
  // ~1e-31 J of 1e-14 J).
  PairSim sim{oblique_pair(radius, radius, 1e-7, 0.4), open_box,
              Forces{contact::LinearSpringDashpot{law}}, SimulationOptions{.time_step_s = 1e-7}};
  run_until_apart(sim, 1e-7);
  CHECK(std::abs(sim.energy().dissipated_J) <= 1e-14 * kinetic_in);
  MESSAGE("frictionless elastic head-on impact (k = 3 N/m, 10 um spheres, v = 0.1 m/s, kinetic "
          << kinetic_in << " J), worst over onset phases:\n"
          << table);
}

TEST_CASE("frictional impacts: the energy ledger closes to the integration error") {
  constexpr double dt = 1e-7;
  std::string table;
  auto record = [&](const std::string& name, const EnergyLedger& in, const EnergyLedger& out) {
    const double closure = std::abs(out.total_J() - in.total_J()) / in.kinetic_J();
    CAPTURE(name);
    CHECK(closure < 5e-4);
    CHECK(out.dissipated_J > 0.01 * in.kinetic_J());          // the contact did dissipate
    CHECK(std::abs(out.stored_J) <= 1e-12 * in.kinetic_J());  // springs relaxed after the contact
    table += "  " + name + ": dissipated " + std::to_string(out.dissipated_J / in.kinetic_J()) +
             " E_in, boundary work " + std::to_string(out.boundary_work_J / in.kinetic_J()) +
             " E_in, |closure| " + std::to_string(closure) + " E_in\n";
  };
  for (const bool allow_tension : {false, true}) {
    for (const double phase : {0.1, 0.6}) {
      const std::string mode = std::string(allow_tension ? "tension allowed" : "no tension") +
                               ", onset phase " + std::to_string(phase);
      for (const double r_j : {radius, 5 * radius}) {
        PairSim sim{oblique_pair(radius, r_j, dt, phase), open_box,
                    Forces{contact::LinearSpringDashpot{table1(allow_tension)}},
                    SimulationOptions{.time_step_s = dt}};
        const EnergyLedger in = sim.energy();
        run_until_apart(sim, 1e-7);
        record("oblique spinning spheres R and " + std::string(r_j == radius ? "R" : "5R") + ", " +
                   mode,
               in, sim.energy());
      }
      // Sphere-wall, sliding and sticking, on the resting lower wall and on the upper wall moving
      // at 0.1 m/s along x (the shear case), which does work on the sphere.
      for (const double v_t : {0.02, 0.3}) {
        const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
        for (const bool upper : {false, true}) {
          const double z =
              upper ? 1e-4 - radius - (5 + phase) * dt * 0.1 : radius + (5 + phase) * dt * 0.1;
          Particles p;
          p.add({.position_m = Vec3(5e-5, 5e-5, z),
                 .velocity_m_s = Vec3(v_t, -0.01, upper ? 0.1 : -0.1),
                 .angular_velocity_rad_s = Vec3(1e3, 2e3, -5e2),
                 .radius_m = radius,
                 .density_kg_m3 = density});
          WallSim sim{std::move(p), box,
                      Forces{contact::PlaneWalls{table1(allow_tension), box, Vec3::Zero(),
                                                 Vec3(0.1, 0, 0)}},
                      SimulationOptions{.time_step_s = dt}};
          const EnergyLedger in = sim.energy();
          for (int step = 0; step < 200; ++step) sim.step();
          record(std::string(upper ? "moving upper wall" : "lower wall") +
                     ", v_t = " + std::to_string(v_t) + " m/s, " + mode,
                 in, sim.energy());
          if (upper) CHECK(sim.energy().boundary_work_J != 0.0);
        }
      }
    }
  }
  MESSAGE("energy ledger at dt = 1e-7 s, Table 1:\n" << table);
}

TEST_CASE(
    "momentum: linear to round-off; angular to round-off with R - delta/2, within delta |f_t| with "
    "R") {
  constexpr double dt = 1e-7;
  for (const double r_j : {radius, 5 * radius}) {
    for (const bool allow_tension : {false, true}) {
      for (const auto lever : {contact::LeverArm::contact_point, contact::LeverArm::radius}) {
        auto law = table1(allow_tension);
        law.lever_arm = lever;
        PairSim sim{oblique_pair(radius, r_j, dt, 0.3), open_box,
                    Forces{contact::LinearSpringDashpot{law}},
                    SimulationOptions{.time_step_s = dt}};
        const Particles& p = sim.particles();
        const Vec3 p0 = momentum(p), l0 = angular_momentum(p);
        const double momentum_scale = p.mass()[0] * 0.1;
        const double angular_scale = momentum_scale * (radius + r_j);
        // The paper's lever arm leaves the torque delta n x f_t per step: accumulate its bound.
        double torque_bound = 0.0, max_overlap = 0.0, tangential_impulse = 0.0;
        Vec3 predicted = Vec3::Zero();
        auto observe = [&] {
          const Vec3 r = p.position()[1] - p.position()[0];
          const Vec3 n = r.normalized();
          const double overlap = p.radius()[0] + p.radius()[1] - r.norm();
          if (sim.pairs().empty()) return;
          const Vec3 f = sim.pairs()[0].force_i_N;  // nonzero also at a release evaluation
          const Vec3 f_t = f - f.dot(n) * n;
          torque_bound += dt * std::abs(overlap) * f_t.norm();
          tangential_impulse += dt * f_t.norm();
          predicted += dt * overlap * n.cross(f_t);
          max_overlap = std::max(max_overlap, std::abs(overlap));
        };
        bool touched = false;
        for (int step = 0; step < 2000; ++step) {
          sim.step();
          observe();
          const double gap = (p.position()[1] - p.position()[0]).norm() - radius - r_j;
          touched = touched || gap < 0;
          if (touched && gap > 1e-7) break;
        }
        CHECK((momentum(p) - p0).norm() <= 1e-13 * momentum_scale);
        const Vec3 drift = angular_momentum(p) - l0;
        CAPTURE(r_j);
        CAPTURE(allow_tension);
        REQUIRE(tangential_impulse > 0.0);
        if (lever == contact::LeverArm::contact_point) {
          CHECK(drift.norm() <= 1e-12 * angular_scale);
        } else {
          // |dL/dt| = |delta n x f_t| <= delta |f_t| (docs/contact.md); in total at most
          // max(delta) x the tangential impulse, O(delta/R) of the angular impulse R J_t.
          CHECK(drift.norm() <= torque_bound * (1 + 1e-6) + 1e-12 * angular_scale);
          CHECK(torque_bound <= max_overlap * tangential_impulse * (1 + 1e-9));
          CHECK((drift - predicted).norm() <= 0.05 * predicted.norm() + 1e-12 * angular_scale);
          CHECK(drift.norm() > 1e-3 * torque_bound);  // the paper's lever arm does not conserve L
          MESSAGE("paper's lever arm R, R_j/R_i = "
                  << r_j / radius << std::string(allow_tension ? ", tension" : "")
                  << ": |dL| / (R_i J_t) = " << drift.norm() / (radius * tangential_impulse)
                  << ", max delta / R_i = " << max_overlap / radius);
        }
      }
    }
  }
}

namespace {

/// Presses a particle onto the lower wall with a constant force [N] (a one-body load: a pair
/// squeezed by fixed-direction forces would buckle, a physical instability).
struct Press {
  double force_N;
  BodyResult body_force(const Particles&, Index, const StepContext&) const {
    BodyResult r;
    r.force_N = Vec3(0, 0, -force_N);
    return r;
  }
};

/// Growth of a small oscillation of a sphere pressed onto a wall, about its equilibrium, at
/// dt = factor x the declared stability limit: the final |deviation| over the initial one.
/// normal: a 0.1% displaced overlap; tangential: a sticking contact point set sliding at 1e-6 m/s.
double growth(contact::SpringDashpotParameters law, double factor, bool tangential) {
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  const double overlap = 2e-8;
  Particles p;
  p.add({.position_m = Vec3(5e-5, 5e-5, radius - overlap * (tangential ? 1.0 : 1.001)),
         .velocity_m_s = Vec3(tangential ? 1e-6 : 0.0, 0, 0),
         .radius_m = radius,
         .density_kg_m3 = density});
  const contact::PlaneWalls walls{law, box};
  const double limit = walls.max_time_step(p);
  Simulation<VelocityVerlet, neighbour::AllPairs, Forces<contact::PlaneWalls, Press>> sim{
      std::move(p), box, Forces{walls, Press{law.normal_stiffness_N_m * overlap}},
      SimulationOptions{.time_step_s = factor * limit,
                        .on_unstable_time_step = TimeStepCheck::ignore}};
  auto deviation = [&] {
    const Particles& q = sim.particles();
    return tangential  // contact-point velocity v_x - l omega_y
               ? std::abs(q.velocity()[0][0] -
                          (radius - 0.5 * overlap) * q.angular_velocity()[0][1])
               : std::abs(q.position()[0][2] - (radius - overlap));
  };
  const double first = deviation();
  double last = first;
  for (int step = 0; step < 200 && last < 1e3 * first; ++step) {
    sim.step();
    last = deviation();
  }
  return last / first;
}

}  // namespace

TEST_CASE(
    "max_time_step is the stability limit: an oscillation decays below it and grows above it") {
  // The declared limits (spring_dashpot_time_step_s with the wall's effective masses m and
  // 2m/7, Table 1 damping) against the integrator itself, for both timings of the law.
  for (const auto timing : {contact::ContactTiming::resolved, contact::ContactTiming::plain}) {
    CAPTURE(timing == contact::ContactTiming::resolved);
    auto normal_only = table1();
    normal_only.tangential_stiffness_N_m = normal_only.tangential_damping_N_s_m = 0.0;
    normal_only.timing = timing;
    CHECK(growth(normal_only, 0.97, false) < 1e-3);
    CHECK(growth(normal_only, 1.03, false) > 100.0);
    auto sticking = table1();  // k_s = k_n: the tangential-rotational mode is the faster one
    sticking.friction_coefficient = 1e3;
    sticking.timing = timing;
    CHECK(growth(sticking, 0.97, true) < 1e-3);
    CHECK(growth(sticking, 1.03, true) > 100.0);
  }
}

TEST_CASE(
    "the paper's Table 1 at dt = 1e-7 s is accepted; 1 um spheres with k = 3 N/m are refused") {
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs,
                         Forces<contact::LinearSpringDashpot, contact::PlaneWalls>>;
  auto scene = [&](double r) {
    Particles p;
    p.add({.position_m = Vec3(2e-5, 5e-5, 5e-5), .radius_m = r, .density_kg_m3 = density});
    p.add({.position_m = Vec3(6e-5, 5e-5, 5e-5), .radius_m = r, .density_kg_m3 = density});
    return p;
  };
  const auto forces =
      Forces{contact::LinearSpringDashpot{table1()}, contact::PlaneWalls{table1(), box}};
  Sim accepted{scene(radius), box, forces, SimulationOptions{.time_step_s = 1e-7}};
  CHECK(accepted.allowed_time_step_s() >= 1e-7);
  MESSAGE("Table 1, 10 um spheres: critical dt " << accepted.critical_time_step_s()
                                                 << " s, allowed (x 0.25) "
                                                 << accepted.allowed_time_step_s() << " s");
  CHECK_THROWS_WITH_AS((Sim{scene(0.5e-6), box, forces, SimulationOptions{.time_step_s = 1e-7}}),
                       doctest::Contains("time_step_s = 1e-07"), InvalidArgument);
}

TEST_CASE("an elastic sticking contact neither dissipates nor loses energy (tangential spring)") {
  // Matched tangential and normal oscillators on a wall (k_s/k_n = 2/7 = m_t/m, no dashpots, no
  // slip): the spring stores and returns the tangential energy, the contact-point velocity is
  // reversed, and the ledger's dissipation stays at the integration error.
  auto law = table1();
  law.normal_damping_N_s_m = law.tangential_damping_N_s_m = 0.0;
  law.tangential_stiffness_N_m = 2.0 / 7.0 * k_table1;
  law.lever_arm = contact::LeverArm::radius;
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  for (const double phase : {0.2, 0.7}) {
    Particles p;
    p.add({.position_m = Vec3(5e-5, 5e-5, radius + (5 + phase) * 1e-7 * 0.1),
           .velocity_m_s = Vec3(0.1, 0, -0.1),
           .radius_m = radius,
           .density_kg_m3 = density});
    WallSim sim{std::move(p), box, Forces{contact::PlaneWalls{law, box}},
                SimulationOptions{.time_step_s = 1e-7}};
    const EnergyLedger in = sim.energy();
    for (int step = 0; step < 100; ++step) sim.step();
    const EnergyLedger out = sim.energy();
    const Particles& q = sim.particles();
    CAPTURE(phase);
    CHECK(std::abs(out.dissipated_J) <= 1e-4 * in.kinetic_J());
    CHECK(std::abs(out.kinetic_J() / in.kinetic_J() - 1) <= 1e-4);
    CHECK((q.velocity()[0][0] - radius * q.angular_velocity()[0][1]) / 0.1 ==
          doctest::Approx(-1.0).epsilon(2e-3));
    MESSAGE("elastic sticking impact, onset phase "
            << phase << ": dissipated " << out.dissipated_J / in.kinetic_J()
            << " E_in, kinetic out/in - 1 = " << out.kinetic_J() / in.kinetic_J() - 1);
  }
}
