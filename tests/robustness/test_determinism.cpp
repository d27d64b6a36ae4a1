// Determinism (issue 8): the same inputs and seed give bit-identical trajectories, and a seed
// means the same particles on every standard library: the generator and the placement use the
// library's own arithmetic (core/random.hpp), checked here against xoshiro256** and splitmix64
// re-implemented from the published reference algorithms (Blackman & Vigna 2018; Steele, Lea &
// Flood 2014), not against the code under test.
#include <doctest/doctest.h>

#include "../magnetic/dipole_test_support.hpp"
#include "restart_support.hpp"

#include <mrfluid/core/random.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/wall_image_sum.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

using namespace mrfluid;
using mrfluid::test::bitwise_equal;

namespace {

/// Reference xoshiro256**, seeded as the library documents (four splitmix64 outputs).
class ReferenceXoshiro {
 public:
  explicit ReferenceXoshiro(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& w : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// [0, 1) from the top 53 bits: (x >> 11) * 2^-53, exact in double.
  double uniform() { return static_cast<double>(next() >> 11) / 9007199254740992.0; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace

TEST_CASE("the generator's draws from a seed match an independent xoshiro256** + splitmix64") {
  // Pinned values (computed with Python integers from the reference C code's algorithm) for
  // seed 1, so a change of seeding is caught even if both implementations drifted together.
  Random pinned(1);
  CHECK(pinned.next() == 0xb3f2af6d0fc710c5ULL);
  CHECK(pinned.next() == 0x853b559647364ceaULL);
  CHECK(pinned.next() == 0x92f89756082a4514ULL);
  for (const std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xffffffffffffffffULL}) {
    Random library(seed);
    ReferenceXoshiro reference(seed);
    bool bits_equal = true, uniforms_equal = true;
    for (int k = 0; k < 1000; ++k) bits_equal = bits_equal && library.next() == reference.next();
    for (int k = 0; k < 1000; ++k) uniforms_equal = uniforms_equal && library.uniform() == reference.uniform();
    CHECK_MESSAGE(bits_equal, "seed " << seed);
    CHECK_MESSAGE(uniforms_equal, "seed " << seed);
  }
}

TEST_CASE("random placement is the reference stream mapped onto the box, no std:: distribution") {
  // The first sphere of a packing is the first three draws, z first, then y, then x (the
  // order is fixed in the code, not left to the compiler's order of evaluating arguments), each
  // mapped affinely onto the extent its centre may take: lo + a (+ clearance on the bounded axis)
  // to hi - a.
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  const double a = 5e-6, clearance = 2.5e-7;
  const std::vector<double> radii(3, a);
  const auto centres = random_packing(box, radii, {.seed = 7, .surface_clearance_m = clearance});
  ReferenceXoshiro reference(7);
  const double lo_z = a + clearance, hi_z = 1e-4 - a - clearance;
  const double z = lo_z + (hi_z - lo_z) * reference.uniform();
  const double y = 0.0 + (1e-4 - 0.0) * reference.uniform();
  const double x = 0.0 + (1e-4 - 0.0) * reference.uniform();
  CHECK(centres[0][0] == x);
  CHECK(centres[0][1] == y);
  CHECK(centres[0][2] == z);
}

TEST_CASE("the paper scene with history force run twice from one seed: bit-identical trajectories") {
  const paper::Config c;
  struct Trajectory {
    std::vector<Vec3> positions, velocities, moments;
  };
  auto record = [&](Trajectory& t) {
    return every(10, [&t](const Snapshot& s) {
      const auto x = s.particles.position();
      const auto v = s.particles.velocity();
      const auto m = s.particles.magnetic_moment();
      t.positions.insert(t.positions.end(), x.begin(), x.end());
      t.velocities.insert(t.velocities.end(), v.begin(), v.end());
      t.moments.insert(t.moments.end(), m.begin(), m.end());
    });
  };
  Trajectory first, second;
  auto a = mrfluid::test::paper_simulation_with_history(c, 0.1 * paper::Config::radius_m);
  a.run(60, record(first));
  auto b = mrfluid::test::paper_simulation_with_history(c, 0.1 * paper::Config::radius_m);
  b.run(60, record(second));
  REQUIRE(first.positions.size() == 7 * static_cast<std::size_t>(paper::Config::particles));
  CHECK(bitwise_equal<Vec3>(first.positions, second.positions));
  CHECK(bitwise_equal<Vec3>(first.velocities, second.velocities));
  CHECK(bitwise_equal<Vec3>(first.moments, second.moments));
  CHECK(bitwise_equal<Vec3>(a.particles().force(), b.particles().force()));
  CHECK(mrfluid::test::same_history(a, b));
  // ...and another seed is another run (the comparison is not vacuous).
  paper::Config other = c;
  other.seed = 2;
  auto d = mrfluid::test::paper_simulation_with_history(other, 0.1 * paper::Config::radius_m);
  CHECK_FALSE(bitwise_equal<Vec3>(d.particles().position(), a.particles().position()));
}

TEST_CASE("dense dipole products and energies do not depend on where the caller's arrays sit") {
  // Eigen starts the packets of a product over a Map at the first aligned element, so that a
  // product over the caller's array would sum in an order set by the array's address. Offsets
  // of 0-3 Vec3 (24 bytes each) from one allocation put the array at every residue modulo 16
  // and 32 bytes (the SSE2 and AVX packets): every result must repeat to the last bit.
  using magnetic::PointDipole;
  const Domain slab{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  const Particles p = magnetic::test_support::random_spheres(40, 1e-4, 11);
  const Index n = p.size();
  std::vector<Vec3> moments(n);
  for (Index i = 0; i < n; ++i) {
    moments[i] = 1e-11 * Vec3(std::sin(1.0 + i), std::cos(2.0 * i), 1.0 + 0.1 * std::sin(3.0 * i));
  }
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &slab, &flags};
  magnetic::WallImageSum<PointDipole> walls{magnetic::WallImageParameters{}};
  walls.prepare(p, slab, ctx);
  magnetic::SlabEwaldSum<PointDipole> ewald;
  ewald.prepare(p, slab, ctx);
  REQUIRE(flags.size() == 0);

  struct Results {
    std::vector<Vec3> wall_field, ewald_force;
    double ewald_energy_J = 0.0;
  };
  auto evaluate_at = [&](Index offset) {
    std::vector<Vec3> m_storage(n + 4, Vec3::Zero()), h_storage(n + 4, Vec3::Zero()), f_storage(n + 4, Vec3::Zero());
    std::copy(moments.begin(), moments.end(), m_storage.begin() + static_cast<std::ptrdiff_t>(offset));
    const std::span<const Vec3> m(m_storage.data() + offset, n);
    const std::span<Vec3> h(h_storage.data() + offset, n);
    const std::span<Vec3> f(f_storage.data() + offset, n);
    Results r;
    walls.apply(p, slab, m, h);
    r.wall_field.assign(h.begin(), h.end());
    r.ewald_energy_J = ewald.add_forces(p, slab, m, f, ctx);
    r.ewald_force.assign(f.begin(), f.end());
    return r;
  };
  const Results reference = evaluate_at(0);
  CHECK(reference.ewald_energy_J != 0.0);
  for (Index offset = 1; offset < 4; ++offset) {
    CAPTURE(offset);
    const Results r = evaluate_at(offset);
    CHECK(bitwise_equal<Vec3>(r.wall_field, reference.wall_field));
    CHECK(bitwise_equal<Vec3>(r.ewald_force, reference.ewald_force));
    CHECK(std::bit_cast<std::uint64_t>(r.ewald_energy_J) == std::bit_cast<std::uint64_t>(reference.ewald_energy_J));
  }
}
