// The hard-case runs with the stiffness the runaway detector recommends (issue 8, hard case 1),
// shared by the three test_recommended_stiffness_*.cpp files: one file per field and law, so
// that ctest runs them as separate cases (each about 12 s in Release, 15-25x that under the
// sanitizers). The scene is the 0.03 mm column of 33 spheres of hard_cases_support.hpp.
#pragma once
#include "hard_cases_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace hard_cases {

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

inline void check_stiff_run(const StiffRun& run, const std::string& name) {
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

}  // namespace hard_cases
