// The pair pass skips the pairs that a SkipsIdlePairs policy neither acts on nor remembers
// (core/concepts.hpp): for the contact law, the candidate pairs that do not touch. The reference
// is the same law behind a wrapper that hides the two hooks, so that the pass calls it for every
// pair in reach as it did before the skip existed: the trajectories, the contact histories and
// the energy ledger must be the same bit for bit. Also checked: the remembered bits mirror the
// states after every step, a contact that jumps beyond the law's reach (but stays within another
// policy's) is forgotten, and a checkpoint restores the bits from the states.
#include <doctest/doctest.h>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <cstring>
#include <random>
#include <vector>

using namespace mrfluid;

namespace {

constexpr double kCell_m = 6e-5;
constexpr double kRadius_m = 5e-6;
const Domain kBox{Vec3::Zero(), Vec3::Constant(kCell_m), {true, true, false}};
constexpr double kWallInset_m = 0.8e-6;  ///< walls this far inside the box [m]

contact::SpringDashpotParameters table1() {
  return {.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = 1e-6, .tangential_stiffness_N_m = 3.0,
          .tangential_damping_N_s_m = 1e-6, .friction_coefficient = 0.5};
}

/// The contact law without acts_on and remembers: the pass cannot skip it.
class EveryPairContact {
 public:
  using pair_state_type = contact::ContactHistory;
  explicit EveryPairContact(const contact::SpringDashpotParameters& p) : law_(p) {}
  [[nodiscard]] double interaction_gap(const Particles& particles) const noexcept {
    return law_.interaction_gap(particles);
  }
  [[nodiscard]] PairResult pair_force(const PairKinematics& k, pair_state_type& history,
                                      const StepContext& ctx) const noexcept {
    return law_.pair_force(k, history, ctx);
  }
  [[nodiscard]] double max_time_step(const Particles& particles) const noexcept {
    return law_.max_time_step(particles);
  }

 private:
  contact::LinearSpringDashpot law_;
};

/// A weak stateless repulsion reaching 2 um beyond contact, so that the pairs between the
/// contact law's reach and this one take the pass's branch that forgets the law's state.
struct SoftRepulsion {
  static constexpr double gap_m = 2e-6;
  static constexpr double stiffness_N_m = 1e-3;
  [[nodiscard]] double interaction_gap(const Particles&) const noexcept { return gap_m; }
  [[nodiscard]] PairResult pair_force(const PairKinematics& k, const StepContext&) const noexcept {
    PairResult r;
    r.force_i_N = -stiffness_N_m * (k.overlap_m + gap_m) * k.normal;
    return r;
  }
};

static_assert(SkipsIdlePairs<contact::LinearSpringDashpot>);
static_assert(!SkipsIdlePairs<EveryPairContact> && PairForce<EveryPairContact>);

template <class Contact>
using Physics = Forces<Contact, SoftRepulsion, contact::PlaneWalls, fluid::StokesDrag<fluid::CouetteFlow>>;
template <class Contact>
using Sim = Simulation<VelocityVerlet, neighbour::VerletList<>, Physics<Contact>>;

/// 120 spheres packed at random between sheared walls, random velocities of ~0.1 m/s: contacts
/// start, last and end within a few hundred steps.
template <class Contact>
Sim<Contact> sheared_scene() {
  const std::vector<double> radii(120, kRadius_m);
  Particles p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (const Vec3& c : random_packing(kBox, radii, {.seed = 7, .surface_clearance_m = 0.2e-6})) {
    p.add({.position_m = c, .velocity_m_s = Vec3(u(rng), u(rng), u(rng)), .radius_m = kRadius_m,
           .density_kg_m3 = 7870.0});
  }
  const fluid::FluidProperties oil{.density_kg_m3 = 1000.0, .viscosity_Pa_s = 0.01};
  const fluid::CouetteFlow flow{{.wall_speed_m_s = 0.1, .z_lower_m = 0.0, .z_upper_m = kCell_m}};
  return Sim<Contact>{std::move(p), kBox,
                      Physics<Contact>{Contact{table1()}, SoftRepulsion{},
                                       contact::PlaneWalls{table1(), {kWallInset_m, Vec3::Zero()},
                                                           {kCell_m - kWallInset_m, Vec3(0.1, 0, 0)}},
                                       fluid::StokesDrag<fluid::CouetteFlow>{oil, flow}},
                      {.time_step_s = 1e-7},
                      neighbour::VerletList<>{0.5e-6}};
}

bool same_particles(const Particles& a, const Particles& b) {
  for (Index i = 0; i < a.size(); ++i) {
    if (!(a.position()[i] == b.position()[i] && a.velocity()[i] == b.velocity()[i] &&
          a.angular_velocity()[i] == b.angular_velocity()[i] && a.force()[i] == b.force()[i] &&
          a.torque()[i] == b.torque()[i])) {
      return false;
    }
  }
  return true;
}

/// Pairs whose contact histories differ in any byte (the records are in the same order: the
/// same candidates, sorted by ids).
int differing_histories(const std::vector<contact::ContactHistory>& a, const std::vector<contact::ContactHistory>& b) {
  if (a.size() != b.size()) return -1;
  int differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    differing += std::memcmp(&a[k], &b[k], sizeof(contact::ContactHistory)) == 0 ? 0 : 1;
  }
  return differing;
}

