// Magnetics II part 5: the magnets' field is not periodic. Evaluated at the wrapped positions,
// a lone sphere in the paper's (centred, mirror-symmetric) magnets crosses a cell face without an
// energy jump (its moment's x-component flips), and the work of the field force over a traversal
// vanishes; off-centre magnets make it gain exactly U(0) - U(L) per crossing; a pair straddling
// the face jumps in energy (against a two-sphere solve written here); the uniform centre field
// has no jumps.
#include "dipole_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/minimum_image_sum.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/periodic_field.hpp>

#include <cmath>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {
doctest::Approx rel(double value, double epsilon) {
  return doctest::Approx(value).epsilon(epsilon).scale(0.0);
}
constexpr double kL = 1e-4;
const Domain kCell{Vec3::Zero(), Vec3::Constant(kL), {true, true, false}};

template <class Sources, class Sum = IsolatedSum<PointDipole>>
Evaluation at(const Sources& sources, const std::vector<Vec3>& x, Sum sum = Sum{}) {
  Particles p;
  for (const Vec3& v : x) add(p, v);
  MutualDipoles<Sources, LinearMagnetization, Sum> model(
      sources, LinearMagnetization{}, with_solver(MutualSolver::direct, 1e-14), sum);
  return evaluate(model, p, kCell);
}

/// The paper's magnets moved by dx along x.
CuboidMagnets shifted_magnets(double j, double dx) {
  CuboidMagnets m;
  const Vec3 sides(2e-4, 2e-4, 1e-4), pol(0, 0, j);
  m.add(CuboidMagnet(Vec3(5e-5 + dx, 5e-5, -5e-5), sides, pol));
  m.add(CuboidMagnet(Vec3(5e-5 + dx, 5e-5, 1.5e-4), sides, pol));
  return m;
}
}  // namespace

TEST_CASE("The uniform centre field: the paper's magnets at 0.1, 0.3, 0.5 T") {
  const double expected[3] = {3.11e4, 9.34e4, 1.56e5};
  const double j[3] = {0.1, 0.3, 0.5};
  for (int k = 0; k < 3; ++k) {
    const UniformField u = uniform_centre_field(paper_magnets(j[k]), kCell);
    CHECK(u.field_A_m().z() == rel(expected[k], 5e-3));
    CHECK(std::abs(u.field_A_m().x()) < 1e-9 * u.field_A_m().z());
  }
}

