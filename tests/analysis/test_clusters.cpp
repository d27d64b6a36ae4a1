// Contact bonds and clusters (§3.2 rule), chain orientation and spanning clusters, on hand-built
// configurations and against an independent flood fill on random ones.
#include "analysis_test_support.hpp"

#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/analysis/chains.hpp>
#include <mrfluid/analysis/clusters.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <random>
#include <set>
#include <vector>

using namespace analysis_test;
using mrfluid::Index;
using mrfluid::Vec3;
using mrfluid::test::relative;
namespace an = mrfluid::analysis;

namespace {
constexpr double degree = 3.14159265358979323846 / 180.0;

/// A straight chain of n touching spheres (gap `gap_rel` x diameter) from `start` along `direction`.
std::vector<Vec3> chain(const Vec3& start, const Vec3& direction, int n, double gap_rel = 0.0) {
  std::vector<Vec3> x;
  for (int k = 0; k < n; ++k) x.push_back(start + k * (1.0 + gap_rel) * diameter_m * direction.normalized());
  return x;
}
void add_all(mrfluid::Particles& p, const std::vector<Vec3>& xs) {
  for (const auto& x : xs) add_sphere(p, x);
}
}  // namespace

TEST_CASE("a chain plus isolated particles: one cluster, isolated particles get -1") {
  mrfluid::Particles p;
  add_all(p, chain(Vec3(2e-5, 5e-5, 1e-5), Vec3::UnitZ(), 5, 0.05));  // gaps 5% < 8%: one chain
  add_sphere(p, Vec3(7e-5, 2e-5, 5e-5));                                   // isolated
  add_sphere(p, Vec3(7e-5, 7e-5, 5e-5));                                   // isolated
  const auto domain = paper_box();
  const auto bonds = an::contact_bonds_all_pairs(p, domain);
  CHECK(bonds.size() == 4);
  const auto c = an::find_clusters(p, bonds);
  CHECK(c.n_clusters() == 1);
  CHECK(c.cluster_sizes[0] == 5);
  CHECK(c.particles_in_clusters() == 5);
  CHECK(c.mean_cluster_size() == 5.0);
  for (Index i = 0; i < 5; ++i) CHECK(c.cluster_of_particle[i] == 0);
  CHECK(c.cluster_of_particle[5] == -1);
  CHECK(c.cluster_of_particle[6] == -1);
  // The candidate-pair path with every pair as a candidate finds the same bonds.
  const auto records = every_pair(p);
  CHECK(an::contact_bonds(p, domain, records).size() == 4);
}

TEST_CASE("two chains of 3 and 2: two clusters, mean size 2.5; no particles: no clusters, mean 0") {
  mrfluid::Particles p;
  add_all(p, chain(Vec3(2e-5, 2e-5, 3e-5), Vec3::UnitZ(), 3));
  add_all(p, chain(Vec3(6e-5, 6e-5, 3e-5), Vec3(1, 0, 1), 2));
  const auto c = an::find_clusters(p, an::contact_bonds_all_pairs(p, paper_box()));
  REQUIRE(c.n_clusters() == 2);
  CHECK(c.cluster_sizes[0] == 3);  // ids 0..2 hold the smallest id
  CHECK(c.cluster_sizes[1] == 2);
  CHECK(c.mean_cluster_size() == doctest::Approx(2.5).epsilon(1e-15));
  CHECK(c.largest_cluster_size() == 3);

  const mrfluid::Particles none;
  const auto empty = an::find_clusters(none, std::vector<an::ContactBond>{});
  CHECK(empty.n_clusters() == 0);
  CHECK(empty.mean_cluster_size() == 0.0);
}

TEST_CASE("a chain wrapping across the periodic x boundary is one cluster (and not in a closed box)") {
  // Four spheres along x with centre spacing d, starting 1.5 d before the upper x face: the third
  // and fourth lie past the face and are wrapped to the lower side.
  mrfluid::Particles p;
  const double x0 = box_m - 1.5 * diameter_m;
  for (int k = 0; k < 4; ++k) add_sphere(p, Vec3(std::fmod(x0 + k * diameter_m, box_m), 5e-5, 5e-5));
  CHECK(p.position()[2].x() < 1e-5);  // really wrapped
  const auto periodic = an::find_clusters(p, an::contact_bonds_all_pairs(p, paper_box()));
  CHECK(periodic.n_clusters() == 1);
  CHECK(periodic.cluster_sizes[0] == 4);
  const auto bonds = an::contact_bonds_all_pairs(p, paper_box());
  for (const auto& b : bonds) CHECK(b.separation_m.norm() == relative(diameter_m, 1e-12));
  const auto closed = an::find_clusters(p, an::contact_bonds_all_pairs(p, closed_box()));
  CHECK(closed.n_clusters() == 2);  // the two halves, no longer joined across the face
}

