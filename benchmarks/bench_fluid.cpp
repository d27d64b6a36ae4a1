// Fluid coupling: cost per particle of each drag law (the linear_drag hook), of rotational drag,
// of the Basset history force (per particle per step, default and larger memories), of
// lubrication (per pair, and per particle against the walls), and of whole Simulation steps with
// each fluid policy added in turn (items = particle-steps).
//
// Configurations: N spheres of a = 5 um (Table 1 iron) with velocities of a few mm/s (Re ~ 1e-2),
// between z walls 0.1 mm apart, in the paper's oil; Couette flow at U = 0.1 m/s.
#include <benchmark/benchmark.h>
#include <mrfluid/fluid/fluid.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <random>
#include <vector>

using namespace mrfluid;

namespace {

constexpr double kRadius = 5e-6;
constexpr double kBox = 1e-4;
const fluid::FluidProperties kOil{828.5, 0.01};
const fluid::CouetteFlow kCouette{{.wall_speed_m_s = 0.1, .z_lower_m = 0.0, .z_upper_m = kBox}};
const fluid::CouetteFlow kStartup{{.wall_speed_m_s = 0.1, .z_lower_m = 0.0, .z_upper_m = kBox, .develops_from_rest = true,
                                   .kinematic_viscosity_m2_s = 0.01 / 828.5, .start_time_s = 0.0}};
const Domain kSlab{Vec3::Zero(), Vec3::Constant(kBox), {true, true, false}};

Particles spheres(Index n, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> where(kRadius, kBox - kRadius), speed(-5e-3, 5e-3);
  Particles p;
  for (Index k = 0; k < n; ++k) {
    p.add({.position_m = Vec3(where(rng), where(rng), where(rng)),
           .velocity_m_s = Vec3(speed(rng), speed(rng), speed(rng)),
           .angular_velocity_rad_s = Vec3(1e2, -2e2, 3e2),
           .radius_m = kRadius,
           .density_kg_m3 = 7870.0});
  }
  return p;
}

template <class Policy>
void linear_drag_hook(benchmark::State& state, const Policy& policy) {
  const Particles p = spheres(static_cast<Index>(state.range(0)));
  const StepContext ctx{1e-4, 1e-7, 1000, &kSlab, nullptr};
  for (auto _ : state) {
    double sum = 0.0;
    for (Index i = 0; i < p.size(); ++i) {
      const LinearDrag d = policy.linear_drag(p, i, ctx);
      sum += d.translational_kg_s + d.rotational_kg_m2_s + d.fluid_velocity_m_s[0] + d.fluid_angular_velocity_rad_s[1];
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_Drag_Stokes_StillFluid(benchmark::State& s) { linear_drag_hook(s, fluid::StokesDrag<>{kOil}); }
void BM_Drag_Stokes_Couette(benchmark::State& s) { linear_drag_hook(s, fluid::StokesDrag<fluid::CouetteFlow>{kOil, kCouette}); }
void BM_Drag_Stokes_CouetteStartup(benchmark::State& s) {
  linear_drag_hook(s, fluid::StokesDrag<fluid::CouetteFlow>{kOil, kStartup});
}
void BM_Drag_SchillerNaumann_StillFluid(benchmark::State& s) { linear_drag_hook(s, fluid::SchillerNaumannDrag<>{kOil}); }
void BM_Drag_SchillerNaumann_Couette(benchmark::State& s) {
  linear_drag_hook(s, fluid::SchillerNaumannDrag<fluid::CouetteFlow>{kOil, kCouette});
}
void BM_RotationalDrag_Couette(benchmark::State& s) {
  linear_drag_hook(s, fluid::RotationalDrag<fluid::CouetteFlow>{kOil, kCouette});
}
// The Simulation's exact drag kick (integrate/relaxation.hpp) of all particles over a half step,
// translation and rotation with the drag work, one thread (items = particle-kicks). Cached: the
// gains reused (the kick before an evaluation, or after one with an unchanged Stokes drag).
// Refresh: every kick after an evaluation whose drag changed (Schiller-Naumann), i.e. the gains'
// divisions and series every time. The forces are set so that no velocity decays to subnormals.
void drag_kick(benchmark::State& state, bool refresh) {
  Particles p = spheres(static_cast<Index>(state.range(0)));
  const fluid::StokesDrag<> stokes{kOil};
  const StepContext ctx{1e-4, 1e-7, 1000, &kSlab, nullptr};
  std::vector<LinearDrag> drag(p.size());
  for (Index i = 0; i < p.size(); ++i) {
    drag[i] = stokes.linear_drag(p, i, ctx);
    p.force()[i] = Vec3(1e-9, -2e-9, 3e-9);
    p.torque()[i] = Vec3(1e-16, 2e-16, -1e-16);
  }
  detail::DragKick kick;
  double work = 0.0;
  bool flip = false;
  for (auto _ : state) {
    if (refresh) {
      kick.invalidate();
      flip = !flip;
      // every gamma changed (a multiply per particle, included in the time)
      for (auto& d : drag) d.translational_kg_s *= flip ? 1.0000001 : 1.0 / 1.0000001;
    }
    work += kick.kick<true>(p, drag, {}, 5e-8, std::size_t{1} << 40);
  }
  benchmark::DoNotOptimize(work);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_DragKick_Cached(benchmark::State& s) { drag_kick(s, false); }
void BM_DragKick_Refresh(benchmark::State& s) { drag_kick(s, true); }
BENCHMARK(BM_DragKick_Cached)->Arg(362)->Arg(100000);
BENCHMARK(BM_DragKick_Refresh)->Arg(362)->Arg(100000);

BENCHMARK(BM_Drag_Stokes_StillFluid)->Arg(1000);
BENCHMARK(BM_Drag_Stokes_Couette)->Arg(1000);
BENCHMARK(BM_Drag_Stokes_CouetteStartup)->Arg(1000);
BENCHMARK(BM_Drag_SchillerNaumann_StillFluid)->Arg(1000);
BENCHMARK(BM_Drag_SchillerNaumann_Couette)->Arg(1000);
BENCHMARK(BM_RotationalDrag_Couette)->Arg(1000);

/// One history-force evaluation per particle per iteration (one step each).
template <class History>
void history(benchmark::State& state) {
  const double dt = 1e-7;
  Particles p = spheres(static_cast<Index>(state.range(0)));
  const History policy{kOil, {.time_step_s = dt}};
  std::vector<typename History::particle_state_type> memory(p.size());
  FlagBuffer flags;
  std::uint64_t step = 0;
  for (Index i = 0; i < p.size(); ++i) {  // the first node
    benchmark::DoNotOptimize(policy.body_force(p, i, memory[i], StepContext{0.0, 0.0, step, &kSlab, &flags}));
  }
  for (auto _ : state) {
    ++step;
    const StepContext ctx{static_cast<double>(step) * dt, dt, step, &kSlab, &flags};
    Vec3 sum = Vec3::Zero();
    for (Index i = 0; i < p.size(); ++i) sum += policy.body_force(p, i, memory[i], ctx).force_N;
    p.velocity()[0][0] += 1e-9;  // the slip keeps changing
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["bytes_per_particle"] = static_cast<double>(sizeof(typename History::particle_state_type));
}
void BM_BassetHistory_W16_M24(benchmark::State& s) { history<fluid::BassetHistory<>>(s); }
void BM_BassetHistory_W64_M32(benchmark::State& s) { history<fluid::BassetHistory<fluid::StillFluid, 64, 32>>(s); }
void BM_BassetHistory_W4_M16(benchmark::State& s) { history<fluid::BassetHistory<fluid::StillFluid, 4, 16>>(s); }
BENCHMARK(BM_BassetHistory_W16_M24)->Arg(1000);
BENCHMARK(BM_BassetHistory_W64_M32)->Arg(1000);
BENCHMARK(BM_BassetHistory_W4_M16)->Arg(1000);

/// The squeeze-film kernel on prepared pair kinematics (items = pairs).
void BM_Lubrication_Pair(benchmark::State& state) {
  const fluid::Lubrication lub{kOil, {.minimum_gap_m = 0.05 * kRadius, .maximum_gap_m = 0.5 * kRadius}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> gap(0.0, 0.6 * kRadius), speed(-5e-3, 5e-3);
  std::vector<PairKinematics> pairs(static_cast<std::size_t>(state.range(0)));
  for (auto& k : pairs) {
    k.normal = Vec3(speed(rng), speed(rng), speed(rng)).normalized();
    k.overlap_m = -gap(rng);
    k.effective_radius_m = 0.5 * kRadius;
    k.velocity_i_m_s = Vec3(speed(rng), speed(rng), speed(rng));
    k.velocity_j_m_s = Vec3(speed(rng), speed(rng), speed(rng));
  }
  const StepContext ctx{0.0, 1e-7, 1, &kSlab, nullptr};
  for (auto _ : state) {
    Vec3 sum = Vec3::Zero();
    for (const auto& k : pairs) sum += lub.pair_force(k, ctx).force_i_N;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Lubrication_Pair)->Arg(1000);

void BM_WallLubrication(benchmark::State& state) {
  const fluid::WallLubrication walls{kOil, {.minimum_gap_m = 0.05 * kRadius, .maximum_gap_m = 0.5 * kRadius}};
  const Particles p = spheres(static_cast<Index>(state.range(0)));
  const StepContext ctx{0.0, 1e-7, 1, &kSlab, nullptr};
  for (auto _ : state) {
    Vec3 sum = Vec3::Zero();
    for (Index i = 0; i < p.size(); ++i) sum += walls.body_force(p, i, ctx).force_N;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_WallLubrication)->Arg(1000);

/// A body force so that the baseline step has a force pass.
struct Push {
  BodyResult body_force(const Particles&, Index, const StepContext&) const {
    BodyResult r;
    r.force_N = Vec3(1e-9, 0, 0);
    return r;
  }
};

/// Whole velocity Verlet steps of N free spheres (no pair policy, so no neighbour search).
template <class... P>
void steps(benchmark::State& state, P... policies) {
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Forces<Push, P...>>;
  Sim sim{spheres(static_cast<Index>(state.range(0))), kSlab, Forces<Push, P...>{Push{}, policies...},
          {.time_step_s = 1e-9, .on_unstable_time_step = TimeStepCheck::ignore}};
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
using Couette = fluid::CouetteFlow;
void BM_Step_NoFluid(benchmark::State& s) { steps(s); }
void BM_Step_Stokes(benchmark::State& s) { steps(s, fluid::StokesDrag<Couette>{kOil, kCouette}); }
void BM_Step_SchillerNaumann(benchmark::State& s) { steps(s, fluid::SchillerNaumannDrag<Couette>{kOil, kCouette}); }
void BM_Step_SchillerNaumann_AddedMass_Rotation(benchmark::State& s) {
  steps(s, fluid::SchillerNaumannDrag<Couette>{kOil, kCouette}, fluid::AddedMass<Couette>{kOil, kCouette},
        fluid::RotationalDrag<Couette>{kOil, kCouette});
}
void BM_Step_SchillerNaumann_AddedMass_Rotation_History(benchmark::State& s) {
  steps(s, fluid::SchillerNaumannDrag<Couette>{kOil, kCouette}, fluid::AddedMass<Couette>{kOil, kCouette},
        fluid::RotationalDrag<Couette>{kOil, kCouette}, fluid::BassetHistory<Couette>{kOil, {.time_step_s = 1e-9}, kCouette});
}
BENCHMARK(BM_Step_NoFluid)->Arg(1000);
BENCHMARK(BM_Step_Stokes)->Arg(1000);
BENCHMARK(BM_Step_SchillerNaumann)->Arg(1000);
BENCHMARK(BM_Step_SchillerNaumann_AddedMass_Rotation)->Arg(1000);
BENCHMARK(BM_Step_SchillerNaumann_AddedMass_Rotation_History)->Arg(1000);

}  // namespace
