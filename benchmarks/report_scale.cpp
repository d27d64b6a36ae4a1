// Scale (issue 7, target 3): contact and short-range cost per particle-step and memory from 1e3
// to 1e6 particles, one core. The scene: polydisperse iron spheres (radii uniform in 4-6 um,
// 7870 kg/m^3) on a jittered simple-cubic lattice in a fully periodic box at packing fraction
// 0.36 (spacing 11.5 um, so the larger neighbours overlap: a contact-rich packing like
// pay_only/contact_scene.hpp, whose random sequential placement is too slow beyond 1e4),
// random velocities (+-0.05 m/s) and spins; Table 1's spring-dashpot with history; velocity
// Verlet at dt = 5e-8 s; Verlet list with a 1 um skin.
// Every size runs the same number of steps, so the contact population is statistically the same.
// Memory: resident set growth while the scene is built and run (/proc/self/statm), per particle.
// Storage order (the rows of each N): `placed`, the lattice's row-major order (x fastest);
// `shuffled`, a random permutation of it (what random placement gives); `morton` and `cells`,
// the shuffled particles reordered by neighbour::morton_order or neighbour::cell_order on cells
// of the list's reach before the Simulation is built; `resorted`, the shuffled particles put in
// cell_order by the running Simulation (Simulation::reorder, what
// SimulationOptions::sort_interval_steps does) after its warm-up. For `resorted` the last column
// is the CPU time of that one sort (the order, the permutation of every per-slot state) and of
// the step after it, whose neighbour list is rebuilt, per particle: what a sort costs, to set
// against its gain. `random_ids` and `random_ids_by_slot`: the lattice's sites added in a random
// order, so that the ids are not in spatial order (what random placement gives), then put in
// cell_order before the Simulation is built; the pair loop runs by ids
// (SimulationOptions::pair_order = PairOrder::ids, the default) or by storage slots
// (PairOrder::storage). The default order list leaves them out.
//
// Rounds: the whole sweep (every size, every order) runs that many times in turn and each row
// keeps its fastest round (the memory column: the first round's), so that the speed drift of a
// shared machine over minutes, which moved the 1e3 rows by up to 1.8x, costs one round of many
// rows rather than a whole row. The last lines give, per order, the largest size's cost over
// the smallest's (target 3: within 2x).
//
//   report_scale [largest N = 1000000] [timed steps = 100]
//                [orders = placed,shuffled,morton,cells,resorted] [rounds = 1]
//                [untimed warm-up steps = timed / 10]
//
// Warm-up: the jittered lattice starts with overlapping neighbours, and the first ~50 steps
// of a run cost more (at 1e3 particles, 100 timed steps after a warm-up of 0-30 steps: 52-55
// ns per particle-step in `cells` order; after 60-400: 35-39; docs/performance.md, "Scale").
// A warm-up of 100 steps or more times the steady state.
//
// Where the step goes: the timed steps run a velocity Verlet that also clocks its four calls
// (the two half kicks, the drift, the force evaluation: search update, pair loop, checks), and
// a second table gives their ns per particle-step (wall clock of the pinned process, whose
// ~20 ns per call is below 0.1 ns per particle-step at 1e3).
#include "cpu_time.hpp"
#include "pay_only/contact_scene.hpp"

#include <mrfluid/core/random.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/spatial_order.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace mrfluid;

double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

/// The seconds that the timed steps spent in each call of the step (PhaseTimedVerlet). A
/// Simulation default-constructs its stepper at every step, so the clocks live here; one
/// Simulation runs at a time.
struct StepPhases {
  bool on = false;
  double kicks_s = 0.0;
  double drift_s = 0.0;
  double forces_s = 0.0;
};
StepPhases phases;

/// VelocityVerlet (integrate/velocity_verlet.hpp), the same calls in the same order, clocked.
struct PhaseTimedVerlet {
  template <class System>
  void step(System& system, double dt_s) const {
    using Clock = std::chrono::steady_clock;
    const auto seconds = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double>(b - a).count();
    };
    const auto start = Clock::now();
    system.kick(0.5 * dt_s);
    const auto kicked = Clock::now();
    system.drift(dt_s);
    const auto drifted = Clock::now();
    system.compute_forces();
    const auto evaluated = Clock::now();
    system.kick(0.5 * dt_s);
    const auto end = Clock::now();
    if (phases.on) {
      phases.kicks_s += seconds(start, kicked) + seconds(evaluated, end);
      phases.drift_s += seconds(kicked, drifted);
      phases.forces_s += seconds(drifted, evaluated);
    }
  }
};

