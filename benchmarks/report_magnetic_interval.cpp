// Speed against error of the magnetic interval K (multiple time stepping by held forces) in the
// paper's chain-formation scene at 0.3 T: the magnetic forces are solved every K steps and held
// in between. Error: the RMS over particles and steps of |F_held - F_fresh| / RMS |F_fresh|, with
// F_fresh the fully converged solve on the same configuration, along a reference trajectory
// (K = 1) after the chains have started to form. Cost: wall time per step of the whole scene.
//
//   report_magnetic_interval [warm-up steps = 1000] [measured steps = 200]
#include "paper_physics.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  using namespace mrfluid;
  const std::uint64_t warmup = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000;
  const std::uint64_t measured = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 200;
  paper::Config config;
  config.magnetic_interval = 1;
  auto sim = paper::make_simulation(paper::Scene::chain_formation, config, fluid::StillFluid{});
  sim.run(warmup);

  // The reference trajectory and the fresh magnetic force on every configuration of it.
  const Domain& box = sim.domain();
  paper::Magnetics fresh{magnetic::paper_magnets(config.polarization_T), magnetic::LinearMagnetization{},
                         magnetic::MutualSolverParameters{.relative_tolerance = 1e-10}, paper::paper_dipole_sum(box)};
  std::vector<std::vector<Vec3>> force(measured);
  FlagBuffer flags;
  for (std::uint64_t n = 0; n < measured; ++n) {
    const Particles& p = sim.particles();
    std::vector<Vec3> f(p.size(), Vec3::Zero()), t(p.size(), Vec3::Zero()), m(p.size(), Vec3::Zero());
    FieldOutput out{f, t, m, 0.0};
    const StepContext ctx{sim.time_s(), sim.time_step_s(), sim.step_count(), &box, &flags};
    fresh.compute_field(p, box, ctx, out);
    force[n] = f;
    sim.step();
  }
  std::printf("magnetic interval K | RMS force error, held | RMS force error, extrapolated | wall time per step [us]\n");
  for (const std::uint64_t k : {1, 2, 5, 10, 20, 50}) {
    // Held: F(n) = F(a), a the last solve. Extrapolated: F(n) = F(a) + (F(a) - F(a - K)) (n - a) / K
    // (counted from the second interval on, where a previous solve exists).
    double error_sq = 0.0, norm_sq = 0.0, extrapolated_sq = 0.0, extrapolated_norm_sq = 0.0;
    for (std::uint64_t n = 0; n < measured; ++n) {
      const std::uint64_t a = n - n % k;
      const auto& held = force[a];
      for (std::size_t i = 0; i < held.size(); ++i) {
        error_sq += (held[i] - force[n][i]).squaredNorm();
        norm_sq += force[n][i].squaredNorm();
        if (a >= k) {
          const Vec3 guess = held[i] + (held[i] - force[a - k][i]) * (static_cast<double>(n - a) / static_cast<double>(k));
          extrapolated_sq += (guess - force[n][i]).squaredNorm();
          extrapolated_norm_sq += force[n][i].squaredNorm();
        }
      }
    }
    paper::Config timed = config;
    timed.magnetic_interval = k;
    auto run = paper::make_simulation(paper::Scene::chain_formation, timed, fluid::StillFluid{});
    const auto start = std::chrono::steady_clock::now();
    run.run(measured);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%19llu | %21.3e | %29.3e | %8.1f\n", static_cast<unsigned long long>(k), std::sqrt(error_sq / norm_sq),
                extrapolated_norm_sq > 0 ? std::sqrt(extrapolated_sq / extrapolated_norm_sq) : 0.0,
                1e6 * wall / static_cast<double>(measured));
  }
  return 0;
}
