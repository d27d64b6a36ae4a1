// VerletList with a streaming reference (set_streaming_velocity_gradient): under a shear flow
// the list measures displacements against the streaming. Checked here: no pair in range is ever
// missing from the list (AllPairs at the moved positions, particles streaming with noise, and a
// pair placed where the shear closes it fastest), far fewer rebuilds than the plain rule on the
// same motion, the plain rule without a time, validation, checkpoints, and a sheared contact
// run whose trajectory is bit-identical with and without the streaming reference.
#include "neighbour_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/core/serialization.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <cmath>
#include <random>

using mrfluid::Domain;
using mrfluid::ImageCount;
using mrfluid::InArchive;
using mrfluid::Mat3;
using mrfluid::OutArchive;
using mrfluid::Particles;
using mrfluid::Vec3;
using mrfluid::neighbour::RebuildReason;
using mrfluid::neighbour::VerletList;
using namespace neighbour_test;

namespace {

constexpr double r_min_m = 1e-6;
constexpr double skin_m = 1e-6;
constexpr double gap_m = 0.2e-6;
constexpr double shear_rate_1_s = 1e3;  // du_x/dz

Mat3 shear_gradient() {
  Mat3 g = Mat3::Zero();
  g(0, 2) = shear_rate_1_s;
  return g;
}

/// Positions streamed by the shear from `start` over `time_s`, each plus `noise`, wrapped.
void stream(Particles& p, const Domain& d, const std::vector<Vec3>& start, double time_s,
            const std::vector<Vec3>& noise) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 x = start[i] + time_s * shear_gradient() * start[i] + noise[i];
    x[2] = std::clamp(x[2], d.lo()[2], d.hi()[2]);
    ImageCount image = ImageCount::Zero();
    d.wrap(x, image);
    p.position()[i] = x;
  }
}

/// Random particles in a box periodic in x and y, with their start positions and no noise.
struct StreamedSet {
  Domain d{Vec3::Zero(), Vec3(60e-6, 50e-6, 40e-6), {true, true, false}};
  Particles p;
  std::vector<Vec3> start;
  std::vector<Vec3> still;
  StreamedSet(std::size_t n, std::uint64_t seed) : p(random_particles(n, d, r_min_m, seed)) {
    start.assign(p.position().begin(), p.position().end());
    still.assign(p.size(), Vec3::Zero());
  }
};

/// 150 spheres of radius 4 um at random in the box, clear of each other and of the z walls.
Particles sheared_suspension(const Domain& d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double radius_m = 4e-6;
  std::vector<Vec3> x;
  while (x.size() < 150) {
    Vec3 c(unit(rng) * d.length()[0], unit(rng) * d.length()[1], radius_m + unit(rng) * (d.length()[2] - 2 * radius_m));
    bool free = true;
    for (const Vec3& other : x) free = free && d.minimum_image(c - other).norm() > 2 * radius_m + 0.2e-6;
    if (free) x.push_back(c);
  }
  return make_particles(x, std::vector<double>(x.size(), radius_m));
}

}  // namespace

TEST_CASE("a streaming list keeps every pair in range while particles stream with noise, with fewer rebuilds") {
  const Domain d{Vec3::Zero(), Vec3(60e-6, 50e-6, 40e-6), {true, true, false}};
  Particles p = random_particles(500, d, r_min_m, 23);
  const std::vector<Vec3> start(p.position().begin(), p.position().end());
  VerletList<> streaming(skin_m);
  streaming.set_streaming_velocity_gradient(shear_gradient());
  VerletList<> plain(skin_m);
  REQUIRE(streaming.update(p, d, gap_m, 0.0));
  REQUIRE(plain.update(p, d, gap_m, 0.0));

  // 400 steps of 2e-6 s: the top streams 0.04 m/s * 8e-4 s = 32 skins, a strain of 0.8. Each
  // particle also wanders: a random walk of 0.01 skin per step.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.01 * skin_m / std::sqrt(3.0));
  std::vector<Vec3> noise(p.size(), Vec3::Zero());
  std::size_t reused_beyond_half_skin = 0;
  for (int step = 1; step <= 400; ++step) {
    const double t = 2e-6 * step;
    for (auto& e : noise) e += Vec3(gauss(rng), gauss(rng), gauss(rng));
    stream(p, d, start, t, noise);
    const bool rebuilt = streaming.update(p, d, gap_m, t);
    plain.update(p, d, gap_m, t);  // no streaming set: the plain rule
    const PairSet needed = in_range(p, d, gap_m);
    const PairSet listed = normalized(streaming.pairs());
    CHECK_FALSE(has_duplicates(listed));
    REQUIRE(includes(listed, needed));
    // The streaming alone carried the top particles further than skin/2 since the build.
    const double since_build_s = t - 2e-6 * static_cast<double>(streaming.last_rebuild_update() - 1);
    if (!rebuilt && shear_rate_1_s * d.hi()[2] * since_build_s > 0.5 * skin_m) ++reused_beyond_half_skin;
  }
  CHECK(reused_beyond_half_skin > 100);
  CHECK(streaming.rebuild_count() * 4 < plain.rebuild_count());  // 13 against 65 when written
  MESSAGE("rebuilds: streaming " << streaming.rebuild_count() << ", plain " << plain.rebuild_count());
}