/// The scene; with `random_ids`, the lattice sites are added in a random order, so that ids are
/// not in spatial order (as random placement gives them).
pay_only::Scene lattice_scene(std::size_t n, bool random_ids) {
  Random rng(11);
  std::vector<std::size_t> site_of(n);
  std::iota(site_of.begin(), site_of.end(), std::size_t{0});
  if (random_ids) std::shuffle(site_of.begin(), site_of.end(), std::mt19937_64(29));
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n))));
  std::vector<double> radii(n);
  double volume = 0.0;
  for (double& a : radii) {
    a = rng.uniform(4e-6, 6e-6);
    volume += 4.0 / 3.0 * constants::pi * a * a * a;
  }
  const double spacing = std::cbrt(volume / 0.36 / static_cast<double>(n));
  const double length = spacing * static_cast<double>(side);
  pay_only::Scene scene{Domain{Vec3::Zero(), Vec3::Constant(length), {true, true, true}}, Particles{}};
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t k = site_of[q];
    const Vec3 site(static_cast<double>(k % side), static_cast<double>((k / side) % side), static_cast<double>(k / (side * side)));
    const Vec3 jitter(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
    scene.particles.add({.position_m = (site + Vec3::Constant(0.5) + jitter) * spacing,
                         .velocity_m_s = Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)),
                         .angular_velocity_rad_s = Vec3(rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4)),
                         .radius_m = radii[k],
                         .density_kg_m3 = 7870});
  }
  return scene;
}

/// One row of the table.
struct Row {
  double ns_per_particle_step = 0.0;
  double bytes_per_particle = 0.0;
  double contacts_per_particle = 0.0;
  double pairs_per_particle = 0.0;
  unsigned long long rebuilds = 0;
  double build_s = 0.0;
  double sort_ns_per_particle = -1.0;  ///< resorted only
  double kicks_ns = 0.0;   ///< the two half kicks, per particle-step
  double drift_ns = 0.0;   ///< the drift
  double forces_ns = 0.0;  ///< the force evaluation
};

