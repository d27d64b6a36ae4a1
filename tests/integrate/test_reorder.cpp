// Simulation::reorder and SimulationOptions::sort_interval_steps: a running Simulation whose
// particles change storage order keeps its trajectory by id, bit for bit (the pair loop runs in
// id order and everything else is per particle), with pair histories, wall histories, drag,
// added mass and the held slow forces moving with their particles; with the pair loop by
// storage slots (PairOrder::storage) the pairs follow the new slots at every reorder and the
// trajectory by id agrees to rounding, with the same contacts; the mutual-dipole solve
// still starts warm after a reorder; the automatic sort leaves the particles in cell_order; and
// bad input is refused with the parameter named.
#include <doctest/doctest.h>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/core/error.hpp>
#include <mrfluid/core/random.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/neighbour/spatial_order.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>
#include <vector>

using namespace mrfluid;

namespace {

constexpr double kCell_m = 6e-5;
constexpr double kRadius_m = 5e-6;
const Domain kBox{Vec3::Zero(), Vec3::Constant(kCell_m), {true, true, false}};
/// The walls stand this far inside the box [m], so that the spheres packed next to the box's
/// faces start pressed against them.
constexpr double kWallInset_m = 0.8e-6;

/// A uniform downward body force, as in a centrifuge: the spheres settle at ~0.1 m/s through
/// the oil onto the lower wall and each other, so that wall and pair contacts last.
struct Settling {
  static constexpr double force_N = 1e-7;  ///< [N] per sphere
  [[nodiscard]] BodyResult body_force(const Particles&, Index, const StepContext&) const noexcept {
    BodyResult b;
    b.force_N = Vec3(0, 0, -force_N);
    return b;
  }
};

contact::SpringDashpotParameters table1() {
  return {.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = 1e-6, .tangential_stiffness_N_m = 3.0,
          .tangential_damping_N_s_m = 1e-6, .friction_coefficient = 0.5};
}

/// 120 spheres packed at random between the walls, with random velocities of ~0.1 m/s, so
/// that contacts with each other and the walls start, last and end within a few hundred steps.
Particles packed_particles() {
  const std::vector<double> radii(120, kRadius_m);
  const std::vector<Vec3> x = random_packing(kBox, radii, {.seed = 7, .surface_clearance_m = 0.2e-6});
  Particles p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (const Vec3& c : x) {
    p.add({.position_m = c, .velocity_m_s = Vec3(u(rng), u(rng), u(rng)), .radius_m = kRadius_m,
           .density_kg_m3 = 7870.0});
  }
  return p;
}

/// The sheared contact scene: sphere and wall contacts with history, Stokes drag relative to a
/// Couette flow, added mass, the spheres settling.
using ShearPhysics = Forces<contact::LinearSpringDashpot, contact::PlaneWalls, fluid::StokesDrag<fluid::CouetteFlow>,
                            fluid::AddedMass<fluid::CouetteFlow>, Settling>;
using ShearSim = Simulation<VelocityVerlet, neighbour::VerletList<>, ShearPhysics>;

ShearSim shear_scene(std::uint64_t sort_interval_steps = 0, PairOrder pair_order = PairOrder::ids) {
  const fluid::FluidProperties oil{.density_kg_m3 = 1000.0, .viscosity_Pa_s = 0.01};
  const fluid::CouetteFlow flow{{.wall_speed_m_s = 0.1, .z_lower_m = 0.0, .z_upper_m = kCell_m}};
  return ShearSim{
      packed_particles(),
      kBox,
      ShearPhysics{
          contact::LinearSpringDashpot{table1()},
          contact::PlaneWalls{
              table1(), {kWallInset_m, Vec3::Zero()}, {kCell_m - kWallInset_m, Vec3(0.1, 0, 0)}},
          fluid::StokesDrag<fluid::CouetteFlow>{oil, flow},
          fluid::AddedMass<fluid::CouetteFlow>{oil, flow}, Settling{}},
      {.time_step_s = 1e-7, .sort_interval_steps = sort_interval_steps, .pair_order = pair_order},
      neighbour::VerletList<>{0.5e-6}};
}

/// Slot of each id.
std::map<ParticleId, Index> slots_by_id(const Particles& p) {
  std::map<ParticleId, Index> slot;
  for (Index k = 0; k < p.size(); ++k) slot[p.id()[k]] = k;
  return slot;
}

/// Counts the particles whose position, velocity, spin, force or torque differ in any bit
/// between a and b, matched by id.
int differing_particles(const Particles& a, const Particles& b) {
  const auto slot_b = slots_by_id(b);
  int differing = 0;
  for (Index i = 0; i < a.size(); ++i) {
    const Index j = slot_b.at(a.id()[i]);
    const bool same = a.position()[i] == b.position()[j] && a.velocity()[i] == b.velocity()[j] &&
                      a.angular_velocity()[i] == b.angular_velocity()[j] && a.force()[i] == b.force()[j] &&
                      a.torque()[i] == b.torque()[j] && a.image()[i] == b.image()[j];
    differing += same ? 0 : 1;
  }
  return differing;
}

std::vector<Index> random_permutation(Index n, std::uint32_t seed) {
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), Index{0});
  std::mt19937 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

}  // namespace

