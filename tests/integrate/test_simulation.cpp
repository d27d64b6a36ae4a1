// The Simulation and its hooks, against closed forms: exact linear drag, added mass, Verlet order,
// the time-step check, flags turned into errors, observers, end-of-step hooks and checkpoints.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace mrfluid;
using mrfluid::test::relative;

namespace {

struct ConstantForce {
  Vec3 force_N = Vec3(1e-9, 0, 0);
  Vec3 torque_Nm = Vec3::Zero();
  BodyResult body_force(const Particles&, Index, const StepContext&) const {
    return BodyResult{force_N, torque_Nm, 0.0, 0.0, 0.0};
  }
};
struct Drag {
  double gamma_kg_s = 1e-6;
  double gamma_rot_kg_m2_s = 0.0;
  LinearDrag linear_drag(const Particles&, Index, const StepContext&) const {
    return {gamma_kg_s, gamma_rot_kg_m2_s, Vec3::Zero(), Vec3::Zero()};
  }
};
struct AddedMass {
  double added_kg = 0.0;
  double added_mass(const Particles&, Index) const { return added_kg; }
};
struct Spring {  // harmonic body force towards the origin
  double k_N_m = 1.0;
  BodyResult body_force(const Particles& p, Index i, const StepContext&) const {
    BodyResult r;
    r.force_N = -k_N_m * p.position()[i];
    r.stored_energy_J = 0.5 * k_N_m * p.position()[i].squaredNorm();
    return r;
  }
  double max_time_step(const Particles& p) const { return 2.0 / std::sqrt(k_N_m / p.mass()[0]); }
};
struct FlaggingPair {
  double interaction_gap(const Particles&) const { return 0.0; }
  PairResult pair_force(const PairKinematics& k, const StepContext& c) const {
    c.flag("test overlap [m]", k.id_i, k.id_j, k.overlap_m, Severity::error);
    return {};
  }
};
struct Exploding {
  BodyResult body_force(const Particles&, Index, const StepContext& c) const {
    BodyResult r;
    if (c.step >= 3) r.force_N = Vec3(NAN, 0, 0);
    return r;
  }
};
struct CountsSteps {
  int calls = 0;
  BodyResult body_force(const Particles&, Index, const StepContext&) const { return {}; }
  void end_step(const Particles&, const StepContext&) { ++calls; }
};
/// A field policy whose force depends on time, counting its evaluations.
struct CountingField {
  int evaluations = 0;
  void compute_field(const Particles& p, const Domain&, const StepContext& c, FieldOutput& out) {
    ++evaluations;
    for (Index i = 0; i < p.size(); ++i) out.force_N[i] += Vec3(c.time_s, 0, 0);
  }
};
/// A search that counts its updates, to show a scene without pair policies never asks for pairs.
struct CountingSearch {
  int* updates;
  bool update(const Particles&, const Domain&, double) { ++*updates; return true; }
  std::span<const neighbour::Pair> pairs() const { return {}; }
  void invalidate() {}
};

Particles one_particle(double mass_kg = 1e-12) {
  Particles p;
  p.add({.position_m = Vec3::Zero(), .radius_m = 5e-6, .mass_kg = mass_kg});
  return p;
}
const Domain open_box{Vec3::Constant(-1.0), Vec3::Constant(1.0), {true, true, true}};

}  // namespace

// Compile-time: the concepts accept the policies above and reject what is not a policy.
static_assert(BodyForce<ConstantForce> && !PairForce<ConstantForce>);
static_assert(ProvidesLinearDrag<Drag> && ForcePolicy<Drag>);
static_assert(PairForce<FlaggingPair>);
static_assert(HasEndStep<CountsSteps>);
static_assert(!ForcePolicy<int> && !ForcePolicy<Vec3>);
static_assert(neighbour::NeighbourSearch<CountingSearch>);

TEST_CASE("linear drag is integrated exactly: v(t) = (F / gamma)(1 - exp(-t / tau)), even at dt = 10 tau") {
  const double mass = 1e-12, gamma = 1e-6, force = 1e-9;
  const double tau = mass / gamma;  // 1e-6 s
  for (const double dt_over_tau : {0.01, 1.0, 10.0}) {
    using Physics = Forces<ConstantForce, Drag>;
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
        one_particle(mass), open_box, Physics{ConstantForce{}, Drag{gamma}}, {.time_step_s = dt_over_tau * tau}};
    for (int n = 0; n < 20; ++n) {
      sim.step();
      const double exact = force / gamma * (1.0 - std::exp(-sim.time_s() / tau));
      REQUIRE(sim.particles().velocity()[0][0] == relative(exact, 1e-12));
    }
  }
}

