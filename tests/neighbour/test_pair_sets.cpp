// CellList and VerletList against AllPairs (and AllPairs against an independent image-by-image
// brute force): identical pair sets on random polydisperse configurations, periodic wraps,
// centres on cell boundaries and box faces, N = 0, 1, 2, boxes 1, 2 and 3 cells wide, mixed
// periodic and bounded axes. Every comparison is exact (sets of (min, max) index pairs).
#include "neighbour_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/cell_list.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <string>

using mrfluid::Domain;
using mrfluid::Particles;
using mrfluid::Vec3;
using mrfluid::neighbour::AllPairs;
using mrfluid::neighbour::CellList;
using mrfluid::neighbour::VerletList;
using namespace neighbour_test;

namespace {

constexpr double r_min_m = 1e-6;  // radii in [1, 5] um

/// Checks CellList and VerletList against AllPairs for one configuration; returns the number of
/// pairs found in range (so callers can make sure a case is not vacuous).
std::size_t check_all_searches(const Particles& p, const Domain& d, double gap_m, double skin_m) {
  AllPairs reference;
  reference.update(p, d, gap_m);
  const PairSet expected = normalized(reference.pairs());
  REQUIRE_FALSE(has_duplicates(expected));

  CellList cells;
  CHECK(cells.update(p, d, gap_m));
  const PairSet found = normalized(cells.pairs());
  CHECK_FALSE(has_self_pair(cells.pairs()));
  CHECK_FALSE(has_duplicates(found));  // exactly once
  CHECK(found == expected);
  for (int a = 0; a < 3; ++a) CHECK(cells.cell_edge_m(a) >= 2.0 * p.max_radius() + gap_m);

  // The Verlet list holds exactly the pairs within gap + skin at a build, so it contains every
  // pair within gap exactly once.
  VerletList<> verlet(skin_m);
  CHECK(verlet.update(p, d, gap_m));
  const PairSet listed = normalized(verlet.pairs());
  CHECK_FALSE(has_self_pair(verlet.pairs()));
  CHECK_FALSE(has_duplicates(listed));
  AllPairs reference_with_skin;
  reference_with_skin.update(p, d, gap_m + skin_m);
  CHECK(listed == normalized(reference_with_skin.pairs()));
  CHECK(includes(listed, expected));

  VerletList<AllPairs> verlet_all(skin_m);  // the builder is a parameter
  verlet_all.update(p, d, gap_m);
  CHECK(normalized(verlet_all.pairs()) == listed);
  return expected.size();
}

Domain box(const Vec3& length_m, std::array<bool, 3> periodic) {
  return Domain{Vec3(-1e-5, 2e-5, 0.0), Vec3(-1e-5, 2e-5, 0.0) + length_m, periodic};
}

}  // namespace

TEST_CASE("AllPairs agrees with an independent image-by-image brute force") {
  const Domain d = box(Vec3(40e-6, 30e-6, 25e-6), {true, true, false});
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Particles p = random_particles(150, d, r_min_m, seed);
    AllPairs all;
    all.update(p, d, 0.5e-6);
    const PairSet expected = brute_force_images(p, d, 0.5e-6);
    CHECK(normalized(all.pairs()) == expected);
    CHECK(expected.size() > 50);
  }
}

TEST_CASE("N = 0, 1, 2: no pair, or the one pair, across a periodic face") {
  const Domain d = box(Vec3::Constant(50e-6), {true, true, false});
  CHECK(check_all_searches(make_particles({}, {}), d, 0.0, 1e-6) == 0);
  CHECK(check_all_searches(make_particles({d.lo()}, {3e-6}), d, 0.0, 1e-6) == 0);
  // Two spheres overlapping only through the periodic x face.
  const Vec3 a = d.lo() + Vec3(1e-6, 25e-6, 25e-6);
  const Vec3 b = d.lo() + Vec3(49e-6, 25e-6, 25e-6);
  CHECK(check_all_searches(make_particles({a, b}, {1.5e-6, 1.5e-6}), d, 0.0, 1e-6) == 1);
  // The same along the bounded z axis: no wrap, so no pair.
  const Vec3 c = d.lo() + Vec3(25e-6, 25e-6, 1e-6);
  const Vec3 e = d.lo() + Vec3(25e-6, 25e-6, 49e-6);
  CHECK(check_all_searches(make_particles({c, e}, {1.5e-6, 1.5e-6}), d, 0.0, 1e-6) == 0);
  // Two far apart (nothing in range), and two in range with a gap only.
  CHECK(check_all_searches(make_particles({a, c}, {1e-6, 1e-6}), d, 0.0, 1e-6) == 0);
  const Vec3 f = a + Vec3(2.5e-6, 0.0, 0.0);
  CHECK(check_all_searches(make_particles({a, f}, {1e-6, 1e-6}), d, 0.0, 1e-6) == 0);
  CHECK(check_all_searches(make_particles({a, f}, {1e-6, 1e-6}), d, 0.6e-6, 1e-6) == 1);
}

