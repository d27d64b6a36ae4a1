// Magnetics II part 4: permeable walls as image dipoles. A sphere above a mu_w -> infinity wall
// is attracted by its image (closed forms, field across and along the wall); the repeated images
// between two walls against an image sequence generated here by successive reflections; the
// force-energy identity with periodic image layers; and the slab demagnetization, which images
// of a periodic layer keep unless the gap potential is held (iron circuit).
#include "dipole_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/wall_image_sum.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {
doctest::Approx rel(double value, double epsilon) {
  return doctest::Approx(value).epsilon(epsilon).scale(0.0);
}
constexpr double kL = 1e-4;

template <class Sum>
Evaluation solve_one(const Particles& p, const Domain& d, const Vec3& h0, Sum sum) {
  MutualDipoles<UniformField, LinearMagnetization, Sum> model(
      UniformField(h0), LinearMagnetization{}, with_solver(MutualSolver::direct), sum);
  return evaluate(model, p, d);
}
}  // namespace

TEST_CASE("A sphere above a mu_w -> infinity wall is attracted with the force of its image") {
  // Lower wall at z = 0, the upper one 1 m away (its images are negligible).
  const Domain half{Vec3(-1, -1, 0), Vec3(1, 1, 1), {false, false, false}};
  const double z = 3 * kA, r = 2 * z, h0 = 5e4, al = alpha(kA, 3000.0);
  for (double mu_w : {std::numeric_limits<double>::infinity(), 9.0}) {
    const double k = std::isinf(mu_w) ? 1.0 : (mu_w - 1) / (mu_w + 1);
    WallImageParameters w;
    w.wall_relative_permeability = mu_w;
    Particles p;
    add(p, Vec3(0, 0, z));
    // Field normal to the wall: the image K m is coaxial, m = alpha H0 / (1 - K alpha 2/(4 pi r^3)).
    const Evaluation normal = solve_one(p, half, Vec3(0, 0, h0), WallImageSum<PointDipole>(w));
    const double m_n = al * h0 / (1 - k * al * 2 / (4 * kPi * r * r * r));
    CHECK(normal.moment[0].z() == rel(m_n, 1e-9));
    CHECK(normal.force[0].z() == rel(-k * 3 * kMu0 * m_n * m_n / (2 * kPi * std::pow(r, 4)), 1e-9));
    CHECK(std::abs(normal.force[0].x()) < 1e-12 * std::abs(normal.force[0].z()));
    // Field along the wall: image -K m side by side across the gap (antiparallel: attraction).
    const Evaluation along = solve_one(p, half, Vec3(h0, 0, 0), WallImageSum<PointDipole>(w));
    const double m_t = al * h0 / (1 - k * al / (4 * kPi * r * r * r));
    CHECK(along.moment[0].x() == rel(m_t, 1e-9));
    CHECK(along.force[0].z() == rel(-k * 3 * kMu0 * m_t * m_t / (4 * kPi * std::pow(r, 4)), 1e-9));
    // Energy: U = -(mu0/2) m . H0.
    CHECK(normal.energy_J == rel(-0.5 * kMu0 * m_n * h0, 1e-9));
  }
  // mu_w = 1: no images at all.
  WallImageParameters none;
  none.wall_relative_permeability = 1.0;
  Particles p;
  add(p, Vec3(0, 0, 3 * kA));
  const Evaluation e = solve_one(p, half, Vec3(0, 0, h0), WallImageSum<PointDipole>(none));
  CHECK(e.moment[0].z() == rel(al * h0, 1e-14));
  CHECK(e.force[0].norm() == 0.0);
}

TEST_CASE("Between two walls the images repeat: against successive reflections generated here") {
  const double lo = 0.0, hi = 40 * kA, k = 0.8;
  const Domain gap{Vec3(-1, -1, lo), Vec3(1, 1, hi), {false, false, false}};
  const double z = 7 * kA, h0 = 5e4, al = alpha(kA, 3000.0);
  // Images by reflection: start from the sphere, reflect alternately in the lower and upper
  // wall (two sequences), strength K per reflection, P = diag(-1, -1, 1) per reflection.
  double t_zz = 0.0, dt_zz = 0.0;  // sum K^p s_p T_zz(z - z_p) and its z-derivative (field along z)
  for (int first : {0, 1}) {
    double zp = z, strength = 1.0;
    int wall = first;
    for (int p = 1; p <= 200; ++p) {
      zp = 2 * (wall == 0 ? lo : hi) - zp;
      strength *= k;
      wall = 1 - wall;
      const double d = z - zp;  // on the axis: T_zz = 2/(4 pi d^3) in |d|, P keeps m_z
      t_zz += strength * 2 / (4 * kPi * std::pow(std::abs(d), 3));
      dt_zz += strength * -6 / (4 * kPi * std::pow(d, 4)) * (d > 0 ? 1 : -1);
    }
  }
  WallImageParameters w;
  w.wall_relative_permeability = (1 + k) / (1 - k);
  w.tolerance = 1e-12;
  Particles p;
  add(p, Vec3(0, 0, z));
  const Evaluation e = solve_one(p, gap, Vec3(0, 0, h0), WallImageSum<PointDipole>(w));
  const double m = al * h0 / (1 - al * t_zz);
  CHECK(e.moment[0].z() == rel(m, 1e-10));
  CHECK(e.force[0].z() == rel(kMu0 * m * m * dt_zz, 1e-9));
  // At the mid-plane the two walls pull equally.
  Particles mid;
  add(mid, Vec3(0, 0, 0.5 * (lo + hi)));
  const Evaluation c = solve_one(mid, gap, Vec3(0, 0, h0), WallImageSum<PointDipole>(w));
  CHECK(std::abs(c.force[0].z()) < 1e-9 * std::abs(e.force[0].z()));
}

