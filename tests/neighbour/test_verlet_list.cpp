// VerletList: the skin rule (no rebuild while every displacement stays below skin/2, and the
// list still holds every pair in range, checked against AllPairs at the moved positions), a
// rebuild once one particle passes skin/2, the other rebuild triggers, minimum-image
// displacements across periodic faces, validation, and checkpoints.
#include "neighbour_test_support.hpp"

#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/core/serialization.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <random>

using mrfluid::Domain;
using mrfluid::ImageCount;
using mrfluid::InArchive;
using mrfluid::OutArchive;
using mrfluid::Particles;
using mrfluid::Vec3;
using mrfluid::test::relative;
using mrfluid::neighbour::RebuildReason;
using mrfluid::neighbour::VerletList;
using namespace neighbour_test;

namespace {

constexpr double r_min_m = 1e-6;
constexpr double skin_m = 1e-6;
constexpr double gap_m = 0.2e-6;

/// A random vector of length in [0, max_length_m], direction uniform.
Vec3 random_displacement(std::mt19937_64& rng, double max_length_m) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Vec3 direction(gauss(rng), gauss(rng), gauss(rng));
  return direction.normalized() * (max_length_m * unit(rng));
}

}  // namespace

TEST_CASE("no rebuild while displacements stay below skin/2, and no in-range pair is missed") {
  for (const auto& periodic : std::vector<std::array<bool, 3>>{{true, true, true},
                                                               {true, true, false}}) {
    CAPTURE(periodic[2]);
    const Domain d{Vec3::Zero(), Vec3(60e-6, 50e-6, 40e-6), periodic};
    Particles p = random_particles(500, d, r_min_m, 21);
    const std::vector<Vec3> start(p.position().begin(), p.position().end());
    VerletList<> verlet(skin_m);
    REQUIRE(verlet.update(p, d, gap_m));
    CHECK(verlet.rebuild_count() == 1);
    CHECK(verlet.last_rebuild_reason() == RebuildReason::not_built);
    std::mt19937_64 rng(5);
    std::size_t newly_in_range = 0;
    const PairSet at_build = in_range(p, d, gap_m);
    for (int move = 0; move < 25; ++move) {
      // Every particle displaced from its build position by up to skin/2 (just below), then
      // wrapped into the box on periodic axes.
      for (std::size_t i = 0; i < p.size(); ++i) {
        Vec3 x = start[i] + random_displacement(rng, 0.5 * skin_m * (1.0 - 1e-9));
        ImageCount image = ImageCount::Zero();
        d.wrap(x, image);
        p.position()[i] = x;
      }
      CHECK_FALSE(verlet.update(p, d, gap_m));
      CHECK(verlet.rebuild_count() == 1);
      CHECK(verlet.max_displacement_m() <= 0.5 * skin_m);
      const PairSet listed = normalized(verlet.pairs());
      const PairSet needed = in_range(p, d, gap_m);
      CHECK_FALSE(has_duplicates(listed));
      CHECK(includes(listed, needed));
      for (const auto& q : needed) newly_in_range += contains(at_build, q) ? 0 : 1;
    }
    CHECK(newly_in_range > 20);  // pairs came into range during the moves and were all listed
    CHECK(verlet.update_count() == 26);
    CHECK(verlet.last_rebuild_update() == 1);

    // One particle beyond skin/2: a rebuild, with the new list exactly AllPairs(gap + skin).
    Vec3 x = start[17] + Vec3(0.5 * skin_m * 1.001, 0.0, 0.0);
    ImageCount image = ImageCount::Zero();
    d.wrap(x, image);
    p.position()[17] = x;
    CHECK(verlet.update(p, d, gap_m));
    CHECK(verlet.rebuild_count() == 2);
    CHECK(verlet.last_rebuild_update() == 27);
    CHECK(verlet.last_rebuild_reason() == RebuildReason::displacement);
    CHECK(normalized(verlet.pairs()) == in_range(p, d, gap_m + skin_m));
    CHECK_FALSE(verlet.update(p, d, gap_m));  // measured from the new reference now
  }
}

TEST_CASE("a wrap across a periodic face is no displacement; a bounded axis does not wrap") {
  const Domain d{Vec3::Zero(), Vec3::Constant(20e-6), {true, true, false}};
  Particles p = make_particles({Vec3(0.1e-6, 10e-6, 10e-6), Vec3(19.5e-6, 10e-6, 10e-6)},
                               {1e-6, 1e-6});
  VerletList<> verlet(skin_m);
  verlet.update(p, d, 0.0);
  CHECK(normalized(verlet.pairs()) == PairSet{{0, 1}});  // 0.6 um apart through the x face
  // Particle 0 moves by -0.3 um in x: its wrapped position jumps by almost L.
  Vec3 x = p.position()[0] + Vec3(-0.3e-6, 0.0, 0.0);
  ImageCount image = ImageCount::Zero();
  d.wrap(x, image);
  REQUIRE(image[0] == -1);
  p.position()[0] = x;
  CHECK_FALSE(verlet.update(p, d, 0.0));
  CHECK(verlet.max_displacement_m() == relative(0.3e-6, 1e-9));
}

