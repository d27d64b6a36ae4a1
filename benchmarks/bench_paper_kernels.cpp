// The magnetic kernels of the paper scene's default treatment, with items per second: 362 spheres
// placed as paper::paper_particles (seed 1) in the 0.1 mm cell, periodic in x and y, the paper's
// magnets at 0.3 T, SlabEwaldSum<VolumeAveragedDipole> with its 64-cell table (the default).
//
//   BM_Paper_SlabPrepare        prepare: the dense interaction matrix G and the stored gradients
//                               of every pair (one table lookup each); items = pairs
//   BM_Paper_SlabApply          one product G m (the main cost of one solver iteration);
//                               items = pairs. Both alternate two sets of moments: the dense
//                               matrix returns its last product for the same moments.
//   BM_Paper_SlabForcePass      the pair forces from the stored gradients and the energy (a
//                               product G m); items = pairs
//   BM_Paper_SlabMotionField    the first-order field of the particles' motion from the stored
//                               gradients (NearFieldUpdate's far_motion); items = pairs
//   BM_Paper_SlabForcesAndMotionField  both in one pass (the update's products with far_forces
//                               and far_motion); items = pairs
//   BM_Paper_SolverIteration    one conjugate-gradient iteration of the mutual solve (the solve
//                               capped at one iteration, from the previous moments); items =
//                               particles
//   BM_Paper_FieldSources       the magnets' field and gradient at every particle; items = particles
//   BM_Paper_FieldSourcesTabulated/<h [nm]>  the same from magnetic::TabulatedField sampled
//                               every h over the centres' reach (z from half a radius above
//                               the lower wall to half a radius below the upper); counters: the
//                               largest error of H and of grad H over the particles against the
//                               closed form, each relative to the largest magnitude, and the
//                               table's size
//   BM_Paper_NearFieldUpdate    one step of magnetic::NearFieldUpdate between solves (reach
//                               [um], sweeps, far-field interval L): the near pairs' kernels, the
//                               moment sweeps and the force changes, with L = 1 also the far field
//                               of the moments' change (a product with the dense G and a loop over
//                               the sweep pairs) every step; items = near pairs
#include "paper_physics.hpp"

#include <benchmark/benchmark.h>

#include <mrfluid/magnetic/mutual_solve.hpp>
#include <mrfluid/magnetic/near_field_update.hpp>
#include <mrfluid/magnetic/tabulated_field.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using namespace mrfluid;
using Sum = paper::PaperDipoleSum;

struct PaperKernels {
  Domain cell = paper::paper_domain();
  Particles particles = paper::paper_particles(cell, 1);
  magnetic::CuboidMagnets magnets = magnetic::paper_magnets(0.3);
  std::vector<Vec3> external, moments, local;
  FlagBuffer flags;
  StepContext ctx{0, 1e-7, 0, &cell, &flags};
  Sum sum;

  PaperKernels() {
    const Index n = particles.size();
    external.resize(n);
    for (Index i = 0; i < n; ++i) external[i] = magnetic::field_and_gradient(magnets, particles.position()[i]).H_A_m;
    moments.assign(n, Vec3::Zero());
    local.assign(n, Vec3::Zero());
    sum.prepare(particles, cell, ctx);
    magnetic::MutualSolve<magnetic::LinearMagnetization, Sum> solve;
    solve.solve(magnetic::LinearMagnetization{}, sum, particles, cell, external, {}, moments, local,
                magnetic::MutualSolverParameters{});
  }
  [[nodiscard]] std::int64_t pairs() const {
    const auto n = static_cast<std::int64_t>(particles.size());
    return n * (n - 1) / 2;
  }
};

PaperKernels& kernels() {
  static PaperKernels k;
  return k;
}

void BM_Paper_SlabPrepare(benchmark::State& state) {
  auto& k = kernels();
  for (auto _ : state) {
    k.sum.prepare(k.particles, k.cell, k.ctx);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * k.pairs());
}
BENCHMARK(BM_Paper_SlabPrepare)->Unit(benchmark::kMillisecond);