TEST_CASE("a pair just outside the list, closed by the shear, is listed before it comes into range") {
  // Two spheres on the compressional axis of the shear (x = -z), just beyond the list's range
  // at the build, streaming exactly: (I + G t) r shrinks |r| fastest along (1, 0, -1).
  const Domain d{Vec3::Zero(), Vec3::Constant(100e-6), {true, true, false}};
  const double radius_m = 2e-6;
  const double range_m = 2 * radius_m + gap_m + skin_m;
  const Vec3 axis = Vec3(1.0, 0.0, -1.0).normalized();
  const Vec3 centre = Vec3::Constant(50e-6);
  const std::vector<Vec3> start{centre - 0.5 * (range_m * 1.000001) * axis, centre + 0.5 * (range_m * 1.000001) * axis};
  Particles p = make_particles(start, {radius_m, radius_m});
  VerletList<> list(skin_m);
  list.set_streaming_velocity_gradient(shear_gradient());
  REQUIRE(list.update(p, d, gap_m, 0.0));
  REQUIRE(list.pairs().empty());
  bool listed_in_time = false;
  for (int step = 1; step <= 2000 && !listed_in_time; ++step) {
    const double t = 1e-7 * step;
    stream(p, d, start, t, {Vec3::Zero(), Vec3::Zero()});
    list.update(p, d, gap_m, t);
    const double gap_now_m = (p.position()[1] - p.position()[0]).norm() - 2 * radius_m;
    if (!list.pairs().empty()) {
      listed_in_time = true;
      CHECK(gap_now_m > gap_m);  // listed while still outside the range
    } else {
      REQUIRE(gap_now_m >= gap_m);  // never in range unlisted
    }
  }
  CHECK(listed_in_time);
  CHECK(list.rebuild_count() > 1);
}

TEST_CASE("without a time, or without a gradient, the list applies the plain rule") {
  StreamedSet set(200, 5);
  auto& [d, p, start, still] = set;
  VerletList<> list(skin_m);
  list.set_streaming_velocity_gradient(shear_gradient());
  REQUIRE(list.update(p, d, gap_m));  // built without a time: the plain rule until the next build
  // The top streams 0.6 skin: past skin/2 for the plain rule.
  const double t = 0.6 * skin_m / (shear_rate_1_s * d.hi()[2]);
  stream(p, d, start, t, still);
  CHECK(list.update(p, d, gap_m, t));
  CHECK(list.last_rebuild_reason() == RebuildReason::displacement);

  // Built with a time, the same streaming is no reason to rebuild ...
  Particles q = random_particles(200, d, r_min_m, 5);
  VerletList<> timed(skin_m);
  timed.set_streaming_velocity_gradient(shear_gradient());
  REQUIRE(timed.update(q, d, gap_m, 0.0));
  stream(q, d, start, t, still);
  CHECK_FALSE(timed.update(q, d, gap_m, t));
  // ... but it is without the time.
  CHECK(timed.update(q, d, gap_m));
  // A zero gradient switches the streaming off.
  timed.set_streaming_velocity_gradient(Mat3::Zero());
  REQUIRE(timed.update(q, d, gap_m, t));
  stream(q, d, start, 2 * t, still);
  CHECK(timed.update(q, d, gap_m, 2 * t));
}

TEST_CASE("the streaming gradient is validated: finite, and no variation along a periodic axis") {
  VerletList<> list(skin_m);
  Mat3 g = shear_gradient();
  g(1, 1) = std::nan("");
  CHECK_THROWS_WITH_AS(list.set_streaming_velocity_gradient(g),
                       doctest::Contains("velocity_gradient_1_s(1, 1)"), mrfluid::InvalidArgument);
  // du_z/dx with x periodic: the images would not stream alike.
  Mat3 along_periodic = Mat3::Zero();
  along_periodic(2, 0) = 10.0;
  list.set_streaming_velocity_gradient(along_periodic);
  const Domain d{Vec3::Zero(), Vec3::Constant(40e-6), {true, true, false}};
  Particles p = random_particles(20, d, r_min_m, 1);
  CHECK_THROWS_WITH_AS(list.update(p, d, gap_m, 0.0), doctest::Contains("axis 0 is periodic"),
                       mrfluid::InvalidArgument);
  // The same gradient is fine where x is bounded.
  const Domain bounded{Vec3::Zero(), Vec3::Constant(40e-6), {false, true, false}};
  CHECK(list.update(p, bounded, gap_m, 0.0));
}