TEST_CASE("added mass enters the inertia of the exact drag update: tau = (m + m_a) / gamma") {
  const double mass = 1e-14, added = 1e-12, gamma = 1e-6, force = 1e-9;  // added mass 100 m
  using Physics = Forces<ConstantForce, Drag, AddedMass>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      one_particle(mass), open_box, Physics{ConstantForce{}, Drag{gamma}, AddedMass{added}},
      {.time_step_s = 1e-7}};
  const double tau = (mass + added) / gamma;
  sim.run(30);
  CHECK(sim.particles().velocity()[0][0] ==
        relative(force / gamma * (1.0 - std::exp(-sim.time_s() / tau)), 1e-12));
}

TEST_CASE("rotational drag relaxes the spin exactly towards T / gamma_rot") {
  const double gamma_rot = 1e-15, torque = 1e-18;
  using Physics = Forces<ConstantForce, Drag>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      one_particle(), open_box,
      Physics{ConstantForce{Vec3::Zero(), Vec3(0, 0, torque)}, Drag{0.0, gamma_rot}}, {.time_step_s = 1e-8}};
  const double tau = sim.particles().inertia()[0] / gamma_rot;
  sim.run(50);
  CHECK(sim.particles().angular_velocity()[0][2] ==
        relative(torque / gamma_rot * (1.0 - std::exp(-sim.time_s() / tau)), 1e-12));
}

TEST_CASE("the drag work tally can be turned off: the same trajectory, the ledger's drag work unknown (NaN)") {
  // A damped oscillator, m_eff = 1.5 kg, k = 1 N/m, gamma = 0.05 kg/s (tau = m_eff / gamma =
  // 30 s, about five periods): tallied, the ledger closes with the drag work; untallied, the run
  // is the same and drag_work_J is NaN, so that total_J() cannot pass for closed.
  Particles p;
  p.add({.position_m = Vec3(0.01, 0, 0), .velocity_m_s = Vec3(0, 0.02, 0), .radius_m = 1e-3, .mass_kg = 1.0});
  using Physics = Forces<Spring, Drag, AddedMass>;
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;
  const Physics physics{Spring{1.0}, Drag{0.05, 1e-3}, AddedMass{0.5}};
  Sim tallied{p, open_box, physics, {.time_step_s = 1e-3}};
  Sim untallied{p, open_box, physics, {.time_step_s = 1e-3, .tally_drag_work = false}};
  const double initial_J = tallied.energy().total_J();
  tallied.run(20000);
  untallied.run(20000);
  for (int k = 0; k < 3; ++k) {
    CHECK(untallied.particles().position()[0][k] == tallied.particles().position()[0][k]);
    CHECK(untallied.particles().velocity()[0][k] == tallied.particles().velocity()[0][k]);
  }
  // Over t = 20 s the drag took about 1 - e^{-t/tau} ~ half of the energy; its tally closes the
  // ledger to the integrator's error (omega dt ~ 1e-3).
  CHECK(tallied.energy().drag_work_J < -0.4 * initial_J);
  CHECK(std::abs(tallied.energy().total_J() - initial_J) < 1e-6 * initial_J);
  CHECK(std::isnan(untallied.energy().drag_work_J));
  CHECK(std::isnan(untallied.energy().total_J()));
  // A force set without drag has no drag work to tally: zero either way, not unknown.
  using Undamped = Forces<Spring>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Undamped> free{
      p, open_box, Undamped{Spring{1.0}}, {.time_step_s = 1e-3, .tally_drag_work = false}};
  free.run(10);
  CHECK(free.energy().drag_work_J == 0.0);
}

TEST_CASE("velocity Verlet is second order on a harmonic oscillator and conserves its energy") {
  const double mass = 1.0, k = 1.0;
  // Measured at a quarter period, where x passes through zero and the phase error shows linearly
  // (at a full period it enters quadratically and the error looks fourth order).
  auto error_at_quarter_period = [&](double dt) {
    Particles p;
    p.add({.position_m = Vec3(0.1, 0, 0), .radius_m = 0.01, .mass_kg = mass});
    using Physics = Forces<Spring>;
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{p, open_box, Physics{Spring{k}},
                                                                 {.time_step_s = dt}};
    const double quarter_period = 0.5 * constants::pi;
    const auto steps = static_cast<std::uint64_t>(std::llround(quarter_period / dt));
    const double e0 = sim.energy().total_J();
    sim.run(steps);
    const double exact = 0.1 * std::cos(sim.time_s());
    CHECK(std::abs(sim.energy().total_J() - e0) / e0 < dt * dt);
    return std::abs(sim.particles().position()[0][0] - exact);
  };
  const double e1 = error_at_quarter_period(constants::pi / 200.0);
  const double e2 = error_at_quarter_period(constants::pi / 400.0);
  const double order = std::log2(e1 / e2);
  MESSAGE("velocity Verlet position error order: " << order);
  CHECK(order == doctest::Approx(2.0).epsilon(0.05));
}

