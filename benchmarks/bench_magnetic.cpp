// Magnetics: field evaluation of the cuboid magnets, the mutual-dipole solve (dense direct up to
// N = 2000, conjugate gradients cold and warm up to N = 10,000), the force pass, and one whole
// field-policy evaluation of the paper's scene (362 spheres between the two magnets).
//
// Configurations: spheres of a = 5 um, mu_r = 3000, on a jittered simple-cubic lattice at the
// paper's volume fraction phi = 0.19 (spacing 2.80 a, jitter +-0.3 a, so no overlaps).
#include <benchmark/benchmark.h>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/mutual_solve.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;

namespace {
constexpr double kA = 5e-6;

Particles lattice(Index n, unsigned seed = 1) {
  const double spacing = kA * std::cbrt(4.0 * constants::pi / (3.0 * 0.19));
  const auto side = static_cast<Index>(std::ceil(std::cbrt(static_cast<double>(n))));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * kA, 0.3 * kA);
  Particles p;
  for (Index k = 0; k < n; ++k) {
    const Vec3 site(static_cast<double>(k % side), static_cast<double>((k / side) % side),
                    static_cast<double>(k / (side * side)));
    p.add({.position_m = spacing * site + Vec3(jitter(rng), jitter(rng), jitter(rng)),
           .radius_m = kA,
           .density_kg_m3 = 7870.0,
           .relative_permeability = 3000.0});
  }
  return p;
}

const Domain kOpen{Vec3::Constant(-1.0), Vec3::Constant(1.0), {false, false, false}};

void BM_CuboidMagnet_H(benchmark::State& state) {
  const auto magnets = paper_magnets(0.3);
  Vec3 x(1e-5, 2e-5, 3e-5);
  for (auto _ : state) {
    benchmark::DoNotOptimize(magnets[0].H(x));
    x.x() += 1e-12;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CuboidMagnet_H);

void BM_CuboidMagnet_FieldAndGradient(benchmark::State& state) {
  const auto magnets = paper_magnets(0.3);
  Vec3 x(1e-5, 2e-5, 3e-5);
  for (auto _ : state) {
    benchmark::DoNotOptimize(magnets[0].field_and_gradient(x));
    x.x() += 1e-12;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CuboidMagnet_FieldAndGradient);

/// One mutual solve of N spheres in a uniform field; arg 0: N, solver fixed per benchmark.
void mutual_solve(benchmark::State& state, MutualSolver solver, bool warm) {
  const auto n = static_cast<Index>(state.range(0));
  Particles p = lattice(n);
  const std::vector<Vec3> external(n, Vec3(0, 0, 9.3e4));
  std::vector<Vec3> moments(n), local(n), previous;
  MutualSolverParameters params;
  params.solver = solver;
  params.relative_tolerance = 1e-8;
  MutualSolve<LinearMagnetization, IsolatedSum<PointDipole>> solve;
  const LinearMagnetization law;
  const IsolatedSum<PointDipole> sum;
  if (warm) {
    solve.solve(law, sum, p, kOpen, external, {}, moments, local, params);
    previous = moments;
  }
  std::mt19937 rng(2);
  std::normal_distribution<double> step(0.0, 2e-5 * kA);  // one time step of motion
  double iterations = 0.0;
  for (auto _ : state) {
    if (warm) {
      state.PauseTiming();
      for (Vec3& x : p.position()) x += Vec3(step(rng), step(rng), step(rng));
      state.ResumeTiming();
    }
    const MutualSolveReport r =
        solve.solve(law, sum, p, kOpen, external, previous, moments, local, params);
    iterations += static_cast<double>(r.iterations);
    if (warm) previous = moments;
    benchmark::DoNotOptimize(moments.data());
  }
  state.counters["cg_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

void BM_MutualSolve_Direct(benchmark::State& state) {
  mutual_solve(state, MutualSolver::direct, false);
}
BENCHMARK(BM_MutualSolve_Direct)
    ->Arg(100)
    ->Arg(362)
    ->Arg(1000)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);

void BM_MutualSolve_CG_Cold(benchmark::State& state) {
  mutual_solve(state, MutualSolver::conjugate_gradient, false);
}
BENCHMARK(BM_MutualSolve_CG_Cold)
    ->Arg(100)
    ->Arg(362)
    ->Arg(1000)
    ->Arg(4000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);

void BM_MutualSolve_CG_Warm(benchmark::State& state) {
  mutual_solve(state, MutualSolver::conjugate_gradient, true);
}
BENCHMARK(BM_MutualSolve_CG_Warm)->Arg(362)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

/// The pair-force pass of the isolated sum (all N (N-1)/2 pairs).
void BM_ForcePass(benchmark::State& state) {
  const auto n = static_cast<Index>(state.range(0));
  const Particles p = lattice(n);
  const std::vector<Vec3> moments(n, Vec3(0, 0, 1e-10));
  std::vector<Vec3> force(n, Vec3::Zero());
  FlagBuffer flags;
  const StepContext ctx{0, 0, 0, &kOpen, &flags};
  const IsolatedSum<PointDipole> sum;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sum.add_forces(p, kOpen, moments, force, ctx));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n * (n - 1) / 2));
}
BENCHMARK(BM_ForcePass)->Arg(362)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

