// Hard case 1 (issue 8): strong fields with Table 1's soft spring (k = 3 N/m), in the reduced
// paper scene of hard_cases_support.hpp (the paper's magnets, particles, fluid and volume
// fraction; a 0.05 mm periodic column of 90 spheres, or a 0.03 mm one of 33 for the 1 ms runs).
//  - At 0.5 T and 1.0 T the runaway detector (threshold 10% of R_i + R_j, as the paper scenes)
//    fires within the first 0.1 ms naming the pair, and in error mode stops the run cleanly.
//  - Warning mode: at 0.5 T the run goes on for 0.1 ms with finite numbers and converged solves
//    (overlaps bounded by the regularised kernel); at 1.0 T the overlap reaches a radius within
//    microseconds and the contact law stops the run with its documented error, step and pair.
//  - The stiffness the detector recommends (its impact estimate, iterated over 0.05 ms windows
//    from Table 1's spring until it stays quiet at 0.8% or asks for < 10% more) with the
//    estimator's dt holds the largest overlap (pairs and walls) below 1% of a diameter over 1 ms:
//    0.5 T and 1.0 T with the linear law, 1.0 T with the saturating Frohlich-Kennelly law.
#include "hard_cases_support.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace hard_cases;

namespace {

/// Index of the particle with id `id`.
Index index_of(const Particles& p, ParticleId id) {
  for (Index i = 0; i < p.size(); ++i) {
    if (p.id()[i] == id) return i;
  }
  return p.size();
}

/// Overlap of the pair (ids) / (R_i + R_j), computed here from the positions.
double pair_overlap_fraction(const Particles& p, const Domain& box, ParticleId id_i,
                             ParticleId id_j) {
  const Index i = index_of(p, id_i), j = index_of(p, id_j);
  REQUIRE(i < p.size());
  REQUIRE(j < p.size());
  const double r = box.minimum_image(p.position()[j] - p.position()[i]).norm();
  return 1.0 - r / (p.radius()[i] + p.radius()[j]);
}

}  // namespace

TEST_CASE(
    "strong fields, Table 1's spring: the detector fires within 0.1 ms naming the pair; error mode "
    "stops cleanly") {
  for (const double polarization_T : {0.5, 1.0}) {
    CAPTURE(polarization_T);
    StrongFieldConfig c;
    c.polarization_T = polarization_T;
    c.stop_on_runaway = true;
    auto sim = make_strong_field_scene(c);
    std::string what;
    std::uint64_t stop_step = 0;
    try {
      sim.run(1000);  // 0.1 ms at Table 1's dt
    } catch (const SimulationError& e) {
      what = e.what();
      stop_step = e.step();
    }
    MESSAGE(polarization_T << " T: " << what);
    REQUIRE(what.find("runaway overlap: particles ") != std::string::npos);
    CHECK(static_cast<double>(stop_step) * c.time_step_s <= 1e-4);
    const magnetic::OverlapEvent& e = sim.forces().get<kDetectorIndex>().last_event();
    CHECK(what.find("particles " + std::to_string(e.id_i) + " and " + std::to_string(e.id_j)) !=
          std::string::npos);
    // The named pair overlaps by more than the threshold, by the test's own distance.
    CHECK(pair_overlap_fraction(sim.particles(), sim.domain(), e.id_i, e.id_j) >
          c.overlap_threshold);
    CHECK(pair_overlap_fraction(sim.particles(), sim.domain(), e.id_i, e.id_j) ==
          doctest::Approx(e.overlap_fraction).epsilon(1e-12));
    // It recommends more than Table 1's spring, and its impact estimate more than the static one.
    CHECK(e.stiffness_needed_N_m > kTableStiffness_N_m);
    CHECK(e.impact_stiffness_needed_N_m >= e.stiffness_needed_N_m);
    CHECK(all_finite(sim.particles()));
  }
}

TEST_CASE(
    "strong fields, Table 1's spring, warning mode: finite and converged at 0.5 T; at 1.0 T the "
    "contact law stops the run") {
  {
    StrongFieldConfig c;
    c.polarization_T = 0.5;
    std::vector<std::string> warnings;
    auto sim = make_strong_field_scene(c, magnetic::LinearMagnetization{},
                                       [&](const Warning& w) { warnings.push_back(w.message); });
    bool converged = true;
    double worst = 0.0;
    for (int s = 0; s < 1000; ++s) {  // 0.1 ms
      sim.step();
      converged = converged && sim.forces().get<kMagneticsIndex>().last_solve().converged;
      if (s % 10 == 9)
        worst = std::max(worst, largest_overlaps(sim.particles(), sim.domain()).pair);
    }
    MESSAGE("0.5 T, 0.1 ms in warning mode: " << warnings.size() << " warnings, largest overlap "
                                              << worst << " of R_i + R_j");
    REQUIRE(!warnings.empty());
    CHECK(warnings[0].find("runaway overlap") != std::string::npos);
    CHECK(warnings[0].find("(particles ") != std::string::npos);
    CHECK(converged);
    CHECK(all_finite(sim.particles()));
    // Bounded by the regularised kernel, whose attraction weakens inside overlap (17-18% of d in
    // the paper scene at 0.5 T, docs/paper_reproduction.md); far from a radius.
    CHECK(worst > c.overlap_threshold);
    CHECK(worst < 0.3);
  }
  {
    StrongFieldConfig c;
    c.polarization_T = 1.0;
    std::vector<std::string> warnings;
    auto sim = make_strong_field_scene(c, magnetic::LinearMagnetization{},
                                       [&](const Warning& w) { warnings.push_back(w.message); });
    std::string what;
    try {
      sim.run(1000);
    } catch (const SimulationError& e) {
      what = e.what();
      MESSAGE("1.0 T in warning mode stops at step " << e.step() << ": " << what);
      CHECK(static_cast<double>(e.step()) * c.time_step_s < 1e-4);
    }
    REQUIRE(what.find("contact overlap reached the smaller radius") != std::string::npos);
    CHECK(what.find("(particles ") != std::string::npos);
    CHECK(!warnings.empty());  // the detector warned first
    CHECK(all_finite(sim.particles()));
  }
}

