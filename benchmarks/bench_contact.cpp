// DEM contact (contact/linear_spring_dashpot.hpp, Table 1 law):
//
//   BM_ContactPairKernel:  one pair_force evaluation of an oblique, sliding, spinning contact with
//                          its history; items = evaluations
//   BM_ContactPairLoop:    the law over every candidate pair of a dense random packing
//                          (pay_only/contact_scene.hpp: iron spheres, diameters 8-12 um, packing
//                          fraction 0.36, about half a contact per sphere), the kinematics built per pair as the
//                          Simulation's pair loop does, forces and torques accumulated;
//                          items = candidate pairs
//   BM_ContactStep:        a whole velocity Verlet step of that packing through the Simulation
//                          (Verlet list with a 1 um skin); items = particles
#include "pay_only/contact_scene.hpp"

#include <benchmark/benchmark.h>

#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/core/random.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/cell_list.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <cmath>
#include <vector>

namespace {

using namespace mrfluid;

contact::LinearSpringDashpot table1() {
  return contact::LinearSpringDashpot{{.normal_stiffness_N_m = 3.0,
                                       .normal_damping_N_s_m = 1e-6,
                                       .tangential_stiffness_N_m = 3.0,
                                       .tangential_damping_N_s_m = 1e-6,
                                       .friction_coefficient = 0.5}};
}

void BM_ContactPairKernel(benchmark::State& state) {
  const auto law = table1();
  Particles p;
  const Vec3 n = Vec3(0.6, 0.0, 0.8);
  const double r = 5e-6, overlap = 5e-8;
  p.add({.position_m = Vec3::Zero(),
         .velocity_m_s = Vec3(0.05, 0.02, 0.0),
         .angular_velocity_rad_s = Vec3(1e3, -2e3, 3e3),
         .radius_m = r,
         .density_kg_m3 = 7870});
  p.add({.position_m = (2 * r - overlap) * n,
         .velocity_m_s = Vec3(-0.03, 0.04, 0.01),
         .angular_velocity_rad_s = Vec3(-5e2, 1e3, 2e3),
         .radius_m = r,
         .density_kg_m3 = 7870});
  PairKinematics k;
  k.i = 0;
  k.j = 1;
  k.id_j = 1;
  k.separation_m = p.position()[1];
  k.distance_m = k.separation_m.norm();
  k.normal = k.separation_m / k.distance_m;
  k.radius_i_m = k.radius_j_m = r;
  k.overlap_m = 2 * r - k.distance_m;
  k.velocity_i_m_s = p.velocity()[0];
  k.velocity_j_m_s = p.velocity()[1];
  k.angular_velocity_i_rad_s = p.angular_velocity()[0];
  k.angular_velocity_j_rad_s = p.angular_velocity()[1];
  k.effective_radius_m = r / 2;
  k.effective_mass_kg = p.mass()[0] / 2;
  k.particles = &p;
  FlagBuffer flags;
  StepContext ctx;
  ctx.dt_s = 1e-7;
  ctx.flags = &flags;
  contact::ContactHistory history;
  for (auto _ : state) {
    benchmark::DoNotOptimize(k);
    PairResult result = law.pair_force(k, history, ctx);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ContactPairKernel);

void BM_ContactPairLoop(benchmark::State& state) {
  const auto law = table1();
  pay_only::Scene scene = pay_only::contact_scene(static_cast<std::size_t>(state.range(0)));
  const Particles& p = scene.particles;
  neighbour::CellList cells;
  cells.update(p, scene.domain, law.interaction_gap(p));
  const auto pairs = cells.pairs();
  std::vector<contact::ContactHistory> histories(pairs.size());
  std::vector<Vec3> force(p.size(), Vec3::Zero()), torque(p.size(), Vec3::Zero());
  FlagBuffer flags;
  StepContext ctx;
  ctx.dt_s = 1e-7;
  ctx.flags = &flags;
  for (auto _ : state) {
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const Index i = pairs[q].i, j = pairs[q].j;
      const PairKinematics k = pay_only::pair_kinematics(p, scene.domain, i, j);
      const PairResult result = law.pair_force(k, histories[q], ctx);
      force[i] += result.force_i_N;
      force[j] -= result.force_i_N;
      torque[i] += result.torque_i_Nm;
      torque[j] += result.torque_j_Nm;
    }
    benchmark::DoNotOptimize(force.data());
    benchmark::DoNotOptimize(torque.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pairs.size()));
  state.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_ContactPairLoop)->Arg(1000)->Arg(4000);

void BM_ContactStep(benchmark::State& state) {
  pay_only::Scene scene = pay_only::contact_scene(static_cast<std::size_t>(state.range(0)));
  const std::size_t n = scene.particles.size();
  using Search = neighbour::VerletList<neighbour::CellList>;
  Simulation<VelocityVerlet, Search, Forces<contact::LinearSpringDashpot>> sim{
      std::move(scene.particles), scene.domain, Forces{table1()},
      SimulationOptions{.time_step_s = 5e-8}, Search{1e-6}};
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}
BENCHMARK(BM_ContactStep)->Arg(1000)->Arg(4000);

}  // namespace
