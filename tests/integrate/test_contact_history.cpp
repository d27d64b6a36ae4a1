// The tangential history in a running Simulation: it survives neighbour rebuilds (AllPairs
// rebuilds every step; a Verlet list rarely) and a pair crossing a periodic boundary, and is
// erased when the pair separates; the sign convention; the force balance of a dense packing.
#include <doctest/doctest.h>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/neighbour/cell_list.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include "test_contact_support.hpp"

#include <cmath>
#include <vector>

using namespace contact_test;

namespace {

using Verlet = neighbour::VerletList<neighbour::CellList>;

/// Matched tangential and normal oscillators for a pair of equal spheres: m_t = (2/7) m*, so
/// k_s = (2/7) k_n and c_s = (2/7) c_n give k_s/m_t = k_n/m* and c_s/m_t = c_n/m*; in sticking
/// the contact point's tangential velocity is then reversed and scaled by -e_n (lever R).
contact::SpringDashpotParameters matched_law() {
  auto law = table1();
  law.tangential_stiffness_N_m = 2.0 / 7.0 * k_table1;
  law.tangential_damping_N_s_m = 2.0 / 7.0 * c_table1;
  law.lever_arm = contact::LeverArm::radius;
  return law;
}

constexpr double v_n = 0.1;        // m/s, approach speed
constexpr double v_ct = 0.1;       // m/s, tangential contact-point speed (ratio 1: sticking)
constexpr double dt = 2e-8;        // s, t_c / 115
constexpr double lead = 5.3 * dt;  // s of approach before the contact

/// Head-on centres, i spinning about z so that its contact point slides along +y at v_ct.
/// `x0` is i's centre, `drift` a common velocity of both spheres.
Particles sticking_pair(const Vec3& x0, const Vec3& drift) {
  Particles p;
  p.add({.position_m = x0,
         .velocity_m_s = drift + Vec3(0.5 * v_n, 0, 0),
         .angular_velocity_rad_s = Vec3(0, 0, v_ct / radius),
         .radius_m = radius,
         .density_kg_m3 = density});
  p.add({.position_m = x0 + Vec3(2 * radius + v_n * lead, 0, 0),
         .velocity_m_s = drift - Vec3(0.5 * v_n, 0, 0),
         .radius_m = radius,
         .density_kg_m3 = density});
  return p;
}

/// i's contact point relative to j's along y (lever R), from the state.
double tangential_contact_velocity(const Particles& p) {
  const Vec3 n = Vec3::UnitX();  // centres stay (nearly) on x
  const Vec3 v = p.velocity()[0] - p.velocity()[1] + p.angular_velocity()[0].cross(radius * n) +
                 p.angular_velocity()[1].cross(radius * n);
  return v[1];
}

struct PairRun {
  Vec3 v_i, v_j, w_i, w_j;
  Vec3 history_mid;  ///< the tangential displacement in mid-contact
  bool erased_after = false;
  int states_seen_touching = 0;
};

template <class Search>
PairRun run_sticking(const Domain& box, const Vec3& x0, const Vec3& drift, Search search) {
  Simulation<VelocityVerlet, Search, Forces<contact::LinearSpringDashpot>> sim{
      sticking_pair(x0, drift), box, Forces{contact::LinearSpringDashpot{matched_law()}},
      SimulationOptions{.time_step_s = dt}, std::move(search)};
  PairRun run;
  const int mid_step = static_cast<int>(std::lround((lead + 1.15e-6) / dt));
  bool erased = true;
  for (int step = 1; step <= 400; ++step) {
    sim.step();
    const auto& states = sim.template pair_states<0>();
    const auto records = sim.pairs();
    for (std::size_t k = 0; k < records.size(); ++k) {
      if (states[k].touching) ++run.states_seen_touching;
      if (step == mid_step) run.history_mid = states[k].tangential_displacement_m;
      // Once the spheres are apart (after the contact), a listed pair has a default history.
      const Vec3 r = box.minimum_image(sim.particles().position()[records[k].j] -
                                       sim.particles().position()[records[k].i]);
      if (step > mid_step && r.norm() > 2 * radius) {
        erased = erased && !states[k].touching && states[k].tangential_displacement_m.norm() == 0.0;
      }
    }
  }
  const Particles& p = sim.particles();
  run.v_i = p.velocity()[0];
  run.v_j = p.velocity()[1];
  run.w_i = p.angular_velocity()[0];
  run.w_j = p.angular_velocity()[1];
  run.erased_after = erased;
  return run;
}

}  // namespace