Row measure(std::size_t n, std::uint64_t steps, std::uint64_t warmup_steps, const std::string& order) {
  const double before = resident_bytes();
  const double built = perf::cpu_seconds();
  const bool random_ids = order == "random_ids" || order == "random_ids_by_slot";
  pay_only::Scene scene = lattice_scene(n, random_ids);
  if (order != "placed") {
    std::vector<Index> shuffle(n);
    std::iota(shuffle.begin(), shuffle.end(), Index{0});
    std::shuffle(shuffle.begin(), shuffle.end(), std::mt19937_64(23));
    scene.particles.reorder(shuffle);
  }
  // Cells of the list's reach: 2 R_max + skin.
  const double reach_m = 2 * scene.particles.max_radius() + pay_only::kSkin_m;
  if (order == "morton") scene.particles.reorder(neighbour::morton_order(scene.particles, scene.domain, reach_m));
  if (order == "cells" || random_ids)
    scene.particles.reorder(neighbour::cell_order(scene.particles, scene.domain, reach_m));
  const double build_s = (perf::cpu_seconds() - built);
  using Law = contact::LinearSpringDashpot;
  using Search = neighbour::VerletList<>;
  Simulation<PhaseTimedVerlet, Search, Forces<Law>> sim{
      std::move(scene.particles), scene.domain, Forces<Law>{Law{pay_only::table1_law()}},
      SimulationOptions{
          .time_step_s = pay_only::kTimeStep_s,
          .pair_order = order == "random_ids_by_slot" ? PairOrder::storage : PairOrder::ids},
      Search{pay_only::kSkin_m}};
  sim.run(warmup_steps);
  double sort_s = -1.0;
  if (order == "resorted") {
    const double sort_start = perf::cpu_seconds();
    sim.reorder(neighbour::cell_order(sim.particles(), sim.domain(), reach_m));
    sim.run(1);
    sort_s = perf::cpu_seconds() - sort_start;
  }
  phases = StepPhases{.on = true};
  const double start = perf::cpu_seconds();
  sim.run(steps);
  const double wall = (perf::cpu_seconds() - start);
  phases.on = false;
  const double bytes = resident_bytes() - before;
  const Particles& p = sim.particles();
  const auto snapshot = sim.snapshot();
  double contacts = 0;
  for (const PairRecord& r : snapshot.pairs) {
    if (scene.domain.minimum_image(p.position()[r.j] - p.position()[r.i]).norm() < p.radius()[r.i] + p.radius()[r.j]) ++contacts;
  }
  const double nd = static_cast<double>(n);
  const double per_particle_step = 1e9 / (static_cast<double>(steps) * nd);
  return Row{wall * per_particle_step,
             bytes / nd,
             2 * contacts / nd,
             static_cast<double>(snapshot.pairs.size()) / nd,
             static_cast<unsigned long long>(sim.search().rebuild_count()),
             build_s,
             sort_s >= 0.0 ? 1e9 * sort_s / nd : -1.0,
             phases.kicks_s * per_particle_step,
             phases.drift_s * per_particle_step,
             phases.forces_s * per_particle_step};
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t largest = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000000;
  const std::uint64_t steps = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 100;
  const std::string order_list = argc > 3 ? argv[3] : "placed,shuffled,morton,cells,resorted";
  const int rounds = argc > 4 ? std::max(1, std::atoi(argv[4])) : 1;
  const std::uint64_t warmup_steps = argc > 5 ? std::strtoull(argv[5], nullptr, 10) : steps / 10;
  std::vector<std::string> orders;
  for (std::size_t at = 0; at <= order_list.size();) {
    const std::size_t comma = std::min(order_list.find(',', at), order_list.size());
    orders.push_back(order_list.substr(at, comma - at));
    at = comma + 1;
  }
  for (const std::string& order : orders) {
    if (order != "placed" && order != "shuffled" && order != "morton" && order != "cells" &&
        order != "resorted" && order != "random_ids" && order != "random_ids_by_slot") {
      std::fprintf(stderr,
                   "report_scale: storage order '%s' is not one of placed, shuffled, morton, "
                   "cells, resorted, "
                   "random_ids, random_ids_by_slot\n",
                   order.c_str());
      return 2;
    }
  }
  std::vector<std::size_t> sizes;
  for (std::size_t n = 1000; n <= largest; n *= 10) sizes.push_back(n);
  std::map<std::pair<std::size_t, std::string>, Row> best;
  for (int round = 0; round < rounds; ++round) {
    for (const std::size_t n : sizes) {
      for (const std::string& order : orders) {
        const Row row = measure(n, steps, warmup_steps, order);
        const auto key = std::make_pair(n, order);
        const auto found = best.find(key);
        if (found == best.end()) {
          best.emplace(key, row);
          continue;
        }
        Row& kept = found->second;
        if (row.ns_per_particle_step < kept.ns_per_particle_step) {
          const double first_bytes = kept.bytes_per_particle;
          const double best_sort = kept.sort_ns_per_particle;
          kept = row;
          kept.bytes_per_particle = first_bytes;
          kept.sort_ns_per_particle = best_sort;
        }
        if (row.sort_ns_per_particle >= 0.0 && row.sort_ns_per_particle < kept.sort_ns_per_particle) {
          kept.sort_ns_per_particle = row.sort_ns_per_particle;
        }
      }
    }
  }
  std::printf("untimed warm-up: %llu steps\n", static_cast<unsigned long long>(warmup_steps));
  std::printf("| N | storage order | timed steps | ns per particle-step (best of %d) | resident bytes per particle | "
              "contacts per particle | candidate pairs per particle | list rebuilds | scene build [s] | "
              "in-run sort and the step after [ns per particle] |\n",
              rounds);
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::size_t n : sizes) {
    for (const std::string& order : orders) {
      const Row& r = best.at(std::make_pair(n, order));
      char sort_cost[32] = "-";
      if (r.sort_ns_per_particle >= 0.0) std::snprintf(sort_cost, sizeof sort_cost, "%.0f", r.sort_ns_per_particle);
      std::printf("| %zu | %s | %llu | %.1f | %.0f | %.2f | %.2f | %llu | %.1f | %s |\n", n, order.c_str(),
                  static_cast<unsigned long long>(steps), r.ns_per_particle_step, r.bytes_per_particle,
                  r.contacts_per_particle, r.pairs_per_particle, r.rebuilds, r.build_s, sort_cost);
    }
  }
  std::printf("\nWhere the step goes (the same rows; wall clock of the calls) [ns per particle-step]:\n\n");
  std::printf("| N | storage order | half kicks (both) | drift | force evaluation |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const std::size_t n : sizes) {
    for (const std::string& order : orders) {
      const Row& r = best.at(std::make_pair(n, order));
      std::printf("| %zu | %s | %.1f | %.1f | %.1f |\n", n, order.c_str(), r.kicks_ns, r.drift_ns, r.forces_ns);
    }
  }
  if (sizes.size() > 1) {
    for (const std::string& order : orders) {
      const double small = best.at(std::make_pair(sizes.front(), order)).ns_per_particle_step;
      const double large = best.at(std::make_pair(sizes.back(), order)).ns_per_particle_step;
      std::printf("%s: N = %zu costs %.2fx N = %zu per particle-step\n", order.c_str(), sizes.back(), large / small,
                  sizes.front());
    }
  }
  return 0;
}
