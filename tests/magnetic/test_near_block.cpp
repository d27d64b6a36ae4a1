// The per-step pair loops of the near-field update (magnetic/near_block.hpp), against sums
// written here pair by pair with the kernels' own coupling (dipole.hpp): one Jacobi sweep and
// the pairs' force and energy changes, in both visiting orders (by pairs on one thread; gathered
// per particle), with the vectorized point-dipole path (kernels with point_dipole_beyond_m) and
// the generic one, on spheres of three radii in a periodic box, some overlapping.
#include <doctest/doctest.h>
#include <mrfluid/core/domain.hpp>
#include <mrfluid/magnetic/near_block.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;

namespace {

/// VolumeAveragedDipole without point_dipole_beyond_m: takes the generic (scalar) path.
struct OpaqueKernel {
  [[nodiscard]] DipoleCoupling coupling(double r, double a_i, double a_j) const noexcept {
    return VolumeAveragedDipole{}.coupling(r, a_i, a_j);
  }
};
static_assert(magnetic::detail::PointDipoleBeyond<VolumeAveragedDipole> && !magnetic::detail::PointDipoleBeyond<OpaqueKernel>);

constexpr double kBox_m = 60e-6;
const Domain kBox{Vec3::Zero(), Vec3::Constant(kBox_m), {true, true, false}};

struct Scene {
  std::vector<Vec3> x, m, held, base;
  std::vector<double> a, alpha;
  std::vector<magnetic::detail::NearPairAtSolve> pairs;
};

/// 40 spheres of radii 3, 4 and 5 um placed at random (overlaps allowed: a few pairs are inside
/// a + b, one pair nearly inside the other), every pair within 15 um of surface gap a near pair.
Scene scene() {
  Scene s;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 40; ++i) {
    s.x.emplace_back(kBox_m * u(rng), kBox_m * u(rng), kBox_m * u(rng));
    s.a.push_back((3.0 + (i % 3)) * 1e-6);
    s.alpha.push_back(4.0 * constants::pi * std::pow(s.a.back(), 3) * 0.99);
    s.m.emplace_back(1e-12 * (u(rng) - 0.5), 1e-12 * (u(rng) - 0.5), 1e-11 * u(rng));
    s.held.emplace_back(1e-12 * (u(rng) - 0.5), 1e-12 * (u(rng) - 0.5), 1e-11 * u(rng));
    s.base.emplace_back(1e3 * (u(rng) - 0.5), 1e3 * (u(rng) - 0.5), 3e4 * u(rng));
  }
  s.x[1] = s.x[0] + Vec3(0.5e-6, 0.2e-6, 0.0);  // a 3 um and a 4 um sphere, one nearly inside
  s.x[2] = s.x[3] + Vec3(6.5e-6, 0.0, 1.0e-6);  // overlapping (a + b = 8 um)
  for (std::uint32_t i = 0; i < s.x.size(); ++i) {
    for (std::uint32_t j = i + 1; j < s.x.size(); ++j) {
      const double r = kBox.minimum_image(s.x[j] - s.x[i]).norm();
      if (r - s.a[i] - s.a[j] < 15e-6) {
        s.pairs.push_back({i, j, Vec3(1e-13 * i, -2e-13 * j, 3e-13), 1e-18 * (i + j)});
      }
    }
  }
  return s;
}

/// alpha_i (base_i + sum_j T_ij m_j) and sum (F_ij(m) - F0) over the pairs, pair by pair.
template <class Kernel>
void reference(const Scene& s, std::vector<Vec3>& sweep, std::vector<Vec3>& force, double& energy) {
  sweep = s.base;
  force.assign(s.x.size(), Vec3::Zero());
  energy = 0.0;
  for (const auto& p : s.pairs) {
    const Vec3 d = kBox.minimum_image(s.x[p.j] - s.x[p.i]);
    const double r = d.norm();
    const Vec3 n = d / r;
    const DipoleCoupling c = Kernel{}.coupling(r, s.a[p.i], s.a[p.j]);
    sweep[p.i] += c.field(n, s.m[p.j]);
    sweep[p.j] += c.field(n, s.m[p.i]);
    const Vec3 df = c.force_on_i(n, r, s.m[p.i], s.m[p.j]) - p.force_on_i_N;
    force[p.i] += df;
    force[p.j] -= df;
    energy += c.energy(n, s.held[p.i], s.held[p.j]) - p.energy_J;
  }
  for (std::size_t i = 0; i < sweep.size(); ++i) sweep[i] *= s.alpha[i];
}