TEST_CASE("random polydisperse configurations, periodic / mixed / bounded, 1 to many cells") {
  // Boxes as multiples of the reach 2 R_max + gap (R_max <= 5 um): (m + 0.5) reach gives m cells.
  const double gap_m = 0.4e-6;
  const std::vector<std::array<bool, 3>> periodicities{
      {true, true, true}, {true, true, false}, {false, false, false}, {true, false, true}};
  const std::vector<std::array<int, 3>> cells_wide{
      {1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {1, 2, 3}, {3, 1, 2}, {4, 5, 3}, {7, 6, 5}};
  std::uint64_t seed = 100;
  std::size_t total_pairs = 0;
  for (const auto& periodic : periodicities) {
    for (const auto& m : cells_wide) {
      for (const std::size_t n : {3u, 10u, 60u, 250u}) {
        // The largest radius is set by the draw; fix the box from it so the cell count is known.
        const Domain unit = box(Vec3::Constant(1.0), periodic);
        Particles probe = random_particles(n, unit, r_min_m, seed);
        const double reach = 2.0 * probe.max_radius() + gap_m;
        const Domain d = box(Vec3((m[0] + 0.5) * reach, (m[1] + 0.5) * reach, (m[2] + 0.5) * reach),
                             periodic);
        const Particles p = random_particles(n, d, r_min_m, seed);
        REQUIRE(p.max_radius() == probe.max_radius());
        CAPTURE(seed);
        CAPTURE(n);
        CAPTURE(m[0]);
        CAPTURE(m[1]);
        CAPTURE(m[2]);
        CAPTURE(periodic[0]);
        CAPTURE(periodic[2]);
        CellList cells;
        cells.update(p, d, gap_m);
        if (m[0] * m[1] * m[2] <= std::max<int>(64, 4 * static_cast<int>(n))) {  // below the cap
          for (std::size_t a = 0; a < 3; ++a) {
            CHECK(cells.cell_counts()[a] == static_cast<std::size_t>(m[a]));  // the case is as named
          }
        }
        total_pairs += check_all_searches(p, d, gap_m, 0.7e-6);
        if (n <= 60) CHECK(normalized(cells.pairs()) == brute_force_images(p, d, gap_m));
        ++seed;
      }
    }
  }
  CHECK(total_pairs > 5000);  // the comparisons were not vacuous
}

TEST_CASE("centres exactly on cell boundaries and box faces, pairs exactly at reach") {
  // Equal radii R; reach 2R + gap. With 3 (or 1, 2) cells per axis, put centres on the lattice of
  // half-cells, which includes every cell face and both box faces.
  const double radius_m = 2e-6;
  const double gap_m = 0.5e-6;
  const double reach = 2.0 * radius_m + gap_m;
  // Boxes of (m + 1/4) reaches, and of just under m reaches (where a grid of m cells would be
  // a hair too fine).
  for (const double m : {1.25, 2.25, 3.25, 4.25, 2.0 * (1 - 5e-11), 4.0 * (1 - 5e-11),
                         5.0 * (1 - 5e-11)}) {
    for (const auto& periodic : std::vector<std::array<bool, 3>>{{true, true, true},
                                                                 {true, true, false},
                                                                 {false, false, false}}) {
      CAPTURE(m);
      CAPTURE(periodic[2]);
      const Domain d{Vec3::Zero(), Vec3::Constant(m * reach), periodic};
      CellList cells;
      // A throw-away update gives the edge the search will use for this radius.
      cells.update(make_particles({Vec3::Zero(), Vec3::Zero()}, {radius_m, radius_m}), d, gap_m);
      const double edge = cells.cell_edge_m(0);
      std::vector<Vec3> x;
      const auto half_cells = static_cast<int>(2 * cells.cell_counts()[0]);
      for (int i = 0; i <= half_cells; ++i) {
        for (int j = 0; j <= half_cells; j += 2) {
          for (int k = 0; k <= half_cells; k += 3) {
            x.emplace_back(Vec3(i, j, k) * (0.5 * edge));
          }
        }
      }
      x.push_back(d.hi());                                       // on the upper corner
      x.push_back(Vec3(reach, 0.0, 0.0));                        // exactly at reach from x[0]
      x.push_back(Vec3(0.0, reach * (1.0 - 1e-15), 0.0));        // just inside reach of x[0]
      // A pair just inside reach whose first centre sits just below the first cell face: in
      // adjacent cells only if the edge is at least the reach.
      const Vec3 below_face(edge * (1.0 - 1e-13), 0.3 * edge, 0.3 * edge);
      x.push_back(below_face);
      x.push_back(below_face + Vec3(reach * (1.0 - 1e-14), 0.0, 0.0));
      const std::vector<double> r(x.size(), radius_m);
      const Particles p = make_particles(x, r);
      CHECK(check_all_searches(p, d, gap_m, 0.3e-6) > 0);
    }
  }
}

TEST_CASE("a dense periodic suspension (phi ~ 0.3) and a dilute huge box give AllPairs' set") {
  const Domain dense = box(Vec3::Constant(100e-6), {true, true, false});
  const Particles p = random_particles(2000, dense, r_min_m, 7);
  CHECK(check_all_searches(p, dense, 0.0, 1e-6) > 1000);

  // 40 particles in a 1 m box: the grid is capped at max(64, 4N) cells, and stays exact.
  const Domain huge{Vec3::Zero(), Vec3::Constant(1.0), {true, true, true}};
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int k = 0; k < 40; ++k) {
    x.emplace_back(0.025 * k, 0.5 + 1e-6 * k, 0.999999);
    r.push_back(3e-6);
  }
  // x[0] is at (0, 0.5, 0.999999): this one is 2.2 um from it through the x and z faces at once.
  x.emplace_back(1.0 - 1e-6, 0.5, 1e-6);
  r.push_back(3e-6);
  const Particles sparse = make_particles(x, r);
  CellList cells;
  cells.update(sparse, huge, 0.0);
  const auto c = cells.cell_counts();
  CHECK(c[0] * c[1] * c[2] <= 164);
  CHECK(check_all_searches(sparse, huge, 0.0, 1e-6) == 1);
}