TEST_CASE("a sheared contact scene reordered between steps repeats its trajectory by id bit for bit") {
  ShearSim plain = shear_scene();
  ShearSim shuffled = shear_scene();
  int wall_contacts = 0, pair_contacts = 0;
  for (int block = 0; block < 12; ++block) {
    plain.run(50);
    shuffled.run(50);
    shuffled.reorder(random_permutation(shuffled.particles().size(), 100U + static_cast<std::uint32_t>(block)));
    REQUIRE(differing_particles(plain.particles(), shuffled.particles()) == 0);
    for (const auto& s : plain.particle_states<1>()) wall_contacts += (s.history[0].touching || s.history[1].touching) ? 1 : 0;
    for (const auto& h : plain.pair_states<0>()) pair_contacts += h.touching ? 1 : 0;
  }
  // The scene exercised what moves with the particles: sphere and wall contacts with history.
  MESSAGE("contacts at the blocks' ends: walls " << wall_contacts << ", pairs " << pair_contacts);
  CHECK(wall_contacts > 20);
  CHECK(pair_contacts > 20);
  // The wall histories by id, bit for bit.
  const auto slot = slots_by_id(shuffled.particles());
  int differing_walls = 0;
  for (Index i = 0; i < plain.particles().size(); ++i) {
    const auto& a = plain.particle_states<1>()[i];
    const auto& b = shuffled.particle_states<1>()[slot.at(plain.particles().id()[i])];
    for (int w = 0; w < 2; ++w) {
      differing_walls += (a.history[w].tangential_displacement_m == b.history[w].tangential_displacement_m &&
                          a.force_N[w] == b.force_N[w] && a.engaged[w] == b.engaged[w])
                             ? 0
                             : 1;
    }
  }
  CHECK(differing_walls == 0);
  // The drag and added mass the next kick uses, by id.
  for (Index i = 0; i < plain.particles().size(); ++i) {
    const Index j = slot.at(plain.particles().id()[i]);
    CHECK(plain.linear_drag(i).fluid_velocity_m_s == shuffled.linear_drag(j).fluid_velocity_m_s);
  }
  // The ledger: the same energies, to the rounding of the drag work's sum in another order.
  const EnergyLedger& ea = plain.energy();
  const EnergyLedger& eb = shuffled.energy();
  CHECK(eb.kinetic_J() == doctest::Approx(ea.kinetic_J()).epsilon(1e-12));
  CHECK(eb.drag_work_J == doctest::Approx(ea.drag_work_J).epsilon(1e-12));
  CHECK(eb.dissipated_J == doctest::Approx(ea.dissipated_J).epsilon(1e-12));
}

/// The touching pairs by id pair, with their tangential displacements [m].
std::map<std::pair<ParticleId, ParticleId>, Vec3> touching_pairs(const ShearSim& sim) {
  std::map<std::pair<ParticleId, ParticleId>, Vec3> touching;
  const auto records = sim.pairs();
  const auto& states = sim.pair_states<0>();
  for (std::size_t k = 0; k < records.size(); ++k) {
    if (states[k].touching)
      touching[{records[k].id_i, records[k].id_j}] = states[k].tangential_displacement_m;
  }
  return touching;
}

TEST_CASE(
    "pair_order storage: the pair loop follows the slots through reorders, the trajectory by id to "
    "rounding") {
  ShearSim by_ids = shear_scene();
  ShearSim by_slots = shear_scene(0, PairOrder::storage);
  double largest_offset_m = 0.0;
  std::size_t touching_seen = 0;
  for (int block = 0; block < 12; ++block) {
    CAPTURE(block);
    by_ids.run(50);
    by_slots.run(50);
    by_slots.reorder(
        random_permutation(by_slots.particles().size(), 300U + static_cast<std::uint32_t>(block)));
    // The records follow the new slots at once (the states with them, checked below by id).
    const auto records = by_slots.pairs();
    bool sorted = true;
    for (std::size_t k = 1; k < records.size(); ++k) {
      sorted = sorted && std::make_pair(std::min(records[k - 1].i, records[k - 1].j),
                                        std::max(records[k - 1].i, records[k - 1].j)) <
                             std::make_pair(std::min(records[k].i, records[k].j),
                                            std::max(records[k].i, records[k].j));
    }
    CHECK(sorted);
    // The same contacts, histories and positions by id: only the order of each particle's sum
    // of pair forces differs, so the trajectories part at the rounding of those sums.
    const auto a = touching_pairs(by_ids);
    const auto b = touching_pairs(by_slots);
    REQUIRE(a.size() == b.size());
    for (const auto& [ids, displacement] : a) {
      REQUIRE(b.count(ids) == 1);
      CHECK((b.at(ids) - displacement).norm() <= 1e-9 * kRadius_m);
    }
    touching_seen += a.size();
    const auto slot = slots_by_id(by_slots.particles());
    for (Index i = 0; i < by_ids.particles().size(); ++i) {
      const Index j = slot.at(by_ids.particles().id()[i]);
      largest_offset_m =
          std::max(largest_offset_m,
                   (by_ids.particles().position()[i] - by_slots.particles().position()[j]).norm());
    }
  }
  MESSAGE("touching pairs seen at the blocks' ends: " << touching_seen << "; largest offset [m]: "
                                                      << largest_offset_m);
  CHECK(touching_seen > 20);
  CHECK(largest_offset_m <= 1e-9 * kRadius_m);
  CHECK(by_slots.energy().dissipated_J ==
        doctest::Approx(by_ids.energy().dissipated_J).epsilon(1e-9));
}