double largest(const std::vector<Vec3>& v) {
  double big = 0.0;
  for (const Vec3& e : v) big = std::max(big, e.norm());
  return big;
}
double largest_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double big = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) big = std::max(big, (a[i] - b[i]).norm());
  return big;
}

template <class Kernel>
void check_orders() {
  const Scene s = scene();
  std::size_t inside = 0;
  for (const auto& p : s.pairs) inside += kBox.minimum_image(s.x[p.j] - s.x[p.i]).norm() < s.a[p.i] + s.a[p.j];
  REQUIRE(inside >= 2);  // the kernel's own branch is exercised
  REQUIRE(s.pairs.size() > 100);
  std::vector<Vec3> want_sweep, want_force;
  double want_energy = 0.0;
  reference<Kernel>(s, want_sweep, want_force, want_energy);
  for (const std::size_t gather_from : {std::size_t{1} << 30, std::size_t{0}}) {
    CAPTURE(gather_from);
    magnetic::detail::NearBlock<Kernel> block(gather_from);
    block.set_pairs(s.pairs, s.x.size());
    CHECK(block.gathers() == (gather_from == 0));
    block.couple(s.x, s.a, kBox, Kernel{}, 2);
    std::vector<Vec3> sweep(s.x.size()), force(s.x.size(), Vec3::Zero());
    block.sweep(s.base, s.alpha, s.m, sweep, 2);
    const double energy = block.add_force_changes(s.m, s.held, force, 2);
    // Rounding only: the sums are over ~30 terms per particle that partly cancel.
    CHECK(largest_difference(sweep, want_sweep) <= 1e-13 * largest(want_sweep));
    CHECK(largest_difference(force, want_force) <= 1e-12 * largest(want_force));
    CHECK(std::abs(energy - want_energy) <= 1e-12 * std::abs(want_energy));
  }
}

}  // namespace

TEST_CASE("near block: the vectorized point-dipole path and the kernel's own agree with pair sums") {
  check_orders<VolumeAveragedDipole>();
}

TEST_CASE("near block: a kernel without point_dipole_beyond_m takes the generic path") {
  check_orders<OpaqueKernel>();
}

TEST_CASE("near block: coincident centres are skipped, as the pair sums skip them") {
  Scene s = scene();
  s.x[5] = s.x[4];
  std::vector<magnetic::detail::NearPairAtSolve> pairs{{4, 5, Vec3(1e-12, 0, 0), 1e-18}, {4, 6, Vec3::Zero(), 0.0}};
  s.pairs = pairs;
  for (const std::size_t gather_from : {std::size_t{1} << 30, std::size_t{0}}) {
    magnetic::detail::NearBlock<VolumeAveragedDipole> block(gather_from);
    block.set_pairs(s.pairs, s.x.size());
    block.couple(s.x, s.a, kBox, VolumeAveragedDipole{}, 1);
    std::vector<Vec3> sweep(s.x.size()), force(s.x.size(), Vec3::Zero());
    block.sweep(s.base, s.alpha, s.m, sweep, 1);
    block.add_force_changes(s.m, s.held, force, 1);
    // The coincident pair adds nothing: particle 5 sees only its base field, and no force.
    CHECK(sweep[5] == s.alpha[5] * s.base[5]);
    CHECK(force[5] == Vec3::Zero());
    for (std::size_t i = 0; i < sweep.size(); ++i) REQUIRE(sweep[i].allFinite());
  }
}