TEST_CASE("the 8% threshold: just below is a contact, just above is not; overlaps are contacts") {
  const auto domain = paper_box();
  auto pair_at_gap = [&](double gap_rel) {
    return spheres({Vec3(5e-5, 5e-5, 3e-5), Vec3(5e-5, 5e-5, 3e-5 + (1.0 + gap_rel) * diameter_m)});
  };
  CHECK(an::contact_bonds_all_pairs(pair_at_gap(0.0799), domain).size() == 1);
  CHECK(an::contact_bonds_all_pairs(pair_at_gap(0.0801), domain).empty());
  CHECK(an::contact_bonds_all_pairs(pair_at_gap(-0.1), domain).size() == 1);
  // A parameter: at 20% the 0.0801 pair is a contact; at 0 only overlaps count.
  CHECK(an::contact_bonds_all_pairs(pair_at_gap(0.0801), domain, 0.2).size() == 1);
  CHECK(an::contact_bonds_all_pairs(pair_at_gap(0.001), domain, 0.0).empty());
  CHECK(an::contact_bonds_all_pairs(pair_at_gap(-0.001), domain, 0.0).size() == 1);
  const auto b = an::contact_bonds_all_pairs(pair_at_gap(0.05), domain);
  REQUIRE(b.size() == 1);
  CHECK(b[0].surface_gap_m == relative(0.05 * diameter_m, 1e-9));
  CHECK(b[0].mean_diameter_m == relative(diameter_m, 1e-15));
  CHECK_THROWS_WITH_AS((void)an::contact_bonds_all_pairs(pair_at_gap(0.0), domain, -0.1),
                       doctest::Contains("gap_fraction = -0.1"), mrfluid::InvalidArgument);
}

TEST_CASE("unequal spheres: the threshold is 8% of the mean diameter R_i + R_j") {
  const double r1 = 5e-6, r2 = 10e-6, mean_diameter = r1 + r2;  // threshold 1.2e-6 m
  auto pair = [&](double gap) {
    mrfluid::Particles p;
    add_sphere(p, Vec3(5e-5, 5e-5, 3e-5), r1);
    add_sphere(p, Vec3(5e-5, 5e-5, 3e-5 + mean_diameter + gap), r2);
    return p;
  };
  CHECK(an::contact_bonds_all_pairs(pair(1.1e-6), paper_box()).size() == 1);
  CHECK(an::contact_bonds_all_pairs(pair(1.3e-6), paper_box()).empty());
  CHECK(an::required_neighbour_gap_m(pair(0.0)) == relative(0.08 * 2 * r2, 1e-15));
}

TEST_CASE("cluster ids follow the smallest particle id, whatever the storage order") {
  mrfluid::Particles p;
  add_all(p, chain(Vec3(2e-5, 2e-5, 3e-5), Vec3::UnitZ(), 2));  // ids 0, 1
  add_all(p, chain(Vec3(6e-5, 6e-5, 3e-5), Vec3::UnitZ(), 3));  // ids 2, 3, 4
  const std::vector<Index> order{4, 3, 2, 1, 0};
  p.reorder(order);  // slot 0 now holds id 4
  const auto c = an::find_clusters(p, an::contact_bonds_all_pairs(p, paper_box()));
  REQUIRE(c.n_clusters() == 2);
  CHECK(c.cluster_sizes[0] == 2);  // the cluster of id 0
  CHECK(c.cluster_sizes[1] == 3);
  for (Index i = 0; i < p.size(); ++i) CHECK(c.cluster_of_particle[i] == (p.id()[i] <= 1 ? 0 : 1));
}