TEST_CASE("sticking pair: the history survives neighbour rebuilds and the contact point reverses") {
  const Domain box{Vec3::Constant(-1e-3), Vec3::Constant(1e-3), {false, false, false}};
  const double e_n = closed_form(k_table1, c_table1, sphere_mass(radius) / 2, false).restitution;
  // AllPairs rebuilds the candidate list (and merges the states) at every step.
  const PairRun all = run_sticking(box, Vec3::Zero(), Vec3::Zero(), neighbour::AllPairs{});
  Particles after;
  after.add({.velocity_m_s = all.v_i,
             .angular_velocity_rad_s = all.w_i,
             .radius_m = radius,
             .density_kg_m3 = density});
  after.add({.velocity_m_s = all.v_j,
             .angular_velocity_rad_s = all.w_j,
             .radius_m = radius,
             .density_kg_m3 = density});
  const double ratio = tangential_contact_velocity(after) / v_ct;
  MESSAGE("matched oscillators, sticking: v_ct'/v_ct = " << ratio << ", -e_n = " << -e_n);
  CHECK(ratio == doctest::Approx(-e_n).epsilon(0.01));
  CHECK(all.states_seen_touching > 50);
  CHECK(all.history_mid.norm() > 0.0);
  CHECK(all.erased_after);
  // A Verlet list keeps its pair slots for many steps: the same trajectory.
  const PairRun verlet = run_sticking(box, Vec3::Zero(), Vec3::Zero(), Verlet{0.5 * radius});
  CHECK((verlet.v_i - all.v_i).norm() <= 1e-12 * v_n);
  CHECK((verlet.w_i - all.w_i).norm() * radius <= 1e-12 * v_n);
  CHECK((verlet.history_mid - all.history_mid).norm() <= 1e-12 * all.history_mid.norm());
  CHECK(verlet.erased_after);
}

TEST_CASE("the history survives the pair crossing a periodic boundary (same as away from it)") {
  const double length = 1e-4;
  const Domain box{Vec3::Zero(), Vec3::Constant(length), {true, true, false}};
  const Vec3 drift(1.0, 0.3, 0.0);  // m/s: i's centre crosses x = L in mid-contact
  const Vec3 at_boundary(length - 1.5e-6, length - 0.2e-6, 5e-5);
  const Vec3 inside(0.5 * length, 0.5 * length, 5e-5);
  for (int search = 0; search < 2; ++search) {
    CAPTURE(search);
    const PairRun crossing = search == 0
                                 ? run_sticking(box, at_boundary, drift, neighbour::AllPairs{})
                                 : run_sticking(box, at_boundary, drift, Verlet{0.5 * radius});
    const PairRun reference = search == 0 ? run_sticking(box, inside, drift, neighbour::AllPairs{})
                                          : run_sticking(box, inside, drift, Verlet{0.5 * radius});
    REQUIRE(reference.history_mid.norm() > 0.0);
    CHECK((crossing.history_mid - reference.history_mid).norm() <=
          1e-8 * reference.history_mid.norm());
    CHECK((crossing.v_i - reference.v_i).norm() <= 1e-8 * v_n);
    CHECK((crossing.v_j - reference.v_j).norm() <= 1e-8 * v_n);
    CHECK((crossing.w_i - reference.w_i).norm() * radius <= 1e-8 * v_n);
    CHECK(crossing.erased_after);
  }
}

TEST_CASE("two overlapping spheres at rest are pushed apart (sign convention)") {
  const Domain box{Vec3::Constant(-1e-3), Vec3::Constant(1e-3), {false, false, false}};
  const Vec3 n = Vec3(1, -2, 0.5).normalized();
  Particles p;
  p.add({.position_m = Vec3::Zero(), .radius_m = radius, .density_kg_m3 = density});
  p.add({.position_m = (3 * radius - 5e-8) * n, .radius_m = 2 * radius, .density_kg_m3 = density});
  Simulation<VelocityVerlet, neighbour::AllPairs, Forces<contact::LinearSpringDashpot>> sim{
      std::move(p), box, Forces{contact::LinearSpringDashpot{table1()}},
      SimulationOptions{.time_step_s = 1e-8}};
  sim.step();
  CHECK(sim.particles().velocity()[0].dot(n) < 0.0);
  CHECK(sim.particles().velocity()[1].dot(n) > 0.0);
  CHECK(sim.pairs()[0].force_i_N.dot(n) < 0.0);
}