namespace {
Particles layer(Index n, unsigned seed, const Domain& d) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  while (p.size() < n) {
    const Vec3 x(kL * u(rng), kL * u(rng), kA * 1.05 + (kL - 2.1 * kA) * u(rng));
    bool free = true;
    for (Index j = 0; j < p.size() && free; ++j) {
      free = d.minimum_image(p.position()[j] - x).norm() > 2.1 * kA;
    }
    if (free) add(p, x);
  }
  return p;
}
}  // namespace

TEST_CASE(
    "Periodic layer between walls: force = -grad U; the gap potential removes the slab "
    "demagnetization") {
  const Domain cell{Vec3::Zero(), Vec3::Constant(kL), {true, true, false}};
  const double h0 = 9.34e4;
  {
    Particles p = layer(6, 4, cell);
    WallImageParameters w;
    w.wall_relative_permeability = 19.0;  // K = 0.9
    w.fixed_gap_potential = true;
    w.direct.table_cells_per_period = 0;  // exact lattice sums
    MutualDipoles<UniformField, LinearMagnetization, WallImageSum<VolumeAveragedDipole>> model(
        UniformField(Vec3(2e4, 0, h0)), LinearMagnetization{}, with_solver(MutualSolver::direct),
        WallImageSum<VolumeAveragedDipole>(w));
    const Evaluation e = evaluate(model, p, cell);
    double f_max = 0.0, worst = 0.0;
    for (const Vec3& f : e.force) f_max = std::max(f_max, f.norm());
    for (Index i = 0; i < p.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        const double h = 1e-4 * kA;
        Particles plus = p, minus = p;
        plus.position()[i][c] += h;
        minus.position()[i][c] -= h;
        const double fd =
            -(evaluate(model, plus, cell).energy_J - evaluate(model, minus, cell).energy_J) /
            (2 * h);
        worst = std::max(worst, std::abs(fd - e.force[i][c]));
      }
    }
    MESSAGE("periodic walls: force vs -dU/dx, max error / max |F| = " << worst / f_max);
    CHECK(worst < 1e-6 * f_max);
  }
  // The mean moment of a random layer at the paper's phi: slab sum; iron walls as images only;
  // iron walls holding the gap potential.
  const double beta = 2999.0 / 3002.0;
  const Particles p = layer(362, 9, cell);
  const double phi = 362 * 4.0 / 3.0 * kPi * std::pow(kA, 3) / std::pow(kL, 3);
  auto mean = [&](auto sum) {
    MutualDipoles<UniformField, LinearMagnetization, decltype(sum)> model(
        UniformField(Vec3(0, 0, h0)), LinearMagnetization{},
        with_solver(MutualSolver::conjugate_gradient, 1e-10), sum);
    const Evaluation e = evaluate(model, p, cell);
    double s = 0.0;
    for (const Vec3& m : e.moment) s += m.z();
    return s / 362 / (alpha(kA, 3000.0) * h0);
  };
  WallImageParameters iron;
  const double images = mean(WallImageSum<VolumeAveragedDipole>(iron));
  iron.fixed_gap_potential = true;
  const double circuit = mean(WallImageSum<VolumeAveragedDipole>(iron));
  const double slab = mean(SlabEwaldSum<VolumeAveragedDipole>{});
  MESSAGE("<m_z>/(alpha H0): slab " << slab << ", iron images " << images << ", iron circuit "
                                    << circuit
                                    << "; 1/(1 + 2 phi beta) = " << 1 / (1 + 2 * phi * beta)
                                    << ", 1/(1 - phi beta) = " << 1 / (1 - phi * beta));
  CHECK(circuit == rel(1 / (1 - phi * beta), 0.05));
  CHECK(images < 1.1 * slab);
  CHECK(circuit > 1.5 * slab);
}