TEST_CASE("rebuilds on a changed particle count, gap or domain, and after invalidate") {
  const Domain d{Vec3::Zero(), Vec3::Constant(40e-6), {true, true, false}};
  Particles p = random_particles(80, d, r_min_m, 31);
  VerletList<> verlet(skin_m);
  CHECK(verlet.update(p, d, gap_m));
  CHECK_FALSE(verlet.update(p, d, gap_m));
  CHECK(verlet.update(p, d, 2.0 * gap_m));
  CHECK(verlet.last_rebuild_reason() == RebuildReason::gap);
  CHECK(normalized(verlet.pairs()) == in_range(p, d, 2.0 * gap_m + skin_m));
  const Domain wider{Vec3::Zero(), Vec3(41e-6, 40e-6, 40e-6), {true, true, false}};
  CHECK(verlet.update(p, wider, 2.0 * gap_m));
  CHECK(verlet.last_rebuild_reason() == RebuildReason::domain);
  mrfluid::ParticleSpec s;
  s.position_m = Vec3::Constant(20e-6);
  s.radius_m = 2e-6;
  s.density_kg_m3 = iron_density_kg_m3;
  p.add(s);
  CHECK(verlet.update(p, wider, 2.0 * gap_m));
  CHECK(verlet.last_rebuild_reason() == RebuildReason::particle_count);
  CHECK(normalized(verlet.pairs()) == in_range(p, wider, 2.0 * gap_m + skin_m));
  verlet.invalidate();
  CHECK(verlet.update(p, wider, 2.0 * gap_m));
  CHECK(verlet.last_rebuild_reason() == RebuildReason::not_built);
  CHECK(verlet.rebuild_count() == 5);
}

TEST_CASE("the skin and the gap are validated") {
  CHECK_THROWS_WITH_AS(VerletList<>{0.0}, doctest::Contains("VerletList skin_m = 0"),
                       mrfluid::InvalidArgument);
  CHECK_THROWS_AS(VerletList<>{-1e-6}, mrfluid::InvalidArgument);
  CHECK_THROWS_AS(VerletList<>{INFINITY}, mrfluid::InvalidArgument);
  CHECK_THROWS_AS(VerletList<>{NAN}, mrfluid::InvalidArgument);
  const Domain d{Vec3::Zero(), Vec3::Constant(40e-6), {true, true, false}};
  const Particles p = random_particles(3, d, r_min_m, 1);
  VerletList<> verlet(skin_m);
  CHECK_THROWS_WITH_AS(verlet.update(p, d, -1.0), doctest::Contains("gap_m = -1"),
                       mrfluid::InvalidArgument);
}

TEST_CASE("save / load restores the list, the reference positions and the counters") {
  const Domain d{Vec3::Zero(), Vec3::Constant(40e-6), {true, true, false}};
  Particles p = random_particles(120, d, r_min_m, 41);
  VerletList<> original(skin_m);
  original.update(p, d, gap_m);
  std::mt19937_64 rng(9);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position()[i] += random_displacement(rng, 0.3 * skin_m);
    p.position()[i][2] = std::clamp(p.position()[i][2], 0.0, 40e-6);
  }
  original.update(p, d, gap_m);  // no rebuild: moved < skin/2
  OutArchive out;
  original.save(out);

  VerletList<> restored(skin_m);
  InArchive in(out.bytes());
  restored.load(in);
  CHECK(in.at_end());
  CHECK(std::equal(restored.pairs().begin(), restored.pairs().end(), original.pairs().begin(),
                   original.pairs().end()));
  CHECK(restored.rebuild_count() == original.rebuild_count());
  CHECK(restored.update_count() == original.update_count());
  CHECK(restored.max_displacement_m() == original.max_displacement_m());
  // Both decide alike from here: a move still below skin/2 from the build reuses the list ...
  for (std::size_t i = 0; i < p.size(); i += 7) p.position()[i][0] += 0.1 * skin_m;
  CHECK_FALSE(original.update(p, d, gap_m));
  CHECK_FALSE(restored.update(p, d, gap_m));
  // ... and one past it rebuilds both, identically.
  p.position()[3][0] += 0.5 * skin_m;
  CHECK(original.update(p, d, gap_m));
  CHECK(restored.update(p, d, gap_m));
  CHECK(std::equal(restored.pairs().begin(), restored.pairs().end(), original.pairs().begin(),
                   original.pairs().end()));

  // A checkpoint written with another skin is not trusted: the next update rebuilds.
  VerletList<> other_skin(2.0 * skin_m);
  InArchive again(out.bytes());
  other_skin.load(again);
  CHECK(other_skin.update(p, d, gap_m));
  CHECK(normalized(other_skin.pairs()) == in_range(p, d, gap_m + 2.0 * skin_m));

  // A truncated archive is an error, not a silent partial load.
  std::vector<std::byte> cut(out.bytes().begin(), out.bytes().end() - 8);
  InArchive truncated(cut);
  VerletList<> broken(skin_m);
  CHECK_THROWS_AS(broken.load(truncated), mrfluid::InvalidArgument);
}
