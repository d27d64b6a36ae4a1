// Magnetization laws (linear with self-demagnetization, saturating Frohlich-Kennelly) and the
// point-dipole arithmetic, against closed forms, independent formulas written here, and
// finite differences.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/magnetic/dipole.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/saturating_magnetization.hpp>

#include <cmath>
#include <random>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using mrfluid::test::relative;

namespace {
constexpr double kPi = constants::pi;
constexpr double kMu0 = constants::mu0;
constexpr double kRadius = 5e-6;  // the paper's particles, d = 10 um

/// Frohlich-Kennelly magnetization on the internal field, by bisection on M in [0, Ms]:
/// M = chi0 Ms (h - M/3) / (Ms + chi0 (h - M/3)).
double fk_bisection(double chi0, double ms, double h) {
  double lo = 0.0, hi = std::min(ms, 3.0 * h);
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    const double u = h - m / 3.0;
    const double rhs = chi0 * ms * u / (ms + chi0 * u);
    (rhs > m ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Vec3 v(g(rng), g(rng), g(rng));
  return v.normalized();
}
}  // namespace

TEST_CASE("an isolated linear sphere has m = 4 pi a^3 beta H0, to round-off") {
  const LinearMagnetization law;
  for (double mu_r : {1.0, 1.5, 100.0, 3000.0}) {
    const double beta = (mu_r - 1.0) / (mu_r + 2.0);
    const Vec3 h0(1e3, -2e4, 9.3e4);
    const Vec3 m = law.moment(kRadius, mu_r, h0);
    const Vec3 expected = 4.0 * kPi * std::pow(kRadius, 3) * beta * h0;
    CHECK((m - expected).norm() <= 1e-15 * expected.norm());
    CHECK(law.polarizability_m3(kRadius, mu_r) ==
          relative(4.0 * kPi * std::pow(kRadius, 3) * beta, 1e-14));
  }
  // The factor-1000 pitfall: chi = mu_r - 1 on the local field, without self-demagnetization.
  const double naive = 4.0 / 3.0 * kPi * std::pow(kRadius, 3) * 2999.0;
  CHECK(naive / law.polarizability_m3(kRadius, 3000.0) == doctest::Approx(1000.67).epsilon(1e-4));
}

TEST_CASE("linear law: energy is mu0 m^2 / (2 alpha); dW/dm = mu0 H by finite differences") {
  const LinearMagnetization law;
  const Vec3 h(1e4, 2e4, -3e4);
  const Vec3 m = law.moment(kRadius, 3000.0, h);
  const double step = 1e-6 * m.norm();
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = step * Vec3::Unit(k);
    const double dw = (law.magnetization_energy_J(kRadius, 3000.0, m + e) -
                       law.magnetization_energy_J(kRadius, 3000.0, m - e)) /
                      (2 * step);
    CHECK(dw == relative(kMu0 * h[k], 1e-8));
  }
}

TEST_CASE("saturating law: 3 beta H at low field, approaching Ms at high field, never above") {
  const double ms = 1.36e6;
  const FrohlichKennelly law({.saturation_magnetization_A_m = ms});
  const double mu_r = 3000.0, chi0 = mu_r - 1.0, beta = clausius_mossotti_factor(mu_r);
  CHECK(law.magnetization_A_m(mu_r, 1.0) == relative(3.0 * beta, 1e-5));
  CHECK(law.magnetization_A_m(mu_r, 10.0) / 10.0 == relative(3.0 * beta, 1e-4));
  double previous = 0.0;
  for (double h = 1.0; h < 1e11; h *= 1.7) {
    const double m = law.magnetization_A_m(mu_r, h);
    CAPTURE(h);
    CHECK(m < ms);
    CHECK(m > previous);
    CHECK(m == relative(fk_bisection(chi0, ms, h), 1e-10));
    previous = m;
  }
  CHECK(law.magnetization_A_m(mu_r, 1e9) > 0.998 * ms);
  // Moment of the sphere: V M along H; non-magnetic and zero-field cases.
  const Vec3 h(0, 3e5, 4e5);
  const Vec3 m = law.moment(kRadius, mu_r, h);
  CHECK(m.norm() ==
        relative(4.0 / 3.0 * kPi * std::pow(kRadius, 3) * fk_bisection(chi0, ms, 5e5), 1e-10));
  CHECK(m.normalized().isApprox(h.normalized(), 1e-14));
  CHECK(law.moment(kRadius, 1.0, h).norm() == 0.0);
  CHECK(law.moment(kRadius, mu_r, Vec3::Zero()).norm() == 0.0);
  CHECK_THROWS_WITH_AS(FrohlichKennelly({.saturation_magnetization_A_m = -1.0}),
                       doctest::Contains("saturation_magnetization_A_m = -1"), InvalidArgument);
}

