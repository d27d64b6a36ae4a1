// The pair loop does not depend on the search: Simulations that differ only in their neighbour
// search (AllPairs, CellList, VerletList) follow the same trajectory of a periodic random gas of
// polydisperse spheres with a soft repulsion, and a checkpointed VerletList run restarts bit for
// bit.
#include "neighbour_sim_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/core/serialization.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/cell_list.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

using mrfluid::Domain;
using mrfluid::Simulation;
using mrfluid::Vec3;
using mrfluid::VelocityVerlet;
using mrfluid::neighbour::AllPairs;
using mrfluid::neighbour::CellList;
using mrfluid::neighbour::VerletList;
using namespace neighbour_test;

namespace {
using Physics = mrfluid::Forces<SoftRepulsion>;
constexpr double box_m = 75e-6;   // 60 spheres of 2-10 um radius: volume fraction ~0.19
constexpr double skin_m = 1e-6;
constexpr int steps = 300;
}  // namespace

TEST_CASE("VerletList, CellList and AllPairs give the same trajectory") {
  const Domain d{Vec3::Zero(), Vec3::Constant(box_m), {true, true, true}};
  const auto gas = random_gas(60, d, 2024);
  Simulation<VelocityVerlet, AllPairs, Physics> reference{gas, d, Physics{}, gas_options()};
  Simulation<VelocityVerlet, CellList, Physics> cells{gas, d, Physics{}, gas_options()};
  Simulation<VelocityVerlet, VerletList<>, Physics> verlet{gas, d, Physics{}, gas_options(),
                                                           VerletList<>(skin_m)};
  Simulation<VelocityVerlet, VerletList<AllPairs>, Physics> verlet_all{
      gas, d, Physics{}, gas_options(), VerletList<AllPairs>(skin_m)};
  std::size_t interacting = 0;
  for (int k = 0; k < steps; ++k) {
    reference.step();
    cells.step();
    verlet.step();
    verlet_all.step();
    for (const auto& rec : reference.pairs()) interacting += rec.force_i_N.squaredNorm() > 0.0;
  }
  // The run is not trivial: pairs interacted on many steps, particles moved several skins, and
  // the Verlet list was reused between rebuilds.
  CHECK(interacting > 100);
  double travel_m = 0.0;
  for (std::size_t i = 0; i < gas.size(); ++i) {
    travel_m = std::max(travel_m, (reference.particles().unwrapped_position(i, d) - gas.position()[i]).norm());
  }
  CHECK(travel_m > 3.0 * skin_m);
  CHECK(verlet.search().rebuild_count() > 3);
  CHECK(verlet.search().rebuild_count() < steps / 4);
  CHECK(verlet.search().update_count() == steps + 1);

  // Identical to round-off: 1e-12 relative to the box and to the initial speed scale (0.5 m/s).
  for (const auto& [dx, dv] : {largest_difference(reference, cells),
                               largest_difference(reference, verlet),
                               largest_difference(reference, verlet_all)}) {
    CHECK(dx <= 1e-12 * box_m);
    CHECK(dv <= 1e-12 * 0.5);
  }
  MESSAGE("largest position difference VerletList vs AllPairs: ",
          largest_difference(reference, verlet).first, " m after ", steps, " steps, ",
          verlet.search().rebuild_count(), " rebuilds");
}

TEST_CASE("a VerletList run restarted from a checkpoint is bit-identical") {
  const Domain d{Vec3::Zero(), Vec3::Constant(box_m), {true, true, true}};
  const auto gas = random_gas(60, d, 77);
  Simulation<VelocityVerlet, VerletList<>, Physics> uninterrupted{gas, d, Physics{}, gas_options(),
                                                                  VerletList<>(skin_m)};
  for (int k = 0; k < 130; ++k) uninterrupted.step();
  mrfluid::OutArchive checkpoint;
  uninterrupted.save(checkpoint);
  for (int k = 0; k < 170; ++k) uninterrupted.step();

  Simulation<VelocityVerlet, VerletList<>, Physics> restarted{gas, d, Physics{}, gas_options(),
                                                              VerletList<>(skin_m)};
  mrfluid::InArchive in(checkpoint.bytes());
  restarted.load(in);
  CHECK(in.at_end());
  for (int k = 0; k < 170; ++k) restarted.step();

  const auto [dx, dv] = largest_difference(uninterrupted, restarted);
  CHECK(dx == 0.0);
  CHECK(dv == 0.0);
  CHECK(restarted.step_count() == uninterrupted.step_count());
  CHECK(restarted.search().rebuild_count() == uninterrupted.search().rebuild_count());
  CHECK(restarted.search().update_count() == uninterrupted.search().update_count());
  CHECK(restarted.search().last_rebuild_update() == uninterrupted.search().last_rebuild_update());
  CHECK(uninterrupted.search().rebuild_count() > 3);  // rebuilds happened after the checkpoint too
}