TEST_CASE("random dense configurations: clusters equal an independent flood fill") {
  std::mt19937_64 rng(20250611);
  std::uniform_real_distribution<double> u(0.0, box_m);
  for (int trial = 0; trial < 3; ++trial) {
    mrfluid::Particles p;
    for (int k = 0; k < 300; ++k) add_sphere(p, Vec3(u(rng), u(rng), 0.05 * box_m + 0.9 * u(rng)));
    const auto domain = paper_box();
    // Independent adjacency with its own minimum image and threshold.
    const Index n = p.size();
    std::vector<std::vector<Index>> adjacent(n);
    for (Index i = 0; i < n; ++i) {
      for (Index j = i + 1; j < n; ++j) {
        Vec3 d = p.position()[j] - p.position()[i];
        for (int k = 0; k < 2; ++k) d[k] -= box_m * std::round(d[k] / box_m);
        if (d.norm() < 1.08 * diameter_m) {
          adjacent[i].push_back(j);
          adjacent[j].push_back(i);
        }
      }
    }
    std::vector<int> component(n, -1);
    std::vector<Index> sizes;
    for (Index s = 0; s < n; ++s) {
      if (component[s] >= 0 || adjacent[s].empty()) continue;
      const int label = static_cast<int>(sizes.size());
      std::queue<Index> q;
      q.push(s);
      component[s] = label;
      Index size = 0;
      while (!q.empty()) {
        const Index a = q.front();
        q.pop();
        ++size;
        for (const Index b : adjacent[a]) {
          if (component[b] < 0) {
            component[b] = label;
            q.push(b);
          }
        }
      }
      sizes.push_back(size);
    }
    const auto all = an::contact_bonds_all_pairs(p, domain);
    const auto records = every_pair(p);
    const auto from_pairs = an::contact_bonds(p, domain, records);
    CHECK(all.size() == from_pairs.size());
    const auto c = an::find_clusters(p, from_pairs);
    REQUIRE(c.n_clusters() == sizes.size());
    CHECK(sizes.size() > 5);  // the test exercises real clusters
    // Same partition: identical labels up to renaming (ids equal indices here, labelled in order).
    std::map<int, int> rename;
    for (Index i = 0; i < n; ++i) {
      if (component[i] < 0) {
        CHECK(c.cluster_of_particle[i] == -1);
        continue;
      }
      const auto [it, inserted] = rename.emplace(component[i], c.cluster_of_particle[i]);
      CHECK(it->second == c.cluster_of_particle[i]);
    }
    std::vector<Index> a = sizes, b = c.cluster_sizes;
    CHECK(a == b);  // both labelled by first (smallest) member
  }
}