/// One field-matrix product (one CG iteration's main cost).
void BM_DipoleFieldApply(benchmark::State& state) {
  const auto n = static_cast<Index>(state.range(0));
  const Particles p = lattice(n);
  const std::vector<Vec3> moments(n, Vec3(0, 0, 1e-10));
  std::vector<Vec3> field(n);
  const IsolatedSum<PointDipole> sum;
  for (auto _ : state) {
    sum.apply(p, kOpen, moments, field);
    benchmark::DoNotOptimize(field.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n * (n - 1) / 2));
}
BENCHMARK(BM_DipoleFieldApply)->Arg(362)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

/// The whole field policy, paper scene: 362 spheres in the cell between the 0.3 T magnets,
/// warm-started as in a run (solve + field and gradient evaluation + forces).
void BM_PaperScene_MutualDipoles(benchmark::State& state) {
  // 362 of the 8 x 8 x 6 sites of the cell (12.5 um apart in x, y; 16.7 um in z), jittered.
  Particles p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.2 * kA, 0.2 * kA);
  for (Index k = 0; k < 362; ++k) {
    const Vec3 site(static_cast<double>(k % 8) + 0.5, static_cast<double>((k / 8) % 8) + 0.5,
                    static_cast<double>(k / 64) + 0.5);
    p.add({.position_m = site.cwiseProduct(Vec3(1e-4 / 8, 1e-4 / 8, 1e-4 / 6)) +
                         Vec3(jitter(rng), jitter(rng), jitter(rng)),
           .radius_m = kA,
           .density_kg_m3 = 7870.0,
           .relative_permeability = 3000.0});
  }
  const Domain cell{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  MutualDipoles<CuboidMagnets> model{paper_magnets(0.3)};
  std::vector<Vec3> force(p.size()), torque(p.size()), moment(p.size());
  FlagBuffer flags;
  const StepContext ctx{0, 0, 0, &cell, &flags};
  std::normal_distribution<double> step(0.0, 2e-5 * kA);  // one time step of motion
  double iterations = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    for (Vec3& x : p.position()) x += Vec3(step(rng), step(rng), step(rng));
    state.ResumeTiming();
    FieldOutput out{force, torque, moment, 0.0};
    model.compute_field(p, cell, ctx, out);
    iterations += static_cast<double>(model.last_solve().iterations);
    benchmark::DoNotOptimize(out.stored_energy_J);
  }
  state.counters["cg_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["method_direct"] = model.last_solve().method == MutualSolver::direct ? 1.0 : 0.0;
}
BENCHMARK(BM_PaperScene_MutualDipoles)->Unit(benchmark::kMillisecond);
}  // namespace