TEST_CASE("random dense periodic packing: the contact forces sum to zero every step") {
  const double length = 7e-5;
  const Domain box{Vec3::Zero(), Vec3::Constant(length), {true, true, true}};
  Random rng(2025);
  std::vector<double> radii(220);
  for (double& r : radii) r = rng.uniform(4e-6, 6e-6);
  // Sequential addition of spheres 10% smaller, then the true radii: many overlapping contacts.
  std::vector<double> shrunk = radii;
  for (double& r : shrunk) r /= 1.1;
  const std::vector<Vec3> centres = random_packing(box, shrunk, RandomPackingOptions{.seed = 7});
  Particles p;
  double volume = 0.0;
  for (std::size_t k = 0; k < radii.size(); ++k) {
    const Vec3 v(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
    const Vec3 w(rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4));
    p.add({.position_m = centres[k],
           .velocity_m_s = v,
           .angular_velocity_rad_s = w,
           .radius_m = radii[k],
           .density_kg_m3 = density});
    volume += 4.0 / 3.0 * constants::pi * std::pow(radii[k], 3);
  }
  Simulation<VelocityVerlet, neighbour::AllPairs, Forces<contact::LinearSpringDashpot>> sim{
      std::move(p), box, Forces{contact::LinearSpringDashpot{table1()}},
      SimulationOptions{.time_step_s = 5e-8}};
  double worst = 0.0;
  int contacts = 0;
  const EnergyLedger start = sim.energy();
  auto verlet_energy_term = [](const Particles& q, double h) {
    double sum = 0.0;
    for (Index i = 0; i < q.size(); ++i)
      sum += h * h * q.force()[i].squaredNorm() / (8 * q.mass()[i]);
    return sum;
  };
  const double start_verlet_term = verlet_energy_term(sim.particles(), 5e-8);
  for (int step = 0; step < 300; ++step) {
    sim.step();
    Vec3 total = Vec3::Zero();
    double magnitude = 0.0;
    for (const Vec3& f : sim.particles().force()) {
      total += f;
      magnitude += f.norm();
    }
    REQUIRE(magnitude > 0.0);
    worst = std::max(worst, total.norm() / magnitude);
    for (const auto& record : sim.pairs()) contacts += record.force_i_N.norm() > 0.0 ? 1 : 0;
  }
  // Many contacts opening, closing, clipped and grazing: the ledger still closes, up to the
  // velocity Verlet term (h^2/8m) |F|^2 of the forces acting at the start and at the end.
  const EnergyLedger end = sim.energy();
  const double verlet_term = verlet_energy_term(sim.particles(), 5e-8) - start_verlet_term;
  const double closure = std::abs(end.total_J() - verlet_term - start.total_J()) / start.total_J();
  MESSAGE("packing fraction " << volume / box.volume() << ", " << contacts / 300.0
                              << " contacts per step; worst |sum F| / sum |F| = " << worst
                              << "; energy ledger closure " << closure << " of the initial energy, "
                              << end.dissipated_J / start.total_J() << " dissipated");
  CHECK(closure < 1e-4);
  CHECK(contacts > 300 * 40);
  CHECK(worst <= 1e-14);
}

TEST_CASE("a checkpoint in mid-contact restores the histories: the run continues bit for bit") {
  // Pair and wall histories (pair_state_type, particle_state_type) travel with Simulation::save.
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  auto scene = [&] {
    Particles p;
    p.add({.position_m = Vec3(5e-5, 5e-5, radius + 3e-8),
           .velocity_m_s = Vec3(0.05, 0.0, -0.1),
           .angular_velocity_rad_s = Vec3(0, 0, 2e4),
           .radius_m = radius,
           .density_kg_m3 = density});
    p.add({.position_m = Vec3(5e-5 + 2 * radius + 1e-8, 5e-5, radius + 2e-7),
           .velocity_m_s = Vec3(-0.05, 0.01, -0.1),
           .radius_m = radius,
           .density_kg_m3 = density});
    return p;
  };
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs,
                         Forces<contact::LinearSpringDashpot, contact::PlaneWalls>>;
  const auto forces =
      Forces{contact::LinearSpringDashpot{table1()}, contact::PlaneWalls{table1(), box}};
  Sim straight{scene(), box, forces, SimulationOptions{.time_step_s = 1e-7}};
  Sim interrupted{scene(), box, forces, SimulationOptions{.time_step_s = 1e-7}};
  for (int step = 0; step < 12; ++step) interrupted.step();
  REQUIRE(interrupted.pair_states<0>()[0].touching);
  REQUIRE(interrupted.particle_states<1>()[0].history[contact::PlaneWalls::lower].touching);
  OutArchive archive;
  interrupted.save(archive);
  Sim resumed{scene(), box, forces, SimulationOptions{.time_step_s = 1e-7}};
  InArchive in(archive.bytes());
  resumed.load(in);
  for (int step = 0; step < 60; ++step) {
    straight.step();
    if (step >= 12) resumed.step();
  }
  for (Index i = 0; i < 2; ++i) {
    CHECK(resumed.particles().position()[i] == straight.particles().position()[i]);
    CHECK(resumed.particles().velocity()[i] == straight.particles().velocity()[i]);
    CHECK(resumed.particles().angular_velocity()[i] == straight.particles().angular_velocity()[i]);
  }
  CHECK(resumed.energy().dissipated_J == straight.energy().dissipated_J);
}
