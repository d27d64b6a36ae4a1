#pragma once
// The timed run shared by full_build.cpp and lean_build.cpp: the contact scene through
// mrfluid::Simulation with the law type `Law` (each TU passes its own).
#include "../cpu_time.hpp"
#include "contact_scene.hpp"

#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>


namespace pay_only {

template <class Law>
Timing time_simulation(std::size_t n, std::uint64_t steps) {
  using namespace mrfluid;
  Scene scene = contact_scene(n);
  using Search = neighbour::VerletList<>;
  Simulation<VelocityVerlet, Search, Forces<Law>> sim{std::move(scene.particles), scene.domain, Forces<Law>{Law{table1_law()}},
                                                      SimulationOptions{.time_step_s = kTimeStep_s}, Search{kSkin_m}};
  sim.run(steps / 10);
  const double start = perf::cpu_seconds();
  sim.run(steps);
  const double s = (perf::cpu_seconds() - start);
  return {1e6 * s / static_cast<double>(steps), sim.energy().kinetic_J()};
}

}  // namespace pay_only
