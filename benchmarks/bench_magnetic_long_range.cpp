// Magnetics II: error against cost of each long-range treatment in the paper's scene (362
// spheres, a = 5 um, mu_r = 3000, in the 0.1 mm cell periodic in x and y between the 0.3 T
// magnets), with the overlap-regularised kernel.
//
// Each case first evaluates the scene once and reports, against the converged reference (the
// direct 2D Ewald sum, tolerance 1e-12, no table), the largest moment and force errors relative
// to the largest moment and force (counters moment_error, force_error) and the mean m_z over the
// isolated-sphere value alpha H_ext (mean_mz_ratio); then it times whole field-policy evaluations
// (solve + forces) warm-started after one time step of motion, as in a run. The table printed by
// Google Benchmark is the error-vs-cost table of docs/long_range_report.md.
#include <benchmark/benchmark.h>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/image_sum.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/minimum_image_sum.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;

namespace {
constexpr double kA = 5e-6;
constexpr double kL = 1e-4;
const Domain kCell{Vec3::Zero(), Vec3::Constant(kL), {true, true, false}};

/// 362 of the 8 x 8 x 6 sites of the cell, jittered by +-0.2 a (as bench_magnetic.cpp).
Particles paper_scene() {
  Particles p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.2 * kA, 0.2 * kA);
  for (Index k = 0; k < 362; ++k) {
    const Vec3 site(static_cast<double>(k % 8) + 0.5, static_cast<double>((k / 8) % 8) + 0.5,
                    static_cast<double>(k / 64) + 0.5);
    p.add({.position_m = site.cwiseProduct(Vec3(kL / 8, kL / 8, kL / 6)) +
                         Vec3(jitter(rng), jitter(rng), jitter(rng)),
           .radius_m = kA,
           .density_kg_m3 = 7870.0,
           .relative_permeability = 3000.0});
  }
  return p;
}

struct Result {
  std::vector<Vec3> force, moment;
  std::vector<Vec3> external;
};

template <class Model>
Result evaluate(Model& model, const Particles& p) {
  Result r;
  r.force.assign(p.size(), Vec3::Zero());
  r.moment.assign(p.size(), Vec3::Zero());
  std::vector<Vec3> torque(p.size(), Vec3::Zero());
  FlagBuffer flags;
  const StepContext ctx{0, 0, 0, &kCell, &flags};
  FieldOutput out{r.force, torque, r.moment, 0.0};
  model.compute_field(p, kCell, ctx, out);
  r.external.assign(model.external_field_A_m().begin(), model.external_field_A_m().end());
  return r;
}

MutualSolverParameters solver() {
  MutualSolverParameters s;
  s.solver = MutualSolver::conjugate_gradient;
  s.relative_tolerance = 1e-8;
  return s;
}

const Result& reference() {
  static const Result r = [] {
    SlabEwaldParameters direct;
    direct.table_cells_per_period = 0;
    MutualSolverParameters s = solver();
    s.relative_tolerance = 1e-12;
    MutualDipoles<CuboidMagnets, LinearMagnetization, SlabEwaldSum<VolumeAveragedDipole>> model(
        paper_magnets(0.3), LinearMagnetization{}, s, SlabEwaldSum<VolumeAveragedDipole>(direct));
    return evaluate(model, paper_scene());
  }();
  return r;
}

template <class Sum>
void long_range(benchmark::State& state, Sum sum) {
  Particles p = paper_scene();
  MutualDipoles<CuboidMagnets, LinearMagnetization, Sum> model(
      paper_magnets(0.3), LinearMagnetization{}, solver(), sum);
  const Result first = evaluate(model, p);
  const Result& ref = reference();
  double m_err = 0, f_err = 0, m_max = 0, f_max = 0, ratio = 0;
  const double alpha = sphere_polarizability_m3(kA, 3000.0);
  for (Index i = 0; i < p.size(); ++i) {
    m_err = std::max(m_err, (first.moment[i] - ref.moment[i]).norm());
    f_err = std::max(f_err, (first.force[i] - ref.force[i]).norm());
    m_max = std::max(m_max, ref.moment[i].norm());
    f_max = std::max(f_max, ref.force[i].norm());
    ratio += first.moment[i].z() / (alpha * first.external[i].z()) / static_cast<double>(p.size());
  }
  std::vector<Vec3> force(p.size()), torque(p.size()), moment(p.size());
  FlagBuffer flags;
  const StepContext ctx{0, 0, 0, &kCell, &flags};
  std::mt19937 rng(7);
  std::normal_distribution<double> step(0.0, 2e-5 * kA);  // one time step of motion
  double iterations = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    for (Vec3& x : p.position()) {
      x += Vec3(step(rng), step(rng), step(rng));
      ImageCount image = ImageCount::Zero();
      kCell.wrap(x, image);
    }
    state.ResumeTiming();
    FieldOutput out{force, torque, moment, 0.0};
    model.compute_field(p, kCell, ctx, out);
    iterations += static_cast<double>(model.last_solve().iterations);
    benchmark::DoNotOptimize(out.stored_energy_J);
  }
  state.counters["moment_error"] = m_err / m_max;
  state.counters["force_error"] = f_err / f_max;
  state.counters["mean_mz_ratio"] = ratio;
  state.counters["cg_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

using VA = VolumeAveragedDipole;

void BM_Isolated(benchmark::State& s) { long_range(s, IsolatedSum<VA>{}); }
BENCHMARK(BM_Isolated)->Unit(benchmark::kMillisecond);

void BM_MinimumImage(benchmark::State& s) {
  long_range(s, MinimumImageSum<VA>({.cutoff_m = static_cast<double>(s.range(0)) * 1e-6}));
}
BENCHMARK(BM_MinimumImage)->Arg(25)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_ImageSum(benchmark::State& s) {
  long_range(s, ImageSum<VA>({.image_radius_m = static_cast<double>(s.range(0)) * kL / 2.0,
                              .continuum_tail = s.range(1) != 0}));
}
BENCHMARK(BM_ImageSum)
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({4, 1})
    ->Args({8, 1})
    ->Args({8, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

void BM_SlabEwald(benchmark::State& s) {
  SlabEwaldParameters p;
  p.table_cells_per_period = static_cast<Index>(s.range(0));
  long_range(s, SlabEwaldSum<VA>(p));
}
BENCHMARK(BM_SlabEwald)->Arg(16)->Arg(32)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);

void BM_SlabEwaldDirect(benchmark::State& s) {
  SlabEwaldParameters p;
  p.table_cells_per_period = 0;
  p.tolerance = 1e-8;
  long_range(s, SlabEwaldSum<VA>(p));
}
BENCHMARK(BM_SlabEwaldDirect)->Unit(benchmark::kMillisecond)->Iterations(1);
}  // namespace