TEST_CASE("bond orientation: a vertical chain has alignment 1 and no tilt") {
  mrfluid::Particles p;
  add_all(p, chain(Vec3(5e-5, 5e-5, 1e-5), Vec3::UnitZ(), 6));
  const auto o = an::bond_orientation(an::contact_bonds_all_pairs(p, paper_box()));
  CHECK(o.n_bonds == 5);
  CHECK(o.z_alignment == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(o.n_near_vertical == 5);
  CHECK(std::abs(o.tilt_deg) < 1e-10);
}

TEST_CASE("bond orientation: chains tilted by a known angle, either bond orientation") {
  for (const double theta_deg : {20.0, -15.0, 44.0}) {
    mrfluid::Particles p;
    const Vec3 direction(std::sin(theta_deg * degree), 0.0, std::cos(theta_deg * degree));
    add_all(p, chain(Vec3(5e-5, 5e-5, 1e-5), direction, 5, 0.02));
    const auto bonds = an::contact_bonds_all_pairs(p, paper_box());
    REQUIRE(bonds.size() == 4);
    const auto o = an::bond_orientation(bonds);
    CHECK(o.z_alignment == doctest::Approx(std::cos(theta_deg * degree)).epsilon(1e-12));
    CHECK(o.tilt_deg == doctest::Approx(theta_deg).epsilon(1e-10));
    // Bonds pointing downwards (j below i) are oriented upwards first: same tilt.
    auto flipped = bonds;
    for (auto& b : flipped) b.separation_m = -b.separation_m;
    CHECK(an::bond_orientation(flipped).tilt_deg == doctest::Approx(theta_deg).epsilon(1e-10));
  }
  // A bond tilted 60 deg counts for the alignment but not for the tilt; one tilted only towards
  // y has no x tilt.
  std::vector<an::ContactBond> bonds(2);
  bonds[0].separation_m = Vec3(std::sin(60 * degree), 0, std::cos(60 * degree));
  bonds[1].separation_m = Vec3(0, std::sin(30 * degree), std::cos(30 * degree));
  const auto o = an::bond_orientation(bonds);
  CHECK(o.n_bonds == 2);
  CHECK(o.z_alignment == doctest::Approx((0.5 + std::cos(30 * degree)) / 2).epsilon(1e-14));
  CHECK(o.n_near_vertical == 1);
  CHECK(std::abs(o.tilt_deg) < 1e-12);
  const auto nothing = an::bond_orientation({});
  CHECK(std::isnan(nothing.z_alignment));
  CHECK(std::isnan(nothing.tilt_deg));
  CHECK_THROWS_AS((void)an::bond_orientation(bonds, 90.0), mrfluid::InvalidArgument);
}

TEST_CASE("isotropic random bonds: alignment 0.5, tilt 0, near-vertical fraction 1 - cos 45") {
  // For isotropic unit vectors |n_z| is uniform on [0, 1]: mean 1/2, standard deviation
  // 1/sqrt(12). Tolerances: 5 standard errors of the sample means.
  constexpr std::size_t n = 200000;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<an::ContactBond> bonds(n);
  for (auto& b : bonds) b.separation_m = Vec3(g(rng), g(rng), g(rng)) * diameter_m;
  const auto o = an::bond_orientation(bonds);
  CHECK(o.n_bonds == n);
  const double alignment_error = 1.0 / std::sqrt(12.0 * n);
  CHECK(std::abs(o.z_alignment - 0.5) < 5 * alignment_error);
  const double p_vertical = 1.0 - std::cos(45 * degree);
  const double fraction = static_cast<double>(o.n_near_vertical) / n;
  CHECK(std::abs(fraction - p_vertical) < 5 * std::sqrt(p_vertical * (1 - p_vertical) / n));
  // The tilt of near-vertical bonds has |tilt| <= 45 deg, so its standard deviation is below
  // 45 deg; its mean must be 0 within 5 x 45 / sqrt(n_near_vertical).
  CHECK(std::abs(o.tilt_deg) < 5 * 45.0 / std::sqrt(static_cast<double>(o.n_near_vertical)));
}

TEST_CASE("spanning clusters: a chain from wall to wall spans, one that stops short does not") {
  const auto walls = an::WallPositions::from_domain(paper_box());
  CHECK(walls.lower_z_m == 0.0);
  CHECK(walls.upper_z_m == box_m);
  // Ten touching spheres fill the 0.1 mm gap exactly: z = 5, 15, ..., 95 um.
  mrfluid::Particles p;
  add_all(p, chain(Vec3(2e-5, 2e-5, radius_m), Vec3::UnitZ(), 10));
  // Nine spheres from the lower wall: the top one is a whole diameter below the upper wall.
  add_all(p, chain(Vec3(7e-5, 7e-5, radius_m), Vec3::UnitZ(), 9));
  const auto c = an::find_clusters(p, an::contact_bonds_all_pairs(p, paper_box()));
  REQUIRE(c.n_clusters() == 2);
  CHECK(an::spanning_clusters(p, c, walls) == 1);
  // Walls given as parameters: with the upper wall lowered to the short chain's top it spans too.
  CHECK(an::spanning_clusters(p, c, an::WallPositions{0.0, 9 * diameter_m}) == 2);
  CHECK_THROWS_AS((void)an::spanning_clusters(p, c, an::WallPositions{1e-4, 0.0}), mrfluid::InvalidArgument);
}

TEST_CASE("wall touch: surface gap below 8% of the particle's own diameter") {
  const auto walls = an::WallPositions{0.0, box_m};
  const double r2 = 2 * radius_m;
  mrfluid::Particles p;
  add_sphere(p, Vec3(1e-5, 1e-5, radius_m + 0.079 * diameter_m));      // touches lower
  add_sphere(p, Vec3(3e-5, 1e-5, radius_m + 0.081 * diameter_m));      // does not
  add_sphere(p, Vec3(5e-5, 1e-5, box_m - radius_m - 0.079 * diameter_m));  // touches upper
  add_sphere(p, Vec3(7e-5, 1e-5, box_m - r2 - 0.15 * 2 * r2), r2);     // 15% of its diameter: no
  add_sphere(p, Vec3(9e-5, 1e-5, box_m - r2 - 0.07 * 2 * r2), r2);     // 7% of its diameter: yes
  const auto t = an::wall_touch(p, walls);
  CHECK(t.lower == std::vector<std::uint8_t>{1, 0, 0, 0, 0});
  CHECK(t.upper == std::vector<std::uint8_t>{0, 0, 1, 0, 1});
}
