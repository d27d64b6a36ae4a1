// The paper's scene (examples/paper_physics.hpp) over its early window, against what physics
// independent of the code predicts: random bonds have z alignment 1/2, field-aligned chains
// approach 1; induced dipoles attract head to tail, so clusters grow; the approach speed of
// induced dipoles scales with H^2, so the mean speed rises with the polarization.
#include <doctest/doctest.h>

#include "../../examples/paper_physics.hpp"

#include <mrfluid/analysis/snapshot_analysis.hpp>

namespace {

struct EarlyWindow {
  double alignment_start, alignment_end;
  double cluster_size_start, cluster_size_end;
  double mean_speed_end;
};

EarlyWindow run_still(double polarization_T, std::uint64_t steps) {
  paper::Config c;
  c.polarization_T = polarization_T;
  auto sim = paper::make_simulation(paper::Scene::chain_formation, c, mrfluid::fluid::StillFluid{});
  const auto a0 = mrfluid::analysis::analyse_snapshot(sim.snapshot());
  sim.run(steps);
  const auto a1 = mrfluid::analysis::analyse_snapshot(sim.snapshot());
  return {a0.orientation.z_alignment, a1.orientation.z_alignment, a0.clusters.mean_cluster_size(),
          a1.clusters.mean_cluster_size(), a1.mean_speed_m_s};
}

}  // namespace

TEST_CASE("paper scene, 0.3 T: chains along z form within the first 50 us") {
  const EarlyWindow w = run_still(0.3, 500);
  MESSAGE("z alignment " << w.alignment_start << " -> " << w.alignment_end << ", mean cluster size "
                         << w.cluster_size_start << " -> " << w.cluster_size_end);
  // Random placement: bonds isotropic, <|cos|> = 1/2 (within sampling noise of ~50 bonds).
  CHECK(w.alignment_start == doctest::Approx(0.5).epsilon(0.2));
  CHECK(w.alignment_end > 0.6);
  CHECK(w.cluster_size_end > 2.0 * w.cluster_size_start);
}

TEST_CASE("paper scene: particles move faster early on at higher polarization") {
  // (At 0.5 T Table 1's spring does not hold the contacts: overlaps reach a radius within ~10 us,
  // which the contact law reports as an error; tests/integrate covers that case separately.)
  const EarlyWindow weak = run_still(0.1, 100);
  const EarlyWindow strong = run_still(0.3, 100);
  MESSAGE("mean speed after 10 us: " << weak.mean_speed_end << " m/s at 0.1 T, " << strong.mean_speed_end
                                     << " m/s at 0.3 T");
  // Induced moments scale with H, forces with H^2: 9x in the overdamped limit; inertia and the
  // contacts make it less, but it must be several times larger.
  CHECK(strong.mean_speed_end > 3.0 * weak.mean_speed_end);
}
