// Checkpoint and restart (issue 8): a run of the paper's composition with the Basset history
// force, saved mid-skin (the Verlet list built steps earlier and reused) and mid-cycle of the
// multiple time stepping (magnetic forces held from an earlier step), resumed in a fresh
// Simulation, is bit-identical to the uninterrupted run; and a checkpoint write that fails
// half-way leaves the previous checkpoint in place.
#include <doctest/doctest.h>

#include "../io/io_test_support.hpp"
#include "restart_support.hpp"

#include "../../examples/paper_checkpoint.hpp"

#include <csignal>
#include <cstdint>
#include <vector>

#include <sys/resource.h>

using namespace mrfluid;
using mrfluid::test::bitwise_equal;
using mrfluid::test::paper_simulation_with_history;

namespace {

constexpr double paper_skin_m = 0.1 * paper::Config::radius_m;  ///< the paper scene's Verlet skin

template <class T>
bool same(std::span<const T> a, std::span<const T> b) {
  return bitwise_equal(a, b);
}

}  // namespace

TEST_CASE("a paper run with history force resumed mid-skin and mid-cycle is bit-identical") {
  const paper::Config c;  // Table 1 at 0.3 T; magnetic solves every 20 steps, the near-field update between
  io_test::TempDir dir;
  const auto file = dir / "run.mrfl";

  auto reference = paper_simulation_with_history(c, paper_skin_m);
  const auto& list = reference.search();
  // The checkpoint step: after 100 steps (contacts and history built up), mid-cycle (magnetic
  // forces held from an earlier step) and mid-skin (the list in use built updates ago, reused).
  reference.run(100);
  while (reference.step_count() % c.magnetic_interval == 0 || list.update_count() - list.last_rebuild_update() < 3) {
    reference.step();
    REQUIRE(reference.step_count() < 400);
  }
  const std::uint64_t checkpoint_step = reference.step_count();
  const std::uint64_t rebuilds_at_checkpoint = list.rebuild_count();
  CHECK(checkpoint_step % c.magnetic_interval != 0);
  CHECK(list.last_rebuild_update() + 3 <= list.update_count());
  // The state a checkpoint must carry is live: contact histories, history-force memory.
  std::size_t touching = 0;
  double tangential = 0.0;
  for (const auto& h : reference.pair_states<0>()) {
    touching += h.touching ? 1 : 0;
    tangential += h.tangential_displacement_m.norm();
  }
  double history = 0.0;
  for (const auto& s : reference.particle_states<test::kHistoryIndex>()) history += s.tail_mode_m_s15[0].norm();
  MESSAGE("checkpoint at step " << checkpoint_step << ": " << touching << " pairs in contact, sum |u_s| = "
                                << tangential << " m, list built " << rebuilds_at_checkpoint << " times, last at update "
                                << list.last_rebuild_update() << " of " << list.update_count());
  CHECK(touching > 0);
  CHECK(tangential > 0.0);
  CHECK(history > 0.0);

  paper::save_run(file, reference, paper::Scene::chain_formation, c,
                  {.frames = 3, .frame_times_s = {0, 1e-5, 2e-5}, .worst_overlap = 0, .warnings = 0});
  // Continue past the next rebuild of the list (which the saved reference positions decide) and
  // the next magnetic solve (which starts from the saved warm start).
  const std::uint64_t next_solve = (checkpoint_step / c.magnetic_interval + 1) * c.magnetic_interval;
  while (list.rebuild_count() == rebuilds_at_checkpoint || reference.step_count() <= next_solve) {
    reference.step();
    REQUIRE(reference.step_count() < checkpoint_step + 1000);
  }
  reference.run(7);
  const std::uint64_t total_steps = reference.step_count();
  MESSAGE("resumed run compared at step " << total_steps);

  auto resumed = paper_simulation_with_history(c, paper_skin_m);
  const paper::RunProgress progress = paper::load_run(file, resumed, paper::Scene::chain_formation, c);
  CHECK(progress.frames == 3);
  CHECK(progress.frame_times_s == std::vector<double>{0, 1e-5, 2e-5});
  CHECK(resumed.step_count() == checkpoint_step);
  resumed.run(total_steps - checkpoint_step);

  CHECK(resumed.step_count() == reference.step_count());
  CHECK(resumed.time_s() == reference.time_s());
  const Particles& a = reference.particles();
  const Particles& b = resumed.particles();
  CHECK(same(a.position(), b.position()));
  CHECK(same(a.velocity(), b.velocity()));
  CHECK(same(a.angular_velocity(), b.angular_velocity()));
  CHECK(same(a.magnetic_moment(), b.magnetic_moment()));
  CHECK(same(a.force(), b.force()));
  CHECK(same(a.image(), b.image()));
  CHECK(same(a.id(), b.id()));
  // The histories and the list. (Not the archives byte for byte: structs with padding are
  // copied whole, so their padding bytes may differ between two equal states.)
  CHECK(mrfluid::test::same_history(resumed, reference));
  CHECK(resumed.search().rebuild_count() == reference.search().rebuild_count());
  CHECK(bitwise_equal<neighbour::Pair>(resumed.search().pairs(), reference.search().pairs()));

  // The comparison is sharp enough to see a missing piece: the same resume with the magnetic
  // solver's warm start dropped (the solve then starts cold, converging to other last bits).
  auto cold = paper_simulation_with_history(c, paper_skin_m);
  (void)paper::load_run(file, cold, paper::Scene::chain_formation, c);
  cold.forces().get<5>().reset_warm_start();
  cold.run(total_steps - checkpoint_step);
  CHECK_FALSE(same(cold.particles().position(), reference.particles().position()));
}

