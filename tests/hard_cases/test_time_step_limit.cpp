// Hard case 4 (issue 8): the time step at, just below and above the stability estimate, and the
// estimate against the time step at which a run actually blows up (bisected here).
// Systems: Table 1's contact law (k = 3 N/m, c = 1e-6 N s/m, mu = 0.5) on the paper's 10 um iron
// spheres, no fluid (the exact drag would only add damping):
//  - a pair pulled together by a constant central force at its static overlap, given a small
//    relative tangential velocity (normal and tangential-rotational modes, the estimator's own
//    model);
//  - a 3x3x3 simple-cubic crystal in a periodic box compressed to 98% of the contact distance
//    (81 persistent contacts, 6 per sphere), with small pseudo-random velocities and spins.
// Both start at their static balance, so a stable run's kinetic energy stays below its initial
// value (dissipative contacts); a run "blows up" when its kinetic energy exceeds 100 times the
// initial one within 3000 steps (an unstable mode growing; Coulomb sliding caps it later), or a
// kernel stops it.
#include "approx.hpp"
#include "hard_cases_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace hard_cases;

namespace {

/// A constant central attraction F [N] between touching spheres, along n_ij (a fixed-direction
/// push would buckle the pair once it turns).
struct Attraction {
  double force_N = 0.0;
  double interaction_gap(const Particles&) const { return 0.0; }
  PairResult pair_force(const PairKinematics& k, const StepContext&) const {
    PairResult r;
    r.force_i_N = force_N * k.normal;
    return r;
  }
};

using PairPhysics = Forces<contact::LinearSpringDashpot, Attraction>;
using CrystalPhysics = Forces<contact::LinearSpringDashpot>;
template <class Physics>
using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;

constexpr double kDiameter_m = 2.0 * kRadius_m;
const Domain kOpenBox{Vec3::Constant(-1e-3), Vec3::Constant(1e-3), {false, false, false}};

/// Velocities +-u along y and equal spins 2.5 u / R about z: zero angular momentum (orbital
/// -m d u, spins 2 (2/5) m R^2 omega), so no rigid rotation keeps kinetic energy, and a relative
/// tangential velocity of 7u at the contact point excites the tangential-rotational mode.
Particles pressed_pair(double overlap_m) {
  const double u = 1e-4;
  const Vec3 spin(0, 0, 2.5 * u / kRadius_m);
  Particles p;
  p.add({.position_m = Vec3::Zero(),
         .velocity_m_s = Vec3(0, u, 0),
         .angular_velocity_rad_s = spin,
         .radius_m = kRadius_m,
         .density_kg_m3 = kIronDensity_kg_m3});
  p.add({.position_m = Vec3(kDiameter_m - overlap_m, 0, 0),
         .velocity_m_s = Vec3(0, -u, 0),
         .angular_velocity_rad_s = spin,
         .radius_m = kRadius_m,
         .density_kg_m3 = kIronDensity_kg_m3});
  return p;
}

constexpr double kCrystalSpacing_m = 0.98 * kDiameter_m;
const Domain kCrystalBox{Vec3::Zero(), Vec3::Constant(3.0 * kCrystalSpacing_m), {true, true, true}};

Particles crystal() {
  Particles p;
  std::uint64_t state = 12345;  // a small LCG: reproducible perturbations on every platform
  auto next = [&]() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
  };
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        p.add({.position_m = kCrystalSpacing_m * Vec3(i + 0.5, j + 0.5, k + 0.5),
               .velocity_m_s = 1e-4 * Vec3(next(), next(), next()),
               .angular_velocity_rad_s = 10.0 * Vec3(next(), next(), next()),
               .radius_m = kRadius_m,
               .density_kg_m3 = kIronDensity_kg_m3});
      }
  return p;
}

double kinetic_J(const Particles& p) {
  double e = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    e += 0.5 * p.mass()[i] * p.velocity()[i].squaredNorm() +
         0.5 * p.inertia()[i] * p.angular_velocity()[i].squaredNorm();
  }
  return e;
}

/// True when the run at dt blows up (see the file comment).
template <class Physics>
bool blows_up(const Particles& start, const Domain& box, const Physics& physics, double dt_s) {
  SimulationOptions options{.time_step_s = dt_s, .on_unstable_time_step = TimeStepCheck::ignore};
  try {
    Sim<Physics> sim{start, box, physics, options};
    const double start_J = kinetic_J(sim.particles());
    for (int n = 1; n <= 3000; ++n) {
      sim.step();
      if (!(kinetic_J(sim.particles()) < 100.0 * start_J)) return true;
    }
    return false;
  } catch (const SimulationError&) {
    return true;
  }
}