namespace {

struct StiffRun {
  double stiffness_N_m = 0.0;
  double time_step_s = 0.0;
  int calibration_windows = 0;
  double worst_pair = 0.0, worst_wall = 0.0;
  bool converged = true, finite = true;
};

/// Runs `duration` with the detector at `threshold` in warning mode, polling its report after
/// every step; returns the largest impact stiffness it asked for (0: it stayed quiet) and updates
/// the run's worst overlaps. Stops early (without failing) when a kernel stops the run.
template <class Sim>
double watch(Sim& sim, double duration_s, StiffRun& run) {
  double asked = 0.0;
  const auto steps = static_cast<std::uint64_t>(std::ceil(duration_s / sim.time_step_s()));
  try {
    for (std::uint64_t s = 0; s < steps; ++s) {
      sim.step();
      const auto& report = sim.forces().template get<kMagneticsIndex>().last_solve();
      run.converged = run.converged && report.converged;
      const auto o = largest_overlaps(sim.particles(), sim.domain());
      run.worst_pair = std::max(run.worst_pair, o.pair);
      run.worst_wall = std::max(run.worst_wall, o.wall);
      asked = std::max(
          asked,
          sim.forces().template get<kDetectorIndex>().last_event().impact_stiffness_needed_N_m);
    }
  } catch (const SimulationError& e) {
    MESSAGE("window stopped: " << std::string(e.what()));
  }
  run.finite = run.finite && all_finite(sim.particles());
  return asked;
}

/// The detector's recommendation, iterated: start from Table 1's spring and dt, run 0.05 ms
/// windows (the largest overlaps happen in the first microseconds, as spheres that start close
/// snap together) with the detector at 0.8% of R_i + R_j (a margin of 20% below the 1% to be held),
/// and take the largest impact stiffness it asks for, with the dt the Simulation's estimate
/// allows for it, until a window stays quiet or asks for less than 10% more (near the threshold
/// the residual closing speeds are small and it creeps up by a few per cent a window); then run
/// 1 ms with the last stiffness.
template <class Law>
StiffRun recommended_stiffness_run(double polarization_T, Law law) {
  StrongFieldConfig c;
  c.polarization_T = polarization_T;
  c.column_width_m = 3e-5;  // 33 spheres
  c.overlap_threshold = 0.008;
  c.check_every_steps = 1;
  StiffRun run;
  auto build = [&](double stiffness_N_m) {
    c.stiffness_N_m = stiffness_N_m;
    c.time_step_s = 1e-12;  // replaced below by the estimate's dt
    auto sim = make_strong_field_scene(c, law, [](const Warning&) {});
    sim.set_time_step(stiffness_N_m == kTableStiffness_N_m ? kTableTimeStep_s
                                                           : sim.allowed_time_step_s());
    return sim;
  };
  double k = kTableStiffness_N_m;
  for (run.calibration_windows = 1; run.calibration_windows <= 8; ++run.calibration_windows) {
    StiffRun window;
    auto sim = build(k);
    const double asked = watch(sim, 5e-5, window);
    MESSAGE(polarization_T << " T window " << run.calibration_windows << ": k = " << k
                           << " N/m, dt = " << sim.time_step_s() << " s, largest overlap "
                           << window.worst_pair << ", detector asks " << asked << " N/m");
    // Quiet, or asking for less than 10% more: the recommendation has converged.
    if (asked < 1.1 * k) break;
    k = asked;
  }
  auto sim = build(k);
  run.stiffness_N_m = k;
  run.time_step_s = sim.time_step_s();
  watch(sim, 1e-3, run);
  return run;
}

void check_stiff_run(const StiffRun& run, const std::string& name) {
  MESSAGE(name << ": recommended k = " << run.stiffness_N_m << " N/m after "
               << run.calibration_windows << " windows, dt = " << run.time_step_s
               << " s; over 1 ms largest overlap " << 100 * run.worst_pair << "% (pairs), "
               << 100 * run.worst_wall << "% (walls) of a diameter");
  CHECK(run.calibration_windows <= 8);
  CHECK(run.worst_pair < 0.01);
  CHECK(run.worst_wall < 0.01);
  CHECK(run.converged);
  CHECK(run.finite);
}

}  // namespace

TEST_CASE(
    "strong fields: the recommended stiffness and the estimator's dt hold overlaps below 1% of d "
    "for 1 ms") {
  SUBCASE("0.5 T, linear law") {
    const StiffRun run = recommended_stiffness_run(0.5, magnetic::LinearMagnetization{});
    check_stiff_run(run, "0.5 T, linear");
    // The "of order 300 N/m at 0.5 T".
    CHECK(run.stiffness_N_m > 100.0);
    CHECK(run.stiffness_N_m < 3000.0);
  }
  SUBCASE("1.0 T, linear law") {
    check_stiff_run(recommended_stiffness_run(1.0, magnetic::LinearMagnetization{}),
                    "1.0 T, linear");
  }
  SUBCASE("1.0 T, saturating law (Frohlich-Kennelly, Ms = 1.36e6 A/m)") {
    check_stiff_run(recommended_stiffness_run(1.0, magnetic::FrohlichKennelly{}),
                    "1.0 T, saturating");
  }
}
