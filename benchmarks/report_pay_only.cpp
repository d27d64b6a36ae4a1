// Pay only for what a scene uses (issue 7, target 4): the contact-only scene
// (pay_only/contact_scene.hpp) timed three ways on one core, in one process:
//   full build    mrfluid::Simulation, in a translation unit that includes every physics folder
//   lean build    the same, in a translation unit that never includes fluid/ or magnetic/
//   hand-written  a hand-written velocity Verlet step over the same Verlet list and the same law
//                 kernel (LinearSpringDashpot::pair_force), histories kept beside the pair list
//                 and carried over rebuilds by id pair: the loop a user would write by hand
// Each is run `--repeats` times, interleaved, and the fastest run of each is reported.
//
//   report_pay_only [particles = 4000] [steps = 2000] [repeats = 3]
#include "cpu_time.hpp"
#include "pay_only/contact_scene.hpp"

#include <mrfluid/neighbour/verlet_list.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <unordered_map>

namespace {

using namespace mrfluid;

struct HandWritten {
  pay_only::Scene scene;
  contact::LinearSpringDashpot law{pay_only::table1_law()};
  neighbour::VerletList<> list{pay_only::kSkin_m};
  std::vector<contact::ContactHistory> history;
  std::vector<std::uint64_t> key;  // id_i * 2^32 + id_j of each listed pair
  std::unordered_map<std::uint64_t, contact::ContactHistory> carried;
  FlagBuffer flags;

  explicit HandWritten(std::size_t n) : scene(pay_only::contact_scene(n)) { forces(0.0); }

  void forces(double dt_s) {
    Particles& p = scene.particles;
    const Domain& box = scene.domain;
    auto f = p.force();
    auto t = p.torque();
    std::fill(f.begin(), f.end(), Vec3::Zero());
    std::fill(t.begin(), t.end(), Vec3::Zero());
    const auto id = p.id();
    if (list.update(p, box, law.interaction_gap(p))) {  // O(N) per step, as the Simulation's
      carried.clear();
      for (std::size_t q = 0; q < key.size(); ++q) carried.emplace(key[q], history[q]);
      const auto pairs = list.pairs();
      key.resize(pairs.size());
      history.resize(pairs.size());
      for (std::size_t q = 0; q < pairs.size(); ++q) {
        const auto a = std::min(id[pairs[q].i], id[pairs[q].j]), b = std::max(id[pairs[q].i], id[pairs[q].j]);
        key[q] = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
        const auto found = carried.find(key[q]);
        history[q] = found != carried.end() ? found->second : contact::ContactHistory{};
      }
    }
    StepContext ctx;
    ctx.dt_s = dt_s;
    ctx.flags = &flags;
    ctx.domain = &box;
    const auto r = p.radius();
    const auto pairs = list.pairs();
    const double gap_m = law.interaction_gap(p);
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const Index i = pairs[q].i, j = pairs[q].j;
      const PairKinematics k = pay_only::pair_kinematics(p, box, i, j);
      if (k.distance_m > r[i] + r[j] + gap_m) continue;  // out of the law's range
      const PairResult result = law.pair_force(k, history[q], ctx);
      f[i] += result.force_i_N;
      f[j] -= result.force_i_N;
      t[i] += result.torque_i_Nm;
      t[j] += result.torque_j_Nm;
    }
  }

  void kick(double h) {
    Particles& p = scene.particles;
    const auto m = p.mass();
    const auto inertia = p.inertia();
    const auto f = p.force();
    const auto t = p.torque();
    auto v = p.velocity();
    auto w = p.angular_velocity();
    for (Index i = 0; i < p.size(); ++i) {
      v[i] += (h / m[i]) * f[i];
      w[i] += (h / inertia[i]) * t[i];
    }
  }

  void step(double dt_s) {
    kick(0.5 * dt_s);
    Particles& p = scene.particles;
    auto x = p.position();
    auto image = p.image();
    const auto v = p.velocity();
    for (Index i = 0; i < p.size(); ++i) {
      x[i] += dt_s * v[i];
      scene.domain.wrap(x[i], image[i]);
    }
    forces(dt_s);
    kick(0.5 * dt_s);
  }
};

pay_only::Timing time_hand_written(std::size_t n, std::uint64_t steps) {
  HandWritten h(n);
  for (std::uint64_t s = 0; s < steps / 10; ++s) h.step(pay_only::kTimeStep_s);
  const double start = perf::cpu_seconds();
  for (std::uint64_t s = 0; s < steps; ++s) h.step(pay_only::kTimeStep_s);
  const double wall = (perf::cpu_seconds() - start);
  double kinetic = 0.0;
  const Particles& p = h.scene.particles;
  for (Index i = 0; i < p.size(); ++i) {
    kinetic += 0.5 * p.mass()[i] * p.velocity()[i].squaredNorm() + 0.5 * p.inertia()[i] * p.angular_velocity()[i].squaredNorm();
  }
  return {1e6 * wall / static_cast<double>(steps), kinetic};
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 4000;
  const std::uint64_t steps = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 2000;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 3;
  pay_only::Timing full{1e300, 0}, lean{1e300, 0}, hand{1e300, 0};
  auto keep_fastest = [](pay_only::Timing& best, const pay_only::Timing& t) {
    if (t.us_per_step < best.us_per_step) best = t;
  };
  for (int r = 0; r < repeats; ++r) {
    keep_fastest(full, pay_only::time_full_build(n, steps));
    keep_fastest(lean, pay_only::time_lean_build(n, steps));
    keep_fastest(hand, time_hand_written(n, steps));
  }
  std::printf("contact-only scene: %zu spheres, %llu steps, fastest of %d (one core)\n", n,
              static_cast<unsigned long long>(steps), repeats);
  std::printf("| build | us/step | ns per particle-step | ratio to lean build | kinetic energy at the end [J] |\n");
  std::printf("|---|---|---|---|---|\n");
  const auto row = [&](const char* name, const pay_only::Timing& t) {
    std::printf("| %s | %.1f | %.1f | %.3f | %.6e |\n", name, t.us_per_step, 1e3 * t.us_per_step / static_cast<double>(n),
                t.us_per_step / lean.us_per_step, t.kinetic_J);
  };
  row("full build (all physics headers)", full);
  row("lean build (no fluid/, magnetic/)", lean);
  row("hand-written loop, same list and law", hand);
  return 0;
}