TEST_CASE("save / load of a streaming list: the same decisions; another gradient rebuilds") {
  StreamedSet set(150, 8);
  auto& [d, p, start, still] = set;
  VerletList<> original(skin_m);
  original.set_streaming_velocity_gradient(shear_gradient());
  original.update(p, d, gap_m, 0.0);
  const double t_half = 0.5 * skin_m / (shear_rate_1_s * d.hi()[2]);
  stream(p, d, start, 0.8 * t_half, still);
  REQUIRE_FALSE(original.update(p, d, gap_m, 0.8 * t_half));
  OutArchive out;
  original.save(out);

  VerletList<> restored(skin_m);
  restored.set_streaming_velocity_gradient(shear_gradient());
  InArchive in(out.bytes());
  restored.load(in);
  CHECK(in.at_end());
  for (double t : {1.5 * t_half, 3.0 * t_half, 6.0 * t_half, 40.0 * t_half}) {
    stream(p, d, start, t, still);
    const bool a = original.update(p, d, gap_m, t);
    const bool b = restored.update(p, d, gap_m, t);
    CHECK(a == b);
    CHECK(std::equal(restored.pairs().begin(), restored.pairs().end(), original.pairs().begin(), original.pairs().end()));
  }
  CHECK(original.rebuild_count() == restored.rebuild_count());

  VerletList<> plain(skin_m);  // the checkpoint was measured against a flow this list lacks
  InArchive again(out.bytes());
  plain.load(again);
  CHECK(plain.update(p, d, gap_m, 40.0 * t_half));
  CHECK(plain.last_rebuild_reason() == RebuildReason::not_built);
}

TEST_CASE("a sheared contact run is bit-identical with and without the streaming reference, with fewer rebuilds") {
  using namespace mrfluid;
  const Domain box{Vec3::Zero(), Vec3::Constant(60e-6), {true, true, false}};
  const contact::SpringDashpotParameters law{.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = 1e-6,
                                             .tangential_stiffness_N_m = 3.0, .tangential_damping_N_s_m = 1e-6,
                                             .friction_coefficient = 0.5};
  const fluid::CouetteFlow couette{{.wall_speed_m_s = 0.1, .z_lower_m = 0.0, .z_upper_m = 60e-6}};
  using Physics = Forces<contact::LinearSpringDashpot, contact::PlaneWalls, fluid::StokesDrag<fluid::CouetteFlow>>;
  auto make = [&](bool streaming) {
    Physics physics{contact::LinearSpringDashpot{law}, contact::PlaneWalls{law, box, Vec3::Zero(), Vec3(0.1, 0.0, 0.0)},
                    fluid::StokesDrag<fluid::CouetteFlow>{{.density_kg_m3 = 828.5, .viscosity_Pa_s = 0.01}, couette}};
    VerletList<> list(0.5e-6);
    if (streaming) list.set_streaming_velocity_gradient(couette.velocity_gradient(Vec3(0.0, 0.0, 30e-6), 0.0));
    Particles p = sheared_suspension(box, 17);
    return Simulation<VelocityVerlet, VerletList<>, Physics>{std::move(p), box, std::move(physics),
                                                             {.time_step_s = 2e-8}, std::move(list)};
  };
  auto with = make(true);
  auto without = make(false);
  with.run(10000);  // 2e-4 s: a strain of 0.33
  without.run(10000);
  std::size_t touching = 0;
  for (const auto& h : with.pair_states<0>()) touching += h.touching ? 1 : 0;
  CHECK(touching > 0);  // contacts were made, and resolved from the listed pairs alike
  for (Index i = 0; i < with.particles().size(); ++i) {
    REQUIRE(with.particles().position()[i] == without.particles().position()[i]);
    REQUIRE(with.particles().velocity()[i] == without.particles().velocity()[i]);
  }
  CHECK(with.energy().dissipated_J == without.energy().dissipated_J);
  CHECK(with.search().rebuild_count() * 3 < without.search().rebuild_count());
  MESSAGE("rebuilds: streaming " << with.search().rebuild_count() << ", plain " << without.search().rebuild_count());
}