/// Records whose remembered bit of policy 0 differs from its history's `touching`.
template <class S>
int stale_bits(const S& sim) {
  const auto records = sim.pairs();
  const auto& states = sim.template pair_states<0>();
  int stale = 0;
  for (std::size_t k = 0; k < records.size(); ++k) {
    stale += ((records[k].remembered & 1U) != 0) == states[k].touching ? 0 : 1;
  }
  return stale;
}

}  // namespace

TEST_CASE("skipping idle pairs repeats the run of a law without the hooks bit for bit") {
  auto skipping = sheared_scene<contact::LinearSpringDashpot>();
  auto every = sheared_scene<EveryPairContact>();
  int touching_seen = 0, idle_seen = 0;
  for (int block = 0; block < 12; ++block) {
    skipping.run(50);
    every.run(50);
    REQUIRE(same_particles(skipping.particles(), every.particles()));
    REQUIRE(differing_histories(skipping.pair_states<0>(), every.pair_states<0>()) == 0);
    REQUIRE(stale_bits(skipping) == 0);
    for (const auto& h : skipping.pair_states<0>()) (h.touching ? touching_seen : idle_seen) += 1;
  }
  // The scene had both kinds of pairs: touching ones and candidates that were skipped.
  MESSAGE("pairs at the blocks' ends: touching " << touching_seen << ", idle " << idle_seen);
  CHECK(touching_seen > 20);
  CHECK(idle_seen > touching_seen);
  // The ledger's sums: the same terms in the same order (a skipped pair adds nothing).
  CHECK(skipping.energy().dissipated_J == every.energy().dissipated_J);
  CHECK(skipping.energy().stored_J == every.energy().stored_J);
  CHECK(skipping.energy().drag_work_J == every.energy().drag_work_J);
  // The pair forces kept for the stress analysis.
  int differing_forces = 0;
  for (std::size_t k = 0; k < skipping.pairs().size(); ++k) {
    differing_forces += skipping.pairs()[k].force_i_N == every.pairs()[k].force_i_N ? 0 : 1;
  }
  CHECK(differing_forces == 0);
}

