// The storage orders (neighbour/spatial_order.hpp): permutations; the Morton keys against an
// independent bit-by-bit interleaving written here, the cell order against a (z, y, x) tuple
// comparison; ties in storage order; the locality it is
// for (a shuffled lattice's neighbours end up close in memory); a simulation after the
// reorder keeps its physics (the same trajectory by id, to rounding of the pair order); and
// the errors for bad input.
#include "neighbour_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/core/error.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/spatial_order.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

using namespace mrfluid;

namespace {

/// Morton key by the definition: bit b of x, y, z goes to bit 3b, 3b + 1, 3b + 2.
std::uint64_t reference_key(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  std::uint64_t key = 0;
  for (int b = 0; b < 21; ++b) {
    key |= ((x >> b) & 1U) << (3 * b);
    key |= ((y >> b) & 1U) << (3 * b + 1);
    key |= ((z >> b) & 1U) << (3 * b + 2);
  }
  return key;
}

constexpr double kSpacing = 10e-6;  ///< the lattice's [m]

/// The periodic box of an m^3 lattice.
Domain lattice_box(int m) { return Domain{Vec3::Zero(), Vec3::Constant(m * kSpacing), {true, true, true}}; }

/// An m^3 simple-cubic lattice of spacing 10 um (radius 4 um) in lattice_box(m), stored in a
/// shuffled order.
Particles shuffled_lattice(int m, unsigned seed) {
  const double spacing = kSpacing;
  std::vector<Vec3> x;
  for (int k = 0; k < m * m * m; ++k) {
    x.emplace_back((k % m + 0.5) * spacing, ((k / m) % m + 0.5) * spacing, (k / (m * m) + 0.5) * spacing);
  }
  std::mt19937 rng(seed);
  std::shuffle(x.begin(), x.end(), rng);
  Particles p;
  for (const Vec3& c : x) {
    p.add({.position_m = c, .velocity_m_s = Vec3::Zero(), .radius_m = 4e-6, .density_kg_m3 = 7870.0});
  }
  return p;
}

/// Mean |slot(i) - slot(j)| over lattice neighbours (centres one spacing apart).
double mean_slot_distance(const Particles& p, const Domain& d) {
  double sum = 0.0;
  std::size_t count = 0;
  for (Index i = 0; i < p.size(); ++i) {
    for (Index j = i + 1; j < p.size(); ++j) {
      if (d.minimum_image(p.position()[j] - p.position()[i]).norm() < 11e-6) {
        sum += static_cast<double>(j - i);
        ++count;
      }
    }
  }
  return sum / static_cast<double>(count);
}

}  // namespace

TEST_CASE("morton::key interleaves as the bit-by-bit definition") {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::uint64_t x = rng() & 0x1fffffU, y = rng() & 0x1fffffU, z = rng() & 0x1fffffU;
    CHECK(neighbour::morton::key(x, y, z) == reference_key(x, y, z));
  }
  CHECK(neighbour::morton::key(0x1fffff, 0x1fffff, 0x1fffff) == (std::uint64_t{1} << 63) - 1);
}

