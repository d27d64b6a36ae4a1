// Hard case 1 (issue 8): strong fields with Table 1's soft spring (k = 3 N/m), in the reduced
// paper scene of hard_cases_support.hpp (the paper's magnets, particles, fluid and volume
// fraction; a 0.05 mm periodic column of 90 spheres, or a 0.03 mm one of 33 for the 1 ms runs).
//  - At 0.5 T and 1.0 T the runaway detector (threshold 10% of R_i + R_j, as the paper scenes)
//    fires within the first 0.1 ms naming the pair, and in error mode stops the run cleanly.
//  - Warning mode: at 0.5 T the run goes on for 0.1 ms with finite numbers and converged solves
//    (overlaps bounded by the regularised kernel); at 1.0 T the overlap reaches a radius within
//    microseconds and the contact law stops the run with its documented error, step and pair.
//  - The stiffness the detector recommends holding overlaps below 1% of a diameter over 1 ms is
//    tested in test_recommended_stiffness_*.cpp (recommended_stiffness.hpp).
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