TEST_CASE("a time step above the stability estimate is refused, or warned about on request") {
  Particles p;
  p.add({.position_m = Vec3(0.1, 0, 0), .radius_m = 0.01, .mass_kg = 1.0});
  using Physics = Forces<Spring>;
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;
  // Critical dt = 2 / omega = 2 s; the default safety 0.25 allows 0.5 s.
  CHECK_NOTHROW(Sim(p, open_box, Physics{Spring{1.0}}, {.time_step_s = 0.5}));
  CHECK_THROWS_WITH_AS(Sim(p, open_box, Physics{Spring{1.0}}, {.time_step_s = 0.6}),
                       doctest::Contains("time_step_s = 0.6"), InvalidArgument);
  std::vector<std::string> warnings;
  SimulationOptions options{.time_step_s = 0.6, .on_unstable_time_step = TimeStepCheck::warn};
  options.warnings = [&](const Warning& w) { warnings.push_back(w.message); };
  Sim sim(p, open_box, Physics{Spring{1.0}}, options);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("stability estimate") != std::string::npos);
  CHECK_THROWS_AS(Sim(p, open_box, Physics{Spring{1.0}}, {.time_step_s = -1.0}), InvalidArgument);
}

TEST_CASE("a kernel's error flag stops the run with the step and both particle ids") {
  Particles p;
  p.add({.position_m = Vec3(0, 0, 0), .radius_m = 0.1, .mass_kg = 1.0});
  p.add({.position_m = Vec3(0.15, 0, 0), .radius_m = 0.1, .mass_kg = 1.0});
  using Physics = Forces<FlaggingPair>;
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;
  CHECK_THROWS_WITH_AS(Sim(p, open_box, Physics{}, {.time_step_s = 1e-3}),
                       doctest::Contains("test overlap [m] = 0.05 (particles 0, 1)"), SimulationError);
}

TEST_CASE("a diverging run stops at the step it diverges, naming the particle, never writing NaN") {
  using Physics = Forces<Exploding>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{one_particle(), open_box, Physics{},
                                                               {.time_step_s = 1e-6}};
  sim.run(2);
  try {
    sim.run(5);
    FAIL("expected a SimulationError");
  } catch (const SimulationError& e) {
    CHECK(e.step() == 3);
    CHECK(std::string(e.what()).find("non-finite force") != std::string::npos);
    CHECK(std::string(e.what()).find("particle 0") != std::string::npos);
  }
}

TEST_CASE("a particle that leaves a bounded axis is reported as tunnelling through a wall") {
  const Domain slab{Vec3::Zero(), Vec3::Constant(1.0), {true, true, false}};
  Particles p;
  p.add({.position_m = Vec3(0.5, 0.5, 0.99), .velocity_m_s = Vec3(0, 0, 1.0), .radius_m = 0.01, .mass_kg = 1.0});
  using Physics = Forces<ConstantForce>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{p, slab, Physics{ConstantForce{Vec3::Zero()}},
                                                               {.time_step_s = 1e-3}};
  CHECK_THROWS_WITH_AS(sim.run(100), doctest::Contains("tunnelled through a wall"), SimulationError);
}

TEST_CASE("observers: every(n) sees the initial state and every n-th step; end_step runs once a step") {
  using Physics = Forces<CountsSteps>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{one_particle(), open_box, Physics{},
                                                               {.time_step_s = 1e-6}};
  std::vector<std::uint64_t> seen;
  int every_step = 0;
  sim.run(10, every(4, [&](const Snapshot& s) { seen.push_back(s.step); }),
          [&](const Snapshot&) { ++every_step; });
  CHECK(seen == std::vector<std::uint64_t>{0, 4, 8});
  CHECK(every_step == 11);
  CHECK(sim.forces().get<0>().calls == 10);
  CHECK_THROWS_AS(every(0, [](const Snapshot&) {}), InvalidArgument);
}

TEST_CASE("a scene without pair policies never asks the neighbour search for pairs") {
  int updates = 0;
  using Physics = Forces<ConstantForce>;
  Simulation<VelocityVerlet, CountingSearch, Physics> sim{one_particle(), open_box, Physics{},
                                                          {.time_step_s = 1e-6}, CountingSearch{&updates}};
  sim.run(5);
  CHECK(updates == 0);
}