TEST_CASE("morton_order is a permutation sorted by the cells' keys, ties in storage order") {
  const std::vector<double> r(600, 2e-6);
  Domain d{Vec3(-1e-4, 0, 2e-5), Vec3(1e-4, 5e-5, 9e-5), {true, false, false}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x;
  for (std::size_t k = 0; k < r.size(); ++k) {
    x.push_back(d.lo() + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(d.length()));
  }
  x[7] = d.hi();  // a centre on the upper faces: clamped into the last cells
  const Particles p = neighbour_test::make_particles(x, r);
  const double cell = 7e-6;
  const std::vector<Index> order = neighbour::morton_order(p, d, cell);
  REQUIRE(order.size() == p.size());
  std::vector<Index> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (Index k = 0; k < sorted.size(); ++k) REQUIRE(sorted[k] == k);
  // Keys computed here: cells of edge L / ceil(L / cell) along each axis.
  auto key_of = [&](Index i) {
    std::uint64_t c[3];
    for (int k = 0; k < 3; ++k) {
      const double cells = std::ceil(d.length()[k] / cell);
      const double f = std::floor((p.position()[i][k] - d.lo()[k]) / (d.length()[k] / cells));
      c[k] = static_cast<std::uint64_t>(std::clamp(f, 0.0, cells - 1));
    }
    return reference_key(c[0], c[1], c[2]);
  };
  for (Index k = 1; k < order.size(); ++k) {
    const std::uint64_t before = key_of(order[k - 1]), after = key_of(order[k]);
    CHECK(before <= after);
    if (before == after) CHECK(order[k - 1] < order[k]);
  }
  // cell_order: the same cells, row-major with x fastest, as a tuple comparison (z, y, x).
  auto cell_of = [&](Index i) {
    std::array<double, 3> c{};
    for (int k = 0; k < 3; ++k) {
      const double cells = std::ceil(d.length()[k] / cell);
      c[static_cast<std::size_t>(k)] =
          std::clamp(std::floor((p.position()[i][k] - d.lo()[k]) / (d.length()[k] / cells)), 0.0, cells - 1);
    }
    return std::array<double, 3>{c[2], c[1], c[0]};
  };
  const std::vector<Index> rows = neighbour::cell_order(p, d, cell);
  REQUIRE(rows.size() == p.size());
  for (Index k = 1; k < rows.size(); ++k) {
    const auto before = cell_of(rows[k - 1]), after = cell_of(rows[k]);
    CHECK(before <= after);
    if (before == after) CHECK(rows[k - 1] < rows[k]);
  }
}

TEST_CASE("the Morton order brings a shuffled lattice's neighbours close in memory") {
  const Domain d = lattice_box(16);
  Particles p = shuffled_lattice(16, 9);  // 4096 spheres
  const double shuffled = mean_slot_distance(p, d);
  p.reorder(neighbour::morton_order(p, d, 10e-6));
  const double sorted = mean_slot_distance(p, d);
  // Shuffled: about N/3 apart. In Morton order a neighbour along x is mostly the next cell, along
  // z mostly within a few octants; periodic images across the box are the far ones.
  CHECK(shuffled > 1000.0);
  CHECK(sorted < shuffled / 4.0);
  // In cell order (one sphere per cell: the lattice's row-major order) a neighbour along x is
  // the next slot, along y 16 and along z 256 slots away, except across the periodic faces
  // (1 in 16 pairs per axis), 15, 240 and 3840 away. (Morton order has the same mean on a
  // 2^k lattice: along each axis the key differences telescope to the same sums.)
  p.reorder(neighbour::cell_order(p, d, 10e-6));
  const double rows = mean_slot_distance(p, d);
  CHECK(rows == doctest::Approx((15.0 / 16.0 * (1 + 16 + 256) + 1.0 / 16.0 * (15 + 240 + 3840)) / 3.0));
  MESSAGE("mean slot distance of lattice neighbours: shuffled " << shuffled << ", Morton " << sorted << ", cells "
                                                               << rows);
}

TEST_CASE("a contact scene reordered before its Simulation is built keeps its trajectory by id") {
  // Two runs from the same particles, one in Morton order: the same physics, so the same
  // positions by id to rounding (the pair loop adds forces in another order).
  std::vector<Vec3> x;
  std::vector<double> r;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Domain d{Vec3::Zero(), Vec3::Constant(6e-5), {true, true, true}};
  for (int k = 0; k < 6 * 6 * 6; ++k) {
    x.emplace_back(((k % 6) + 0.5 + 0.1 * u(rng)) * 1e-5, ((k / 6 % 6) + 0.5 + 0.1 * u(rng)) * 1e-5,
                   ((k / 36) + 0.5 + 0.1 * u(rng)) * 1e-5);
    r.push_back(4.5e-6 + 1e-6 * u(rng));
  }
  Particles a = neighbour_test::make_particles(x, r);
  for (Index i = 0; i < a.size(); ++i) a.velocity()[i] = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 0.1;
  Particles b = a;
  b.reorder(neighbour::morton_order(b, d, 1.2e-5));
  const contact::SpringDashpotParameters law{.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = 1e-6,
                                             .tangential_stiffness_N_m = 3.0, .tangential_damping_N_s_m = 1e-6,
                                             .friction_coefficient = 0.5};
  using Sim = Simulation<VelocityVerlet, neighbour::VerletList<>, Forces<contact::LinearSpringDashpot>>;
  Sim sa{std::move(a), d, Forces<contact::LinearSpringDashpot>{contact::LinearSpringDashpot{law}}, {.time_step_s = 5e-8},
         neighbour::VerletList<>{1e-6}};
  Sim sb{std::move(b), d, Forces<contact::LinearSpringDashpot>{contact::LinearSpringDashpot{law}}, {.time_step_s = 5e-8},
         neighbour::VerletList<>{1e-6}};
  sa.run(400);
  sb.run(400);
  std::vector<Vec3> xa(sa.particles().size()), xb(xa.size());
  for (Index i = 0; i < xa.size(); ++i) {
    xa[sa.particles().id()[i]] = sa.particles().position()[i] + sa.particles().image()[i].cast<double>().cwiseProduct(d.length());
    xb[sb.particles().id()[i]] = sb.particles().position()[i] + sb.particles().image()[i].cast<double>().cwiseProduct(d.length());
  }
  double largest = 0.0;
  for (Index k = 0; k < xa.size(); ++k) largest = std::max(largest, (xa[k] - xb[k]).norm());
  // Rounding of the summation order, grown over 400 steps of a few contacts: far below 1e-6 of
  // the 10 um spacing. (A permutation mixed up would move spheres by whole microns.)
  CHECK(largest < 1e-12);
  CHECK(sa.energy().total_J() == doctest::Approx(sb.energy().total_J()).epsilon(1e-9));
}

TEST_CASE("morton_order refuses a cell edge that is not a positive finite length") {
  const Particles p = neighbour_test::make_particles({Vec3::Zero()}, {1e-6});
  const Domain d{Vec3::Constant(-1e-5), Vec3::Constant(1e-5), {false, false, false}};
  CHECK_THROWS_WITH_AS(static_cast<void>(neighbour::morton_order(p, d, 0.0)),
                       doctest::Contains("morton_order cell_m [m]"), InvalidArgument);
  CHECK_THROWS_AS(static_cast<void>(neighbour::morton_order(p, d, -1.0)), InvalidArgument);
  CHECK_THROWS_AS(static_cast<void>(neighbour::morton_order(p, d, std::nan(""))), InvalidArgument);
  CHECK_THROWS_WITH_AS(static_cast<void>(neighbour::cell_order(p, d, 0.0)), doctest::Contains("cell_order cell_m [m]"),
                       InvalidArgument);
}