TEST_CASE("a contact that jumps beyond the law's reach within another policy's is forgotten") {
  // Two spheres pressed together (0.02 um) flying apart at 1.75 m/s each: after the initial
  // evaluation (touching) the first drift opens a gap of ~0.33 um, beyond the law's release
  // reach (0.05 R = 0.25 um) but within SoftRepulsion's 2 um, so the pass itself forgets the
  // history. In the 22 um periodic box they then meet again through the boundary (6 steps on):
  // a fresh onset, and a contact that lasts (k = 3 N/m: ~26 steps, at most ~2.9 um overlap).
  const Domain box{Vec3::Zero(), Vec3(2.2e-5, 1e-4, 1e-4), {true, true, true}};
  auto make = [&]<class Contact>(Contact law) {
    Particles p;
    p.add({.position_m = Vec3(1e-5, 5e-5, 5e-5), .velocity_m_s = Vec3(-1.75, 0, 0), .radius_m = kRadius_m,
           .density_kg_m3 = 7870.0});
    p.add({.position_m = Vec3(1e-5 + 2 * kRadius_m - 0.02e-6, 5e-5, 5e-5), .velocity_m_s = Vec3(1.75, 0, 0),
           .angular_velocity_rad_s = Vec3(0, 0, 1e4), .radius_m = kRadius_m, .density_kg_m3 = 7870.0});
    using Ph = Forces<Contact, SoftRepulsion>;
    return Simulation<VelocityVerlet, neighbour::VerletList<>, Ph>{
        std::move(p), box, Ph{std::move(law), SoftRepulsion{}}, {.time_step_s = 1e-7}, neighbour::VerletList<>{2.5e-6}};
  };
  auto skipping = make(contact::LinearSpringDashpot{table1()});
  auto every = make(EveryPairContact{table1()});
  REQUIRE(skipping.pairs().size() == 1);
  REQUIRE(skipping.pair_states<0>()[0].touching);  // the initial evaluation
  REQUIRE(stale_bits(skipping) == 0);
  skipping.run(1);
  every.run(1);
  CHECK(skipping.pairs()[0].in_reach == 1);
  CHECK(skipping.pair_states<0>()[0].touching == false);
  CHECK(skipping.pairs()[0].remembered == 0);
  CHECK(differing_histories(skipping.pair_states<0>(), every.pair_states<0>()) == 0);
  int touching_steps = 0;
  for (int step = 0; step < 40; ++step) {
    skipping.run(1);
    every.run(1);
    REQUIRE(same_particles(skipping.particles(), every.particles()));
    REQUIRE(differing_histories(skipping.pair_states<0>(), every.pair_states<0>()) == 0);
    REQUIRE(stale_bits(skipping) == 0);
    touching_steps += skipping.pair_states<0>()[0].touching ? 1 : 0;
  }
  CHECK(touching_steps > 10);
}

TEST_CASE("a rebuild carries the remembered bits and a checkpoint sets them from the states") {
  // The store alone: four particles, three candidate pairs; pair (1, 2) touching.
  Particles particles;
  for (int k = 0; k < 4; ++k) {
    particles.add({.position_m = Vec3(1e-5 * k, 0, 0), .radius_m = kRadius_m, .density_kg_m3 = 7870.0});
  }
  PairStore<contact::LinearSpringDashpot> store;
  store.rebuild(std::vector<neighbour::Pair>{{0, 1}, {2, 1}, {3, 2}}, particles);
  REQUIRE(store.size() == 3);
  for (const auto& r : store.records()) CHECK(r.remembered == 0);  // new pairs: default states
  store.states<0>()[1].touching = true;                            // as the pass would leave it
  store.states<0>()[1].overlap_m = 1e-8;
  store.records()[1].remembered = 1;
  store.rebuild(std::vector<neighbour::Pair>{{1, 2}, {0, 2}, {0, 1}}, particles);  // (1, 2) persists
  REQUIRE(store.size() == 3);
  for (std::size_t k = 0; k < store.size(); ++k) {
    const auto& r = store.records()[k];
    const bool touching_pair = r.id_i == 1 && r.id_j == 2;
    CHECK(store.states<0>()[k].touching == touching_pair);
    CHECK(r.remembered == (touching_pair ? 1U : 0U));
  }
  // A checkpoint written before the bits existed holds zero in them: the load sets them from
  // the states.
  for (auto& r : store.records()) r.remembered = 0;
  OutArchive out;
  store.save(out);
  PairStore<contact::LinearSpringDashpot> loaded;
  InArchive in(out.bytes());
  loaded.load(in);
  REQUIRE(loaded.size() == 3);
  for (std::size_t k = 0; k < loaded.size(); ++k) {
    CHECK(loaded.records()[k].remembered == (loaded.states<0>()[k].touching ? 1U : 0U));
  }

  // And a whole Simulation: saved mid-run, loaded into another, the same continuation.
  auto original = sheared_scene<contact::LinearSpringDashpot>();
  original.run(300);
  OutArchive sim_out;
  original.save(sim_out);
  auto restored = sheared_scene<contact::LinearSpringDashpot>();
  InArchive sim_in(sim_out.bytes());
  restored.load(sim_in);
  CHECK(stale_bits(restored) == 0);
  original.run(200);
  restored.run(200);
  CHECK(same_particles(original.particles(), restored.particles()));
  CHECK(differing_histories(original.pair_states<0>(), restored.pair_states<0>()) == 0);
}