TEST_CASE("a checkpoint restores a run bit for bit") {
  Particles p;
  p.add({.position_m = Vec3(0.1, 0.02, 0), .velocity_m_s = Vec3(0, 0.3, 0), .radius_m = 0.01, .mass_kg = 1.0});
  using Physics = Forces<Spring, Drag>;
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;
  Sim a{p, open_box, Physics{Spring{1.0}, Drag{0.1}}, {.time_step_s = 0.01}};
  a.run(50);
  OutArchive saved;
  a.save(saved);
  a.run(50);
  Sim b{p, open_box, Physics{Spring{1.0}, Drag{0.1}}, {.time_step_s = 0.01}};
  InArchive in(saved.bytes());
  b.load(in);
  CHECK(in.at_end());
  b.run(50);
  CHECK(b.step_count() == a.step_count());
  CHECK(b.time_s() == a.time_s());
  CHECK(b.particles().position()[0] == a.particles().position()[0]);
  CHECK(b.particles().velocity()[0] == a.particles().velocity()[0]);
  CHECK(b.energy().drag_work_J == a.energy().drag_work_J);
}

TEST_CASE("a slow field policy is evaluated every K steps and its force held in between") {
  using Physics = Forces<Slow<CountingField>>;
  SimulationOptions options{.time_step_s = 1.0, .slow_interval_steps = 5};
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{one_particle(1.0), open_box, Physics{},
                                                               options};
  CHECK(sim.forces().get<0>().evaluations == 1);  // the initial evaluation
  sim.run(12);
  CHECK(sim.forces().get<0>().evaluations == 3);  // and steps 5 and 10
  CHECK(sim.particles().force()[0][0] == 10.0);   // held since step 10 (t = 10 s)
  // v = sum of the half kicks of the held forces: (0 + 0)/2 ... analytic sum of the held values
  double v = 0.0, held = 0.0;
  for (int n = 1; n <= 12; ++n) {
    v += 0.5 * held;
    if (n % 5 == 0) held = n;
    v += 0.5 * held;
  }
  CHECK(sim.particles().velocity()[0][0] == doctest::Approx(v).epsilon(1e-14));
  static_assert(time_scale_of<Slow<CountingField>>() == TimeScale::slow);
  static_assert(time_scale_of<CountingField>() == TimeScale::fast);
}

TEST_CASE("extrapolated slow forces follow a force linear in time exactly from the second interval") {
  using Physics = Forces<Slow<CountingField>>;
  SimulationOptions options{.time_step_s = 1.0, .slow_interval_steps = 5, .extrapolate_slow_forces = true};
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{one_particle(1.0), open_box, Physics{},
                                                               options};
  // F(t) = t: held until the refresh at t = 5 (nothing to extrapolate from), then on the line
  // through the last two refreshes, which is F itself.
  std::vector<double> seen, fractions;
  for (int n = 1; n <= 13; ++n) {
    sim.run(1);
    seen.push_back(sim.particles().force()[0][0]);
    fractions.push_back(sim.slow_extrapolation());
  }
  CHECK(sim.forces().get<0>().evaluations == 3);  // initial, steps 5 and 10: no extra evaluations
  for (int n = 1; n <= 5; ++n) CHECK(seen[n - 1] == doctest::Approx(n < 5 ? 0.0 : 5.0).epsilon(1e-15));
  for (int n = 6; n <= 13; ++n) CHECK(seen[n - 1] == doctest::Approx(n).epsilon(1e-14));
  CHECK(fractions[5] == doctest::Approx(0.2).epsilon(1e-15));   // step 6: 1/5 past the refresh at 5
  CHECK(fractions[9] == 0.0);                                    // step 10 is a refresh
  CHECK(fractions[12] == doctest::Approx(0.6).epsilon(1e-15));  // step 13
  CHECK(sim.applied_slow_force_N(0).x() == doctest::Approx(13.0).epsilon(1e-14));
  CHECK(sim.slow_field_force_N()[0].x() == 10.0);  // the last refresh's, as before

  // A checkpoint keeps the two refreshes: a restored run extrapolates the same way.
  OutArchive saved;
  sim.save(saved);
  sim.run(1);
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> restored{one_particle(1.0), open_box, Physics{}, options};
  InArchive in(saved.bytes());
  restored.load(in);
  CHECK(in.at_end());
  restored.run(1);
  CHECK(restored.particles().force()[0][0] == sim.particles().force()[0][0]);
  CHECK(restored.particles().velocity()[0] == sim.particles().velocity()[0]);
}