TEST_CASE("deterministic order, reused buffers, and i < j in every pair") {
  const Domain d = box(Vec3(60e-6, 45e-6, 30e-6), {true, false, true});
  const Particles p = random_particles(400, d, r_min_m, 11);
  CellList a;
  CellList b;
  a.update(p, d, 0.2e-6);
  b.update(p, d, 0.2e-6);
  REQUIRE(a.pairs().size() == b.pairs().size());
  CHECK(std::equal(a.pairs().begin(), a.pairs().end(), b.pairs().begin()));
  const auto* storage = a.pairs().data();
  a.update(p, d, 0.2e-6);
  CHECK(a.pairs().data() == storage);  // steady state: the pair buffer is reused
  CHECK(std::equal(a.pairs().begin(), a.pairs().end(), b.pairs().begin()));
  CHECK(std::all_of(a.pairs().begin(), a.pairs().end(), [](const auto& q) { return q.i < q.j; }));
}

TEST_CASE("bad input: a negative or non-finite gap, a non-finite position") {
  const Domain d = box(Vec3::Constant(50e-6), {true, true, false});
  Particles p = random_particles(5, d, r_min_m, 3);
  CellList cells;
  CHECK_THROWS_WITH_AS(cells.update(p, d, -1e-6), doctest::Contains("gap_m = -1e-06"),
                       mrfluid::InvalidArgument);
  CHECK_THROWS_AS(cells.update(p, d, NAN), mrfluid::InvalidArgument);
  AllPairs all;
  CHECK_THROWS_WITH_AS(all.update(p, d, -1e-6), doctest::Contains("AllPairs::update gap_m"),
                       mrfluid::InvalidArgument);
  p.position()[2] = Vec3(NAN, 0.0, 0.0);
  CHECK_THROWS_WITH_AS(cells.update(p, d, 0.0), doctest::Contains("particle 2 position_m"),
                       mrfluid::InvalidArgument);
}