TEST_CASE("sort_interval_steps sorts the particles into cell_order before the step's evaluation") {
  ShearSim plain = shear_scene();
  ShearSim sorted = shear_scene(40);
  // Start from a shuffled order, so that the sort has something to do.
  const auto order = random_permutation(plain.particles().size(), 5U);
  plain.reorder(order);
  sorted.reorder(order);
  sorted.run(39);
  const Particles before = sorted.particles();
  sorted.run(1);  // step 40: sorted before its evaluation
  const std::vector<Index> expected =
      neighbour::cell_order(before, kBox, 2.0 * kRadius_m + sorted.forces().get<0>().interaction_gap(before));
  int out_of_order = 0;
  for (Index k = 0; k < expected.size(); ++k) out_of_order += sorted.particles().id()[k] == before.id()[expected[k]] ? 0 : 1;
  CHECK(out_of_order == 0);
  // The order changed (the shuffled one was far from sorted) and the physics did not.
  CHECK(std::equal(before.id().begin(), before.id().end(), sorted.particles().id().begin()) == false);
  plain.run(240);
  sorted.run(200);
  CHECK(differing_particles(plain.particles(), sorted.particles()) == 0);
}

TEST_CASE("a reorder keeps the mutual-dipole solve's warm start") {
  // Two identical magnetic scenes, one reordered now and then: the solve right after a reorder
  // starts from the moments of the step before (moved with their particles), so it is warm and
  // takes as many iterations as the other scene's, fewer than a cold start.
  using magnetic::MutualDipoles;
  using magnetic::UniformField;
  using Physics = Forces<contact::LinearSpringDashpot, MutualDipoles<UniformField>>;
  const Domain box{Vec3::Zero(), Vec3::Constant(kCell_m), {false, false, false}};
  Particles p;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.15, 0.85);
  const std::vector<double> radii(40, kRadius_m);
  for (const Vec3& c : random_packing(Domain{Vec3::Constant(0.1 * kCell_m), Vec3::Constant(0.9 * kCell_m),
                                             {false, false, false}},
                                      radii, {.seed = 9, .surface_clearance_m = 1e-6})) {
    p.add({.position_m = c, .radius_m = kRadius_m, .density_kg_m3 = 7870.0, .relative_permeability = 1000.0});
  }
  magnetic::MutualSolverParameters params;
  params.solver = magnetic::MutualSolver::conjugate_gradient;
  params.relative_tolerance = 1e-10;
  auto build = [&] {
    return Simulation<VelocityVerlet, neighbour::VerletList<>, Physics>{
        p, box, Physics{contact::LinearSpringDashpot{table1()}, MutualDipoles<UniformField>{UniformField(Vec3(0, 0, 5e4)), {}, params}},
        SimulationOptions{.time_step_s = 1e-7}, neighbour::VerletList<>{0.5e-6}};
  };
  auto plain = build();
  auto shuffled = build();
  for (int k = 0; k < 5; ++k) {
    plain.run(19);
    shuffled.run(19);
    shuffled.reorder(random_permutation(p.size(), 200U + static_cast<std::uint32_t>(k)));
    plain.run(1);  // the first solve after the reorder
    shuffled.run(1);
    const auto& a = plain.forces().get<1>().last_solve();
    const auto& b = shuffled.forces().get<1>().last_solve();
    MESSAGE("solve iterations after a reorder: plain " << a.iterations << ", reordered " << b.iterations);
    CHECK(b.warm_started);
    CHECK(b.iterations <= a.iterations + 1);
    // The moments by id, to the solve's tolerance (the dense sums run in slot order).
    const auto slot = slots_by_id(shuffled.particles());
    double worst = 0.0, scale = 0.0;
    for (Index i = 0; i < p.size(); ++i) {
      const Vec3& ma = plain.particles().magnetic_moment()[i];
      const Vec3& mb = shuffled.particles().magnetic_moment()[slot.at(plain.particles().id()[i])];
      worst = std::max(worst, (ma - mb).norm());
      scale = std::max(scale, ma.norm());
    }
    CHECK(worst <= 1e-8 * scale);
  }
  // A cold start of the same configuration takes more iterations than the warm ones above.
  auto& solver = shuffled.forces().get<1>();
  const Index warm = solver.last_solve().iterations;
  solver.reset_warm_start();
  shuffled.run(1);
  MESSAGE("cold start: " << solver.last_solve().iterations << " iterations");
  CHECK(solver.last_solve().iterations > warm);
}

