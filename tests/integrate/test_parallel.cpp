// Threads (core/parallel.hpp, docs/parallel.md): the paper's scene (examples/paper_physics.hpp:
// 362 spheres, contacts with history, walls, drag with added mass, mutual dipoles in the slab
// Ewald sum every 10 steps, the runaway detector) run on 1, 2 and 3 threads. Every parallel loop
// splits its work statically and reduces per-thread sums in thread order, so
//  - runs on different thread counts differ only by the order of floating-point additions: the
//    forces, velocities and positions agree to ~1e-12 relative over the run;
//  - two runs on the same thread count are bit for bit identical.
// Without OpenMP every run is on one thread and the checks hold trivially.
#include <doctest/doctest.h>

#include "../../examples/paper_physics.hpp"

#include <mrfluid/core/parallel.hpp>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct State {
  std::vector<mrfluid::Vec3> position, velocity, force, moment;
  int threads_used = 1;
};

/// The scene after `steps` steps on `threads` threads (the thread count is restored after).
State run_on(int threads, std::uint64_t steps) {
  const int before = mrfluid::parallel::max_threads();
  mrfluid::parallel::set_thread_count(threads);
  paper::Config c;
  auto sim = paper::make_simulation(paper::Scene::chain_formation, c, mrfluid::fluid::StillFluid{});
  sim.run(steps);
  State s;
  const auto& p = sim.particles();
  s.position.assign(p.position().begin(), p.position().end());
  s.velocity.assign(p.velocity().begin(), p.velocity().end());
  s.force.assign(p.force().begin(), p.force().end());
  s.moment.assign(p.magnetic_moment().begin(), p.magnetic_moment().end());
  s.threads_used = mrfluid::parallel::max_threads();
  mrfluid::parallel::set_thread_count(before);
  return s;
}

/// max_i |a_i - b_i| / max_i |b_i|.
double relative_difference(const std::vector<mrfluid::Vec3>& a, const std::vector<mrfluid::Vec3>& b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, (a[i] - b[i]).norm());
    scale = std::max(scale, b[i].norm());
  }
  return scale > 0.0 ? diff / scale : diff;
}

bool bitwise_equal(const std::vector<mrfluid::Vec3>& a, const std::vector<mrfluid::Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(mrfluid::Vec3)) == 0;
}

constexpr std::uint64_t kSteps = 41;  // five magnetic evaluations after the initial one

}  // namespace

TEST_CASE("paper scene: 1, 2 and 3 threads agree to 1e-12; a fixed thread count repeats bit for bit") {
  const State one = run_on(1, kSteps);
  const State two = run_on(2, kSteps);
  const State two_again = run_on(2, kSteps);
  const State three = run_on(3, kSteps);
  MESSAGE("OpenMP " << std::string(mrfluid::parallel::enabled() ? "on" : "off") << "; threads used: " << one.threads_used
                    << ", " << two.threads_used << ", " << three.threads_used);
  if (mrfluid::parallel::enabled()) {
    CHECK(two.threads_used == 2);
    CHECK(three.threads_used == 3);
  }
  for (const State* other : {&two, &three}) {
    const double force = relative_difference(other->force, one.force);
    const double moment = relative_difference(other->moment, one.moment);
    const double velocity = relative_difference(other->velocity, one.velocity);
    const double position = relative_difference(other->position, one.position);
    MESSAGE("vs 1 thread: force " << force << ", moment " << moment << ", velocity " << velocity
                                  << ", position " << position);
    CHECK(force < 1e-12);
    CHECK(moment < 1e-12);
    CHECK(velocity < 1e-12);
    CHECK(position < 1e-14);  // positions ~5e-5 m move by ~1e-9 m in the run
  }
  CHECK(bitwise_equal(two.position, two_again.position));
  CHECK(bitwise_equal(two.velocity, two_again.velocity));
  CHECK(bitwise_equal(two.force, two_again.force));
  CHECK(bitwise_equal(two.moment, two_again.moment));
}

TEST_CASE("parallel helpers: static blocks cover the range once; thread-order sums") {
  using mrfluid::parallel::block_of;
  for (const std::size_t count : {0UL, 1UL, 5UL, 362UL}) {
    for (const int threads : {1, 2, 3, 7}) {
      std::size_t next = 0;
      for (int t = 0; t < threads; ++t) {
        const auto r = block_of(count, t, threads);
        CHECK(r.begin == next);
        CHECK(r.end >= r.begin);
        CHECK(r.end - r.begin <= count / static_cast<std::size_t>(threads) + 1);
        next = r.end;
      }
      CHECK(next == count);
    }
  }
  // for_blocks: the sum of 1..n over any thread count, exact in doubles.
  std::vector<double> partial;
  for (const int threads : {1, 2, 3}) {
    const double sum = mrfluid::parallel::for_blocks(1000, threads, partial, [](std::size_t b, std::size_t e, int) {
      double s = 0.0;
      for (std::size_t k = b; k < e; ++k) s += static_cast<double>(k + 1);
      return s;
    });
    CHECK(sum == 500500.0);
  }
}