/// The solved moments and the same 0.1% larger, alternated: the dense matrix keeps its last
/// product and returns it for the same moments, which would time a copy.
const std::vector<Vec3>& alternating_moments(PaperKernels& k, std::int64_t iteration) {
  static const std::vector<Vec3> scaled = [&] {
    std::vector<Vec3> m = k.moments;
    for (Vec3& v : m) v *= 1.001;
    return m;
  }();
  return iteration % 2 == 0 ? k.moments : scaled;
}

void BM_Paper_SlabApply(benchmark::State& state) {
  auto& k = kernels();
  std::vector<Vec3> field(k.particles.size());
  std::int64_t iteration = 0;
  for (auto _ : state) {
    k.sum.apply(k.particles, k.cell, alternating_moments(k, iteration++), field);
    benchmark::DoNotOptimize(field.data());
  }
  state.SetItemsProcessed(state.iterations() * k.pairs());
}
BENCHMARK(BM_Paper_SlabApply)->Unit(benchmark::kMicrosecond);

void BM_Paper_SlabForcePass(benchmark::State& state) {
  auto& k = kernels();
  std::vector<Vec3> force(k.particles.size(), Vec3::Zero());
  std::int64_t iteration = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(k.sum.add_forces(k.particles, k.cell, alternating_moments(k, iteration++), force, k.ctx));
  }
  state.SetItemsProcessed(state.iterations() * k.pairs());
}
BENCHMARK(BM_Paper_SlabForcePass)->Unit(benchmark::kMillisecond);

void BM_Paper_SlabMotionField(benchmark::State& state) {
  auto& k = kernels();
  // Displacements of 0.1% of a radius in a fixed pattern; the cost does not depend on them.
  std::vector<Vec3> displacement(k.particles.size()), field(k.particles.size(), Vec3::Zero());
  for (Index i = 0; i < displacement.size(); ++i) {
    displacement[i] = 5e-9 * Vec3(std::sin(1.0 * i), std::cos(2.0 * i), std::sin(3.0 * i));
  }
  for (auto _ : state) {
    k.sum.add_motion_field(k.particles, k.cell, displacement, k.moments, field);
    benchmark::DoNotOptimize(field.data());
  }
  state.SetItemsProcessed(state.iterations() * k.pairs());
}
BENCHMARK(BM_Paper_SlabMotionField)->Unit(benchmark::kMillisecond);

void BM_Paper_SlabForcesAndMotionField(benchmark::State& state) {
  auto& k = kernels();
  std::vector<Vec3> displacement(k.particles.size()), field(k.particles.size(), Vec3::Zero()), force = field;
  for (Index i = 0; i < displacement.size(); ++i) {
    displacement[i] = 5e-9 * Vec3(std::sin(1.0 * i), std::cos(2.0 * i), std::sin(3.0 * i));
  }
  for (auto _ : state) {
    k.sum.add_forces_and_motion_field(k.particles, k.cell, k.moments, displacement, force, field, k.ctx);
    benchmark::DoNotOptimize(field.data());
  }
  state.SetItemsProcessed(state.iterations() * k.pairs());
}
BENCHMARK(BM_Paper_SlabForcesAndMotionField)->Unit(benchmark::kMillisecond);