/// The smallest dt [s] at which the run blows up, bisected in [lo, hi] to 1e-4 relative.
template <class Physics>
double blow_up_time_step_s(const Particles& start, const Domain& box, const Physics& physics,
                           double lo, double hi) {
  REQUIRE_FALSE(blows_up(start, box, physics, lo));
  REQUIRE(blows_up(start, box, physics, hi));
  while (hi - lo > 1e-4 * hi) {
    const double mid = 0.5 * (lo + hi);
    (blows_up(start, box, physics, mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

TEST_CASE(
    "time step: the estimate against the dt at which a pressed pair and a compressed crystal blow "
    "up") {
  const contact::LinearSpringDashpot law{table1_contact()};
  const double overlap = 0.02 * kDiameter_m;
  const PairPhysics pair_physics{law, Attraction{kTableStiffness_N_m * overlap}};
  const Particles pair = pressed_pair(overlap);
  const double critical =
      Sim<PairPhysics>(pair, kOpenBox, pair_physics, {.time_step_s = 1e-9}).critical_time_step_s();
  const double allowed = SimulationOptions{}.time_step_safety * critical;

  const double pair_limit =
      blow_up_time_step_s(pair, kOpenBox, pair_physics, 0.5 * critical, 2.0 * critical);
  MESSAGE("pressed pair: estimate " << critical << " s (allowed " << allowed
                                    << " s), blows up from " << pair_limit
                                    << " s = " << pair_limit / critical << " of the estimate");
  // The pair is the estimator's own model (the tangential-rotational mode binds): the estimate is
  // the limit, on the safe side, to within the slow growth just above it (a few per cent).
  CHECK(pair_limit >= critical);
  CHECK(pair_limit < 1.1 * critical);

  const CrystalPhysics crystal_physics{law};
  const Particles lattice = crystal();
  const double crystal_limit =
      blow_up_time_step_s(lattice, kCrystalBox, crystal_physics, 0.1 * critical, 2.0 * critical);
  MESSAGE("3x3x3 crystal, 6 contacts per sphere: blows up from "
          << crystal_limit << " s = " << crystal_limit / critical << " of the estimate, "
          << crystal_limit / allowed << " of the allowed dt");
  // Many contacts per sphere raise the highest frequency above the single contact's, so the
  // estimate itself is not safe for a packing; the allowed dt (safety 0.25) is, with a margin.
  CHECK(crystal_limit < critical);
  CHECK(crystal_limit > 0.3 * critical);
  CHECK(crystal_limit > 1.2 * allowed);
}

TEST_CASE(
    "time step at, just below and just above the allowed dt: runs, runs, refused / warned / "
    "ignored") {
  const CrystalPhysics physics{contact::LinearSpringDashpot{table1_contact()}};
  const Particles lattice = crystal();
  const double allowed = Sim<CrystalPhysics>(lattice, kCrystalBox, physics, {.time_step_s = 1e-9})
                             .allowed_time_step_s();
  CHECK(allowed ==
        mrfluid::test::relative(1.10523e-7, 1e-5));  // docs/contact.md: Table 1 allows 1.105e-7 s
  for (const double factor : {1.0, 0.999}) {
    Sim<CrystalPhysics> sim{lattice, kCrystalBox, physics, {.time_step_s = factor * allowed}};
    const double e0 = kinetic_J(sim.particles());
    sim.run(3000);
    CHECK(kinetic_J(sim.particles()) < 2.0 * e0);  // dissipative contacts: no growth
  }
  const double above = 1.001 * allowed;
  const std::string names_value =
      "SimulationOptions::time_step_s = " + mrfluid::detail::format_value(above);
  const std::string names_range = "<= " + mrfluid::detail::format_value(allowed) + " s";
  CHECK_THROWS_WITH_AS(Sim<CrystalPhysics>(lattice, kCrystalBox, physics, {.time_step_s = above}),
                       doctest::Contains(names_value.c_str()), InvalidArgument);
  CHECK_THROWS_WITH_AS(Sim<CrystalPhysics>(lattice, kCrystalBox, physics, {.time_step_s = above}),
                       doctest::Contains(names_range.c_str()), InvalidArgument);
  std::vector<std::string> warnings;
  SimulationOptions warn{.time_step_s = above, .on_unstable_time_step = TimeStepCheck::warn};
  warn.warnings = [&](const Warning& w) { warnings.push_back(w.message); };
  Sim<CrystalPhysics> warned{lattice, kCrystalBox, physics, warn};
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("exceeds the stability estimate") != std::string::npos);
  CHECK(warned.time_step_s() == above);
  SimulationOptions ignore{.time_step_s = above, .on_unstable_time_step = TimeStepCheck::ignore};
  ignore.warnings = [&](const Warning& w) { warnings.push_back(w.message); };
  Sim<CrystalPhysics> ignored{lattice, kCrystalBox, physics, ignore};
  CHECK(warnings.size() == 1);
  // Changing dt on a running simulation is checked the same way, and a refused dt is not taken.
  Sim<CrystalPhysics> running{lattice, kCrystalBox, physics, {.time_step_s = allowed}};
  running.run(10);
  CHECK_THROWS_AS(running.set_time_step(above), InvalidArgument);
  CHECK(running.time_step_s() == allowed);
}