TEST_CASE("saturating law: dm/dH and dW/dm by finite differences") {
  const FrohlichKennelly law;
  std::mt19937 rng(3);
  for (double magnitude : {1e2, 3e4, 4e5, 3e6, 5e7}) {
    const Vec3 h = magnitude * random_unit(rng);
    const MomentResponse r = law.response(kRadius, 3000.0, h);
    CHECK((r.moment_A_m2 - law.moment(kRadius, 3000.0, h)).norm() <= 1e-14 * r.moment_A_m2.norm());
    const double step = 1e-6 * magnitude;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = step * Vec3::Unit(k);
      const Vec3 fd =
          (law.moment(kRadius, 3000.0, h + e) - law.moment(kRadius, 3000.0, h - e)) / (2 * step);
      CAPTURE(magnitude);
      CHECK((r.derivative_times(Vec3::Unit(k)) - fd).norm() <= 1e-7 * r.perpendicular_m3);
    }
    // W'(m) = mu0 H_loc along m.
    const Vec3 m = r.moment_A_m2;
    // (step a small fraction of the distance to saturation, where W'' grows without bound)
    const double saturation_moment = 4.0 / 3.0 * kPi * std::pow(kRadius, 3) * 1.36e6;
    const double dm = 1e-4 * std::min(m.norm(), saturation_moment - m.norm());
    const Vec3 dir = m.normalized();
    auto w = [&](double s) {
      return law.magnetization_energy_J(kRadius, 3000.0, m + s * dm * dir);
    };
    const double dw = (8.0 * (w(1) - w(-1)) - (w(2) - w(-2))) / (12.0 * dm);
    CHECK(dw == relative(kMu0 * magnitude, 1e-6));
    // The square root of the response, applied twice, is the response.
    const Vec3 v = random_unit(rng);
    CHECK((r.sqrt_derivative_times(r.sqrt_derivative_times(v)) - r.derivative_times(v)).norm() <=
          1e-12 * r.perpendicular_m3);
  }
}

TEST_CASE("dipole field tensor and field match the textbook formula") {
  std::mt19937 rng(1);
  for (int k = 0; k < 10; ++k) {
    const Vec3 r = (1e-6 + 1e-4 * (k + 1) / 10.0) * random_unit(rng);
    const Vec3 m = 1e-10 * random_unit(rng);
    const double d = r.norm();
    // H = (3 (m.r) r / r^5 - m / r^3) / (4 pi)
    const Vec3 expected = (3.0 * m.dot(r) * r / std::pow(d, 5) - m / std::pow(d, 3)) / (4.0 * kPi);
    CHECK((dipole_field(r, m) - expected).norm() <= 1e-13 * expected.norm());
    CHECK((dipole_field_tensor(r) * m - expected).norm() <= 1e-13 * expected.norm());
    CHECK((dipole_field_tensor(r) - dipole_field_tensor(-r)).norm() == 0.0);  // even in r
    CHECK(std::abs(dipole_field_tensor(r).trace()) <= 1e-13 * dipole_field_tensor(r).norm());
  }
}

TEST_CASE("pair force: PHYSICS.md formula, antisymmetry, and minus the energy gradient") {
  std::mt19937 rng(2);
  for (int k = 0; k < 10; ++k) {
    const Vec3 r_ij = (2e-5 + 1e-5 * k) * random_unit(rng);
    const Vec3 mi = 1e-10 * random_unit(rng), mj = 2e-10 * random_unit(rng);
    const double d = r_ij.norm();
    const Vec3 n = r_ij / d;
    const Vec3 expected =
        -3.0 * kMu0 / (4.0 * kPi * std::pow(d, 4)) *
        (mi.dot(n) * mj + mj.dot(n) * mi + mi.dot(mj) * n - 5.0 * mi.dot(n) * mj.dot(n) * n);
    const Vec3 f = dipole_pair_force(r_ij, mi, mj);
    CHECK((f - expected).norm() <= 1e-12 * expected.norm());
    CHECK((dipole_pair_force(-r_ij, mj, mi) + f).norm() <= 1e-12 * f.norm());
    // F_i = -dU/dx_i, with x_i = x_j - r_ij.
    const double step = 1e-6 * d;
    for (int c = 0; c < 3; ++c) {
      const Vec3 e = step * Vec3::Unit(c);
      const double du =
          (dipole_pair_energy(r_ij - e, mi, mj) - dipole_pair_energy(r_ij + e, mi, mj)) /
          (2 * step);
      CHECK(-du == doctest::Approx(f[c]).epsilon(1e-6).scale(f.norm()));
    }
    CHECK(dipole_pair_energy(r_ij, mi, mj) ==
          relative(-kMu0 * mi.dot(dipole_field(r_ij, mj)), 1e-12));
  }
}

TEST_CASE("coaxial moments attract and side-by-side moments repel with the closed-form forces") {
  const double r = 1.3e-5, m = 2e-10;
  const Vec3 along = Vec3::UnitZ();
  const Vec3 moment = m * along;
  // Coaxial: F_i = +3 mu0 m^2 / (2 pi r^4) n_ij (towards j).
  const Vec3 f_coaxial = dipole_pair_force(r * along, moment, moment);
  CHECK(f_coaxial.z() ==
        relative(3.0 * kMu0 * m * m / (2.0 * kPi * std::pow(r, 4)), 1e-13));
  CHECK(f_coaxial.head<2>().norm() == 0.0);
  // Side by side: F_i = -3 mu0 m^2 / (4 pi r^4) n_ij (away from j).
  const Vec3 f_side = dipole_pair_force(r * Vec3::UnitX(), moment, moment);
  CHECK(f_side.x() ==
        relative(-3.0 * kMu0 * m * m / (4.0 * kPi * std::pow(r, 4)), 1e-13));
  CHECK(std::abs(f_side.z()) <= 1e-16 * std::abs(f_side.x()));
}