void BM_Paper_SolverIteration(benchmark::State& state) {
  auto& k = kernels();
  magnetic::MutualSolve<magnetic::LinearMagnetization, Sum> solve;
  magnetic::MutualSolverParameters one;
  one.solver = magnetic::MutualSolver::conjugate_gradient;
  one.relative_tolerance = 1e-15;
  one.max_iterations = 1;
  std::vector<Vec3> moments = k.moments, local = k.local;
  const std::vector<Vec3> start = k.moments;
  // Perturbed start so the iteration has work: 1% off the solved moments.
  std::vector<Vec3> previous = start;
  for (Vec3& m : previous) m *= 1.01;
  double iterations = 0;
  for (auto _ : state) {
    const auto r = solve.solve(magnetic::LinearMagnetization{}, k.sum, k.particles, k.cell, k.external, previous, moments,
                               local, one);
    iterations += static_cast<double>(r.iterations);
    benchmark::DoNotOptimize(moments.data());
  }
  state.counters["cg_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(k.particles.size()));
}
BENCHMARK(BM_Paper_SolverIteration)->Unit(benchmark::kMicrosecond);

void BM_Paper_FieldSources(benchmark::State& state) {
  auto& k = kernels();
  for (auto _ : state) {
    for (Index i = 0; i < k.particles.size(); ++i) {
      benchmark::DoNotOptimize(magnetic::field_and_gradient(k.magnets, k.particles.position()[i]));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(k.particles.size()));
}
BENCHMARK(BM_Paper_FieldSources)->Unit(benchmark::kMicrosecond);

void BM_Paper_FieldSourcesTabulated(benchmark::State& state) {
  auto& k = kernels();
  const double spacing_m = static_cast<double>(state.range(0)) * 1e-9;
  const double half_radius_m = 0.5 * k.particles.radius()[0];
  const magnetic::TabulatedField table = magnetic::TabulatedField::sample(
      k.magnets, Vec3(0, 0, half_radius_m), Vec3(1e-4, 1e-4, 1e-4 - half_radius_m), spacing_m);
  double field_error = 0, field_scale = 0, gradient_error = 0, gradient_scale = 0;
  for (const Vec3& x : k.particles.position()) {
    const magnetic::FieldAndGradient exact = magnetic::field_and_gradient(k.magnets, x);
    const magnetic::FieldAndGradient t = table.field_and_gradient(x);
    field_error = std::max(field_error, (t.H_A_m - exact.H_A_m).norm());
    field_scale = std::max(field_scale, exact.H_A_m.norm());
    gradient_error = std::max(gradient_error, (t.grad_H_A_m2 - exact.grad_H_A_m2).norm());
    gradient_scale = std::max(gradient_scale, exact.grad_H_A_m2.norm());
  }
  for (auto _ : state) {
    for (Index i = 0; i < k.particles.size(); ++i) {
      benchmark::DoNotOptimize(table.field_and_gradient(k.particles.position()[i]));
    }
  }
  state.counters["H_error"] = field_error / field_scale;
  state.counters["gradH_error"] = gradient_error / gradient_scale;
  state.counters["table_KiB"] = static_cast<double>(table.memory_bytes()) / 1024.0;
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(k.particles.size()));
}
BENCHMARK(BM_Paper_FieldSourcesTabulated)->Arg(10000)->Arg(5000)->Arg(2500)->Arg(1250)->Unit(benchmark::kMicrosecond);

void BM_Paper_NearFieldUpdate(benchmark::State& state) {
  auto& k = kernels();
  Particles p = k.particles;
  std::copy(k.moments.begin(), k.moments.end(), p.magnetic_moment().begin());
  magnetic::NearFieldUpdate<magnetic::CuboidMagnets, magnetic::VolumeAveragedDipole> update{
      {.reach_gap_m = static_cast<double>(state.range(0)) * 1e-6,
       .moment_sweeps = static_cast<int>(state.range(1)),
       .far_field_interval_steps = static_cast<int>(state.range(2))},
      k.magnets};
  // What a Simulation hands the update: the slow MutualDipoles, here only its Sum.
  struct Slow {
    Sum* s;
    [[nodiscard]] Sum& sum() { return *s; }
  } slow{&k.sum};
  update.follow_slow(slow);
  std::vector<Vec3> f(p.size(), Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  StepContext refresh = k.ctx;
  refresh.slow_refresh = true;
  update.compute_field(p, k.cell, refresh, out);
  StepContext between = k.ctx;
  between.slow_refresh = false;
  for (auto _ : state) {
    update.follow_slow(slow);
    update.compute_field(p, k.cell, between, out);
    benchmark::DoNotOptimize(f.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(update.near_pairs().size()));
  state.counters["near_pairs"] = static_cast<double>(update.near_pairs().size());
}
BENCHMARK(BM_Paper_NearFieldUpdate)
    ->Args({5, 2, 0})
    ->Args({10, 4, 0})
    ->Args({20, 2, 0})
    ->Args({20, 2, 1})
    ->Args({20, 8, 0})
    ->Args({40, 8, 0})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
