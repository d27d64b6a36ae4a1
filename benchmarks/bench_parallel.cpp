// Threads and the magnetic hot path (docs/parallel.md): the paper's chain-formation scene at
// 0.3 T (examples/paper_physics.hpp: 362 spheres, mutual dipoles, slab Ewald with the table,
// magnetic interval K = 10), after 200 steps of warm-up, on 1 and 2 threads (the argument).
//
//   BM_MagneticEvaluation  one whole magnetic evaluation (cuboid field at the particles, prepare,
//                          warm-started CG solve, forces), alternating between the configurations
//                          10 steps apart, as a run with K = 10 sees them; counter cg_iterations
//   BM_SlabPrepare         SlabEwaldSum::prepare alone (G and grad R of every pair)
//   BM_SlabApply           one product G m (one CG iteration's matrix work)
//   BM_SlabForces          SlabEwaldSum::add_forces (pair forces from the stored gradients)
//   BM_PaperSceneSteps     whole steps of the scene (K = 10), per step
#include <benchmark/benchmark.h>

#include "../examples/paper_physics.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

#include <optional>
#include <vector>

using namespace mrfluid;

namespace {

void use_threads(benchmark::State& state) {
#if defined(_OPENMP)
  omp_set_num_threads(static_cast<int>(state.range(0)));
#else
  if (state.range(0) != 1) state.SkipWithError("built without OpenMP: one thread only");
#endif
}

struct Scene {
  paper::PaperSimulation<fluid::StillFluid> sim;
  Particles before, after;  ///< configurations 10 steps apart
};

Scene& scene() {
  static Scene s = [] {
    paper::Config c;
    auto sim = paper::make_simulation(paper::Scene::chain_formation, c, fluid::StillFluid{});
    sim.run(200);
    Particles before = sim.particles();
    sim.run(10);
    Particles after = sim.particles();
    return Scene{std::move(sim), std::move(before), std::move(after)};
  }();
  return s;
}

paper::Magnetics magnetics() {
  const Domain& box = scene().sim.domain();
  return paper::Magnetics{magnetic::paper_magnets(0.3), magnetic::LinearMagnetization{},
                          magnetic::MutualSolverParameters{}, paper::paper_dipole_sum(box)};
}

void BM_MagneticEvaluation(benchmark::State& state) {
  use_threads(state);
  Scene& s = scene();
  const Domain& box = s.sim.domain();
  paper::Magnetics model = magnetics();
  const Index n = s.before.size();
  std::vector<Vec3> f(n), t(n), m(n);
  FlagBuffer flags;
  const StepContext ctx{0.0, 1e-7, 0, &box, &flags};
  FieldOutput warm_up{f, t, m, 0.0};
  model.compute_field(s.after, box, ctx, warm_up);  // the table, and a warm start
  bool flip = false;
  double iterations = 0.0;
  for (auto _ : state) {
    std::fill(f.begin(), f.end(), Vec3::Zero());
    FieldOutput out{f, t, m, 0.0};
    model.compute_field(flip ? s.after : s.before, box, ctx, out);
    iterations += static_cast<double>(model.last_solve().iterations);
    flip = !flip;
    benchmark::DoNotOptimize(f.data());
  }
  state.counters["cg_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MagneticEvaluation)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SlabPrepare(benchmark::State& state) {
  use_threads(state);
  Scene& s = scene();
  const Domain& box = s.sim.domain();
  paper::PaperDipoleSum sum = paper::paper_dipole_sum(box);
  FlagBuffer flags;
  const StepContext ctx{0.0, 1e-7, 0, &box, &flags};
  sum.prepare(s.before, box, ctx);  // the table
  for (auto _ : state) sum.prepare(s.before, box, ctx);
}
BENCHMARK(BM_SlabPrepare)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SlabApply(benchmark::State& state) {
  use_threads(state);
  Scene& s = scene();
  const Domain& box = s.sim.domain();
  paper::PaperDipoleSum sum = paper::paper_dipole_sum(box);
  FlagBuffer flags;
  const StepContext ctx{0.0, 1e-7, 0, &box, &flags};
  sum.prepare(s.before, box, ctx);
  const auto moments = s.before.magnetic_moment();
  std::vector<Vec3> h(s.before.size());
  for (auto _ : state) {
    sum.apply(s.before, box, moments, h);
    benchmark::DoNotOptimize(h.data());
  }
}
BENCHMARK(BM_SlabApply)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_SlabForces(benchmark::State& state) {
  use_threads(state);
  Scene& s = scene();
  const Domain& box = s.sim.domain();
  paper::PaperDipoleSum sum = paper::paper_dipole_sum(box);
  FlagBuffer flags;
  const StepContext ctx{0.0, 1e-7, 0, &box, &flags};
  sum.prepare(s.before, box, ctx);
  const auto moments = s.before.magnetic_moment();
  std::vector<Vec3> f(s.before.size(), Vec3::Zero());
  for (auto _ : state) {
    benchmark::DoNotOptimize(sum.add_forces(s.before, box, moments, f, ctx));
  }
}
BENCHMARK(BM_SlabForces)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PaperSceneSteps(benchmark::State& state) {
  use_threads(state);
  auto sim = scene().sim;  // a copy, continued
  constexpr std::uint64_t steps = 20;
  for (auto _ : state) sim.run(steps);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * steps));
  state.counters["s_per_step"] = benchmark::Counter(
      static_cast<double>(state.iterations() * steps), benchmark::Counter::kIsRate |
                                                           benchmark::Counter::kInvert);
}
BENCHMARK(BM_PaperSceneSteps)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