TEST_CASE("a checkpoint that a different run tries to resume is refused, naming the flag") {
  paper::Config c;
  c.magnetic_interval = 5;
  io_test::TempDir dir;
  auto sim = paper::make_simulation(paper::Scene::chain_formation, c, fluid::StillFluid{});
  paper::save_run(dir / "run.mrfl", sim, paper::Scene::chain_formation, c, {});
  paper::Config other = c;
  other.seed = 2;
  CHECK_THROWS_WITH_AS(paper::check_resumable(dir / "run.mrfl", paper::Scene::chain_formation, other),
                       doctest::Contains("--seed (it has 1, this run 2)"), InvalidArgument);
  other = c;
  other.contact_stiffness_N_m = 300.0;
  CHECK_THROWS_WITH_AS(paper::check_resumable(dir / "run.mrfl", paper::Scene::chain_formation, other),
                       doctest::Contains("--contact-stiffness (it has 3, this run 300)"), InvalidArgument);
  CHECK_THROWS_WITH_AS(paper::check_resumable(dir / "run.mrfl", paper::Scene::shear_flow, c),
                       doctest::Contains("same scene"), InvalidArgument);
  CHECK_NOTHROW(paper::check_resumable(dir / "run.mrfl", paper::Scene::chain_formation, c));
}

TEST_CASE("a checkpoint write that fails half-way leaves the last good checkpoint in place") {
  const paper::Config c;
  io_test::TempDir dir;
  const auto file = dir / "run.mrfl";
  auto sim = paper::make_simulation(paper::Scene::chain_formation, c, fluid::StillFluid{});
  paper::save_run(file, sim, paper::Scene::chain_formation, c, {.frames = 1, .frame_times_s = {}, .worst_overlap = 0, .warnings = 0});
  const std::string good = io_test::read_text(file);
  sim.run(3);

  // Make the write itself fail: a file-size limit below the checkpoint's size makes write(2)
  // return EFBIG part-way (SIGXFSZ ignored so that it is an error, not a kill).
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit saved{};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &saved) == 0);
  rlimit limited = saved;
  limited.rlim_cur = static_cast<rlim_t>(good.size() / 2);
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &limited) == 0);
  bool failed = false;
  std::string message;
  try {
    paper::save_run(file, sim, paper::Scene::chain_formation, c, {.frames = 2, .frame_times_s = {}, .worst_overlap = 0, .warnings = 0});
  } catch (const io::FileError& e) {
    failed = true;
    message = e.what();
  }
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &saved) == 0);
  std::signal(SIGXFSZ, previous_handler);

  MESSAGE("the failed write: " << message);
  CHECK(failed);
  CHECK(message.find("run.mrfl") != std::string::npos);
  CHECK(io_test::read_text(file) == good);                        // the last good one, byte for byte
  CHECK(dir.entries() == std::vector<std::string>{"run.mrfl"});   // no temporary file left behind
  // ...and it still resumes: the run goes back to step 0.
  auto resumed = paper::make_simulation(paper::Scene::chain_formation, c, fluid::StillFluid{});
  resumed.run(2);
  CHECK(paper::load_run(file, resumed, paper::Scene::chain_formation, c).frames == 1);
  CHECK(resumed.step_count() == 0);
}