TEST_CASE("the held and extrapolated slow forces move with their particles") {
  // Multiple time stepping: the mutual dipoles every 10 steps, their forces extrapolated in
  // between. Reordered mid-interval, the scene applies the same slow forces by id until the
  // next refresh, so it repeats the other's trajectory bit for bit until then.
  using magnetic::MutualDipoles;
  using magnetic::UniformField;
  using Physics = Forces<contact::LinearSpringDashpot, Slow<MutualDipoles<UniformField>>>;
  const Domain box{Vec3::Zero(), Vec3::Constant(kCell_m), {false, false, false}};
  Particles p;
  const std::vector<double> radii(40, kRadius_m);
  for (const Vec3& c : random_packing(Domain{Vec3::Constant(0.1 * kCell_m), Vec3::Constant(0.9 * kCell_m),
                                             {false, false, false}},
                                      radii, {.seed = 4, .surface_clearance_m = 1e-6})) {
    p.add({.position_m = c, .radius_m = kRadius_m, .density_kg_m3 = 7870.0, .relative_permeability = 1000.0});
  }
  auto build = [&] {
    return Simulation<VelocityVerlet, neighbour::VerletList<>, Physics>{
        p, box,
        Physics{contact::LinearSpringDashpot{table1()},
                Slow<MutualDipoles<UniformField>>{MutualDipoles<UniformField>{UniformField(Vec3(0, 0, 5e4))}}},
        SimulationOptions{.time_step_s = 1e-7, .slow_interval_steps = 10, .extrapolate_slow_forces = true},
        neighbour::VerletList<>{0.5e-6}};
  };
  auto plain = build();
  auto shuffled = build();
  plain.run(25);
  shuffled.run(25);
  shuffled.reorder(random_permutation(p.size(), 31U));
  plain.run(4);  // steps 26-29: extrapolated from the refreshes at 10 and 20
  shuffled.run(4);
  CHECK(plain.slow_extrapolation() > 0.0);
  CHECK(differing_particles(plain.particles(), shuffled.particles()) == 0);
}

TEST_CASE("reorder and sort_interval_steps refuse bad input, naming the parameter") {
  ShearSim sim = shear_scene();
  std::vector<Index> twice(sim.particles().size(), 0);
  CHECK_THROWS_WITH_AS(sim.reorder(twice), doctest::Contains("Particles::reorder order"), InvalidArgument);
  CHECK_THROWS_WITH_AS(sim.reorder(std::vector<Index>{0, 1}), doctest::Contains("Particles::reorder order.size()"),
                       InvalidArgument);
  // With a slow field policy, the sort must fall on its refresh steps.
  using magnetic::MutualDipoles;
  using magnetic::UniformField;
  using Physics = Forces<Slow<MutualDipoles<UniformField>>>;
  auto build = [](std::uint64_t sort_interval) {
    Particles p;
    p.add({.position_m = Vec3(2e-5, 2e-5, 2e-5), .radius_m = kRadius_m, .density_kg_m3 = 7870.0,
           .relative_permeability = 10.0});
    p.add({.position_m = Vec3(4e-5, 2e-5, 2e-5), .radius_m = kRadius_m, .density_kg_m3 = 7870.0,
           .relative_permeability = 10.0});
    return Simulation<VelocityVerlet, neighbour::VerletList<>, Physics>{
        p, Domain{Vec3::Zero(), Vec3::Constant(kCell_m), {false, false, false}},
        Physics{Slow<MutualDipoles<UniformField>>{MutualDipoles<UniformField>{UniformField(Vec3(0, 0, 5e4))}}},
        SimulationOptions{.time_step_s = 1e-7, .slow_interval_steps = 10, .sort_interval_steps = sort_interval},
        neighbour::VerletList<>{0.5e-6}};
  };
  CHECK_THROWS_WITH_AS(build(25), doctest::Contains("SimulationOptions::sort_interval_steps"), InvalidArgument);
  CHECK_NOTHROW(build(30));
  CHECK_NOTHROW(build(0));
}
