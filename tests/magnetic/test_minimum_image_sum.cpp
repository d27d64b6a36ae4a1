// MinimumImageSum's candidate list (magnetic/minimum_image_sum.hpp, "Candidates"): the three
// passes with the list repeat the full scan bit for bit, also after the particles have moved
// within the list's margin; the list holds exactly the pairs within 1.05 r_c (counted here with
// the test's own minimum image); the forces and fields match the PHYSICS.md point-dipole
// formulas summed here over the minimum images; the full scan takes over where the list cannot
// be trusted (a position outside the box on a periodic axis, a changed particle count).
#include <doctest/doctest.h>
#include <mrfluid/magnetic/minimum_image_sum.hpp>
#include "dipole_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {

constexpr double kBox = 1e-4;  // [m]
const Domain kSlab{Vec3::Zero(), Vec3::Constant(kBox), {true, true, false}};

/// The test's own minimum image: the nearest of the images -1, 0, +1 on each periodic axis.
Vec3 nearest_image(const Vec3& d) {
  Vec3 out = d;
  for (int k = 0; k < 2; ++k) {
    for (double shift : {-kBox, kBox}) {
      if (std::abs(d[k] + shift) < std::abs(out[k])) out[k] = d[k] + shift;
    }
  }
  return out;
}

Particles with_moments(Index n, unsigned seed) {
  Particles p = random_spheres(n, kBox, seed, false);
  std::mt19937 rng(seed + 1);
  std::normal_distribution<double> g(0.0, 1.0);
  for (Vec3& m : p.magnetic_moment()) m = 1e-12 * Vec3(g(rng), g(rng), 3.0 + g(rng));
  return p;
}

struct Passes {
  std::vector<Vec3> field, force;
  Eigen::MatrixXd dense;
  double energy_J = 0.0;
};

Passes run(MinimumImageSum<PointDipole>& sum, const Particles& p, bool prepare = true) {
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &kSlab, &flags};
  if (prepare) sum.prepare(p, kSlab, ctx);
  Passes out;
  out.field.assign(p.size(), Vec3::Zero());
  out.force.assign(p.size(), Vec3::Zero());
  const std::span<const Vec3> moments = p.magnetic_moment();
  sum.apply(p, kSlab, moments, out.field);
  sum.assemble(p, kSlab, out.dense);
  out.energy_J = sum.add_forces(p, kSlab, moments, out.force, ctx);
  return out;
}

void check_bitwise(const Passes& a, const Passes& b) {
  REQUIRE(a.field.size() == b.field.size());
  bool same = a.energy_J == b.energy_J && a.dense == b.dense;
  for (std::size_t i = 0; i < a.field.size(); ++i) {
    same = same && a.field[i] == b.field[i] && a.force[i] == b.force[i];
  }
  CHECK(same);
}

}  // namespace

TEST_CASE(
    "MinimumImageSum's candidate list: the full scan's results bit for bit, and exactly the "
    "pairs within 1.05 r_c") {
  const Particles p = with_moments(150, 21);
  for (double cutoff_m : {0.0, 3e-5, 1.2e-5}) {
    CAPTURE(cutoff_m);
    MinimumImageSum<PointDipole> listed{{.cutoff_m = cutoff_m}};
    MinimumImageSum<PointDipole> scanned{{.cutoff_m = cutoff_m, .candidate_list = false}};
    const Passes a = run(listed, p), b = run(scanned, p);
    CHECK(listed.uses_candidate_list());
    CHECK(!scanned.uses_candidate_list());
    check_bitwise(a, b);
    const double r_c = cutoff_m > 0.0 ? cutoff_m : 0.5 * kBox;
    std::size_t within_margin = 0;
    for (Index i = 0; i < p.size(); ++i) {
      for (Index j = i + 1; j < p.size(); ++j) {
        const double r = nearest_image(p.position()[j] - p.position()[i]).norm();
        if (r < 1.05 * r_c) ++within_margin;
      }
    }
    CHECK(listed.candidate_count() == within_margin);
    MESSAGE("r_c = " << r_c * 1e6 << " um: " << listed.candidate_count() << " candidates of "
                     << p.size() * (p.size() - 1) / 2 << " pairs");
  }
}

TEST_CASE("MinimumImageSum: the passes match the point-dipole formulas over the minimum images") {
  const Particles p = with_moments(80, 5);
  const double r_c = 2.5e-5;
  MinimumImageSum<PointDipole> sum{{.cutoff_m = r_c}};
  const Passes a = run(sum, p);
  REQUIRE(sum.uses_candidate_list());
  double energy_J = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    Vec3 field = Vec3::Zero(), force = Vec3::Zero();
    for (Index j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      const Vec3 d = nearest_image(p.position()[j] - p.position()[i]);
      if (d.norm() >= r_c) continue;
      // field at i of the dipole j at x_i + d: T(-d) = T(d)
      field += field_of(d, p.magnetic_moment()[j]);
      force += force_on_i(d, p.magnetic_moment()[i], p.magnetic_moment()[j]);
      energy_J -= 0.5 * kMu0 * p.magnetic_moment()[i].dot(field_of(d, p.magnetic_moment()[j]));
    }
    CHECK((a.field[i] - field).norm() <= 1e-12 * field.norm());
    CHECK((a.force[i] - force).norm() <= 1e-12 * force.norm());
  }
  CHECK(a.energy_J == doctest::Approx(energy_J).epsilon(1e-12));
}

TEST_CASE(
    "MinimumImageSum: moved within the margin, the prepared list still gives the full "
    "scan's results; where it cannot be trusted the full scan takes over") {
  Particles p = with_moments(150, 9);
  const double r_c = 3e-5;
  MinimumImageSum<PointDipole> listed{{.cutoff_m = r_c}};
  MinimumImageSum<PointDipole> scanned{{.cutoff_m = r_c, .candidate_list = false}};
  run(listed, p);
  REQUIRE(listed.uses_candidate_list());
  // Every particle moves by 2.4% of r_c in a random direction, inside the box.
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (Vec3& x : p.position()) {
    const Vec3 step = Vec3(g(rng), g(rng), g(rng)).normalized() * 0.024 * r_c;
    for (int k = 0; k < 3; ++k) x[k] = std::clamp(x[k] + step[k], 0.0, kBox * (1 - 1e-12));
  }
  check_bitwise(run(listed, p, false), run(scanned, p));

  // A position outside the box on a periodic axis: no list, the full scan.
  Particles outside = p;
  outside.position()[7].x() = 1.5 * kBox;
  const Passes a = run(listed, outside), b = run(scanned, outside);
  CHECK(!listed.uses_candidate_list());
  check_bitwise(a, b);

  // Prepared for more particles than the passes are given: the full scan.
  run(listed, p);
  Particles fewer = with_moments(100, 9);
  check_bitwise(run(listed, fewer, false), run(scanned, fewer));
}