TEST_CASE(
    "Crossing a cell face: the energy a sphere gains per crossing in the non-periodic field") {
  const double y = 0.5 * kL, z = 5e-6, eps = 1e-9 * kL;
  const auto magnets = paper_magnets(0.3);
  const double al = alpha(kA, 3000.0);
  // Lone sphere at the faces x = L - eps and x = 0 (its wrapped twin).
  const Evaluation before = at(magnets, {Vec3(kL - eps, y, z)});
  const Evaluation after = at(magnets, {Vec3(0.0, y, z)});
  const double jump = after.energy_J - before.energy_J;
  MESSAGE("lone sphere at 0.3 T, 5 um above the wall: U = "
          << before.energy_J << " J, jump " << jump << " J; m_x/m_z "
          << before.moment[0].x() / before.moment[0].z() << " -> "
          << after.moment[0].x() / after.moment[0].z());
  CHECK(std::abs(jump) < 1e-6 * std::abs(before.energy_J));
  CHECK(after.moment[0].x() == rel(-before.moment[0].x(), 1e-6));
  CHECK(std::abs(before.moment[0].x()) > 0.1 * before.moment[0].z());
  CHECK(after.force[0].x() == rel(-before.force[0].x(), 1e-6));

  // Work of the field force over one traversal x = 0 -> L (composite 8-point Gauss-Legendre),
  // against U(0) - U(L-): zero for the centred magnets, the energy gained per crossing for
  // magnets moved by L/4.
  static const double gx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                               0.9602898564975363};
  static const double gw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                               0.1012285362903763};
  for (double dx : {0.0, 0.25 * kL}) {
    const auto m = shifted_magnets(0.3, dx);
    double work = 0.0, f_max = 0.0;
    const int panels = 40;
    for (int s = 0; s < panels; ++s) {
      const double a = s * kL / panels, b = (s + 1) * kL / panels;
      for (int q = 0; q < 4; ++q) {
        for (double sign : {-1.0, 1.0}) {
          const double x = 0.5 * (a + b) + sign * 0.5 * (b - a) * gx[q];
          const double f = at(m, {Vec3(x, y, z)}).force[0].x();
          work += 0.5 * (b - a) * gw[q] * f;
          f_max = std::max(f_max, std::abs(f));
        }
      }
    }
    const double u0 = at(m, {Vec3(0.0, y, z)}).energy_J;
    const double ul = at(m, {Vec3(kL - eps, y, z)}).energy_J;
    MESSAGE("magnets moved by " << dx << " m: work over a traversal " << work
                                << " J, U(0) - U(L) = " << u0 - ul << " J (|U| = " << std::abs(u0)
                                << " J)");
    CHECK(std::abs(work - (u0 - ul)) < 1e-8 * f_max * kL);
    if (dx == 0.0) {
      CHECK(std::abs(work) < 1e-8 * f_max * kL);
    } else {
      CHECK(std::abs(u0 - ul) > 1e-3 * std::abs(u0));
    }
    CHECK(u0 == rel(-0.5 * kMu0 * al * m.H(Vec3(0, y, z)).squaredNorm(), 1e-9));
  }

  // A pair side by side across the face (centres 2.2 a apart along x, both 5 um above the wall): translating it across x = L jumps its energy, against a 6 x 6 solve written here.
  auto pair_energy = [&](double x1) {
    const Vec3 p1(x1, y, z), p2(x1 + 2.2 * kA - kL, y, z + 0.0);
    const Vec3 h1 = magnets.H(p1), h2 = magnets.H(p2);
    const Vec3 d = kCell.minimum_image(p2 - p1);
    std::vector<std::vector<double>> a(6, std::vector<double>(6, 0.0));
    std::vector<double> b(6);
    for (int c = 0; c < 3; ++c) {
      const Vec3 t = field_of(d, Vec3::Unit(c));
      for (int r = 0; r < 3; ++r) {
        a[static_cast<std::size_t>(r)][static_cast<std::size_t>(3 + c)] = -al * t[r];
        a[static_cast<std::size_t>(3 + r)][static_cast<std::size_t>(c)] = -al * t[r];
      }
      a[static_cast<std::size_t>(c)][static_cast<std::size_t>(c)] = 1.0;
      a[static_cast<std::size_t>(3 + c)][static_cast<std::size_t>(3 + c)] = 1.0;
      b[static_cast<std::size_t>(c)] = al * h1[c];
      b[static_cast<std::size_t>(3 + c)] = al * h2[c];
    }
    const std::vector<double> m = gauss_solve(a, b);
    const double u = -0.5 * kMu0 *
                     (m[0] * h1.x() + m[1] * h1.y() + m[2] * h1.z() + m[3] * h2.x() +
                      m[4] * h2.y() + m[5] * h2.z());
    const Evaluation e = at(magnets, {p1, p2}, MinimumImageSum<PointDipole>{});
    CHECK(e.energy_J == rel(u, 1e-10));
    return u;
  };
  // x1 = L - eps: particle 1 just inside the upper face, particle 2 wrapped near x = 2.2 a;
  // after the crossing particle 1 is at x = 0 (wrapped), particle 2 at 2.2 a.
  const double u_before = pair_energy(kL - eps);
  const double u_after = [&] {
    const Vec3 p1(0.0, y, z), p2(2.2 * kA, y, z);
    return at(magnets, {p1, p2}, MinimumImageSum<PointDipole>{}).energy_J;
  }();
  MESSAGE("pair across the face at 0.3 T: U = "
          << u_before << " J, jump " << u_after - u_before << " J ("
          << (u_after - u_before) / std::abs(u_before) << " of |U|)");
  CHECK(std::abs(u_after - u_before) > 1e-4 * std::abs(u_before));
  // In the uniform centre field the same crossing has no jump.
  const UniformField centre = uniform_centre_field(magnets, kCell);
  const double c_before =
      at(centre, {Vec3(kL - eps, y, z), Vec3(2.2 * kA - eps, y, z)}, MinimumImageSum<PointDipole>{})
          .energy_J;
  const double c_after =
      at(centre, {Vec3(0.0, y, z), Vec3(2.2 * kA, y, z)}, MinimumImageSum<PointDipole>{}).energy_J;
  CHECK(c_after == rel(c_before, 1e-9));
}
