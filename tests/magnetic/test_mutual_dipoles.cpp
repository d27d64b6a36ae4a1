// The dipole models against closed forms (pairs, chains), an independent dense solve written
// in the tests (unequal spheres), the force-energy identity with re-solved moments; fixed
// induced dipoles; non-magnetic particles.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/fixed_induced_dipoles.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/saturating_magnetization.hpp>

#include "dipole_test_support.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;
using mrfluid::test::relative;

TEST_CASE(
    "an isolated sphere: m = alpha H0, no force in a uniform field, U = -(mu0/2) alpha H0^2") {
  Particles p;
  add(p, Vec3(1e-5, 0, 0), kA, 3000.0);
  const Vec3 h0(0, 2e4, 9e4);
  MutualDipoles<UniformField> mutual{UniformField(h0)};
  FixedInducedDipoles<UniformField> fixed{UniformField(h0)};
  for (const Evaluation& e : {evaluate(mutual, p), evaluate(fixed, p)}) {
    CHECK((e.moment[0] - alpha(kA, 3000.0) * h0).norm() <= 1e-15 * e.moment[0].norm());
    CHECK(e.force[0].norm() == 0.0);
    CHECK(e.torque[0].norm() == 0.0);
    CHECK(e.energy_J ==
          relative(-0.5 * kMu0 * alpha(kA, 3000.0) * h0.squaredNorm(), 1e-14));
    CHECK(e.flags.size() == 0);
  }
}

TEST_CASE("two equal spheres along and across the field: closed-form moments and forces") {
  const double h0 = 5e4;
  for (MutualSolver solver : {MutualSolver::direct, MutualSolver::conjugate_gradient}) {
    for (double mu_r : {10.0, 3000.0}) {
      for (double r : {2.0 * kA, 2.5 * kA, 4.0 * kA}) {
        const double beta = (mu_r - 1) / (mu_r + 2);
        MutualDipoles<UniformField> model{UniformField(Vec3(0, 0, h0)), {}, with_solver(solver)};
        CAPTURE(mu_r);
        CAPTURE(r / kA);
        {  // along: m = alpha H0 / (1 - 2 beta a^3 / r^3); attraction 3 mu0 m^2 / (2 pi r^4)
          Particles p;
          add(p, Vec3(0, 0, 0), kA, mu_r);
          add(p, Vec3(0, 0, r), kA, mu_r);
          const Evaluation e = evaluate(model, p);
          const double m = alpha(kA, mu_r) * h0 / (1 - 2 * beta * std::pow(kA / r, 3));
          CHECK(e.moment[0].z() == relative(m, 1e-11));
          CHECK(e.moment[1].z() == relative(m, 1e-11));
          CHECK(e.force[0].z() ==
                relative(3 * kMu0 * m * m / (2 * kPi * std::pow(r, 4)), 1e-10));
          CHECK(e.force[1].z() == relative(-e.force[0].z(), 1e-12));
          CHECK(e.energy_J == relative(-kMu0 * m * h0, 1e-11));
        }
        {  // across: m = alpha H0 / (1 + beta a^3 / r^3); repulsion 3 mu0 m^2 / (4 pi r^4)
          Particles p;
          add(p, Vec3(0, 0, 0), kA, mu_r);
          add(p, Vec3(r, 0, 0), kA, mu_r);
          model.reset_warm_start();
          const Evaluation e = evaluate(model, p);
          const double m = alpha(kA, mu_r) * h0 / (1 + beta * std::pow(kA / r, 3));
          CHECK(e.moment[0].z() == relative(m, 1e-11));
          CHECK(e.force[0].x() ==
                relative(-3 * kMu0 * m * m / (4 * kPi * std::pow(r, 4)), 1e-10));
          CHECK(e.force[1].x() == relative(-e.force[0].x(), 1e-12));
        }
      }
    }
  }
}

TEST_CASE("unequal spheres: pair closed form and a three-sphere dense solve written in the test") {
  const double h0 = 8e4;
  {  // pair along H: m1 = alpha1 H0 (1 + alpha2 t) / (1 - alpha1 alpha2 t^2), t = 2 / (4 pi r^3)
    const double a1 = 4e-6, a2 = 6e-6, mu1 = 500.0, mu2 = 3000.0, r = 1.05 * (a1 + a2);
    Particles p;
    add(p, Vec3(0, 0, 0), a1, mu1);
    add(p, Vec3(0, 0, r), a2, mu2);
    MutualDipoles<UniformField> model{
        UniformField(Vec3(0, 0, h0)), {}, with_solver(MutualSolver::direct)};
    const Evaluation e = evaluate(model, p);
    const double t = 2.0 / (4 * kPi * r * r * r), al1 = alpha(a1, mu1), al2 = alpha(a2, mu2);
    const double m1 = al1 * h0 * (1 + al2 * t) / (1 - al1 * al2 * t * t);
    const double m2 = al2 * h0 * (1 + al1 * t) / (1 - al1 * al2 * t * t);
    CHECK(e.moment[0].z() == relative(m1, 1e-12));
    CHECK(e.moment[1].z() == relative(m2, 1e-12));
    CHECK(e.force[0].z() ==
          relative(3 * kMu0 * m1 * m2 / (2 * kPi * std::pow(r, 4)), 1e-11));
  }
  // Three spheres in general position in an oblique field: 9 x 9 system m = A (H0 + T m).
  const std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(1.1e-5, 2e-6, 3e-6), Vec3(-2e-6, 9e-6, 8e-6)};
  const std::vector<double> radius{5e-6, 4e-6, 4.5e-6}, mu_r{3000.0, 50.0, 1200.0};
  const Vec3 field(2e4, -1e4, 7e4);
  std::vector<std::vector<double>> a(9, std::vector<double>(9, 0.0));
  std::vector<double> b(9);
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      a[3 * i + k][3 * i + k] = 1.0 / alpha(radius[i], mu_r[i]);
      b[3 * i + k] = field[k];
      for (int j = 0; j < 3; ++j) {
        if (j == i) continue;
        for (int l = 0; l < 3; ++l)
          a[3 * i + k][3 * j + l] -= field_of(x[i] - x[j], Vec3::Unit(l))[k];
      }
    }
  }
  const std::vector<double> sol = gauss_solve(a, b);
  std::vector<Vec3> m_ref(3);
  for (int i = 0; i < 3; ++i) m_ref[i] = Vec3(sol[3 * i], sol[3 * i + 1], sol[3 * i + 2]);
  Particles p;
  for (int i = 0; i < 3; ++i) add(p, x[i], radius[i], mu_r[i]);
  for (MutualSolver solver : {MutualSolver::direct, MutualSolver::conjugate_gradient}) {
    MutualDipoles<UniformField> model{UniformField(field), {}, with_solver(solver)};
    const Evaluation e = evaluate(model, p);
    for (int i = 0; i < 3; ++i) {
      CHECK((e.moment[i] - m_ref[i]).norm() <= 1e-10 * m_ref[i].norm());
      Vec3 f = Vec3::Zero();
      for (int j = 0; j < 3; ++j)
        if (j != i) f += force_on_i(x[j] - x[i], m_ref[i], m_ref[j]);
      CHECK((e.force[i] - f).norm() <= 1e-9 * f.norm());
    }
    CHECK(model.last_solve().converged);
    CHECK(model.last_solve().method == solver);
  }
}

TEST_CASE(
    "chains of touching spheres approach the infinite-chain moment alpha H0 / (1 - beta "
    "zeta(3)/2)") {
  const double h0 = 1e4, beta = clausius_mossotti_factor(3000.0);
  const double along_limit = 1.0 / (1.0 - beta * constants::zeta3 / 2.0);
  const double across_limit = 1.0 / (1.0 + beta * constants::zeta3 / 4.0);
  CHECK(along_limit == doctest::Approx(2.50).epsilon(2e-3));
  double previous_gap = 1.0;
  for (Index n : {Index{3}, Index{11}, Index{41}, Index{161}, Index{401}}) {
    Particles along, across;
    for (Index k = 0; k < n; ++k) {
      add(along, Vec3(0, 0, 2.0 * kA * static_cast<double>(k)));
      add(across, Vec3(2.0 * kA * static_cast<double>(k), 0, 0));
    }
    MutualDipoles<UniformField> model{
        UniformField(Vec3(0, 0, h0)), {}, with_solver(MutualSolver::automatic, 1e-12)};
    const double centre_along = evaluate(model, along).moment[n / 2].z() / (alpha(kA, 3000.0) * h0);
    model.reset_warm_start();
    const double centre_across =
        evaluate(model, across).moment[n / 2].z() / (alpha(kA, 3000.0) * h0);
    const double gap = along_limit - centre_along;
    CAPTURE(n);
    CHECK(gap > 0.0);
    CHECK(gap < previous_gap);  // monotone approach from below
    previous_gap = gap;
    // The missing tail beyond n/2 neighbours on each side is of order beta / (n/2)^2.
    CHECK(gap / along_limit < 4.0 / std::pow(static_cast<double>(n / 2), 2));
    CHECK(std::abs(centre_across - across_limit) / across_limit <
          2.0 / std::pow(static_cast<double>(n / 2), 2));
  }
  CHECK(previous_gap / along_limit < 3e-5);
}

TEST_CASE("the force is minus the gradient of U = -(mu0/2) sum m . H_ext, moments re-solved") {
  // Four unequal spheres near the lower magnet of the paper's geometry (non-uniform field).
  const auto magnets = paper_magnets(0.3);
  const std::vector<Vec3> x{Vec3(4e-5, 5e-5, 1.2e-5), Vec3(5.1e-5, 5.3e-5, 1.8e-5),
                            Vec3(4.4e-5, 6.3e-5, 1.0e-5), Vec3(3.2e-5, 4.1e-5, 2.2e-5)};
  const std::vector<double> radius{5e-6, 4e-6, 4.5e-6, 3.5e-6}, mu_r{3000.0, 800.0, 2000.0, 3000.0};
  auto build = [&](Index moved, int axis, double shift) {
    Particles p;
    for (Index i = 0; i < x.size(); ++i)
      add(p, x[i] + (i == moved ? shift : 0.0) * Vec3::Unit(axis), radius[i], mu_r[i]);
    return p;
  };
  auto energy = [&](const Particles& p) {  // the test's own U from the re-solved moments
    MutualDipoles<CuboidMagnets> model{magnets, {}, with_solver(MutualSolver::direct)};
    const Evaluation e = evaluate(model, p);
    double u = 0.0;
    for (Index i = 0; i < p.size(); ++i)
      u -= 0.5 * kMu0 * e.moment[i].dot(magnets.H(p.position()[i]));
    CHECK(e.energy_J == relative(u, 1e-12));
    return u;
  };
  MutualDipoles<CuboidMagnets> model{magnets, {}, with_solver(MutualSolver::direct)};
  const Particles base = build(0, 0, 0.0);
  const Evaluation e = evaluate(model, base);
  double f_max = 0.0;
  for (const Vec3& f : e.force) f_max = std::max(f_max, f.norm());
  const double step = 2e-9;
  for (Index i = 0; i < x.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      const double du = (energy(build(i, axis, step)) - energy(build(i, axis, -step))) / (2 * step);
      CAPTURE(i);
      CAPTURE(axis);
      CHECK(std::abs(e.force[i][axis] + du) <= 1e-6 * f_max);
    }
  }
}

TEST_CASE("fixed induced dipoles: moments from the applied field alone, pair forces, F = -grad U") {
  const Vec3 h0(0, 0, 6e4);
  const std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(6e-6, 3e-6, 9e-6), Vec3(-8e-6, 2e-6, 5e-6)};
  auto build = [&](Index moved, int axis, double shift) {
    Particles p;
    for (Index i = 0; i < x.size(); ++i)
      add(p, x[i] + (i == moved ? shift : 0.0) * Vec3::Unit(axis), kA * (1 + 0.1 * i));
    return p;
  };
  FixedInducedDipoles<UniformField> model{UniformField(h0)};
  const Particles p = build(0, 0, 0.0);
  const Evaluation e = evaluate(model, p);
  for (Index i = 0; i < x.size(); ++i) {
    const Vec3 mi = alpha(p.radius()[i], 3000.0) * h0;
    CHECK((e.moment[i] - mi).norm() <= 1e-15 * mi.norm());
    Vec3 f = Vec3::Zero();
    for (Index j = 0; j < x.size(); ++j)
      if (j != i) f += force_on_i(x[j] - x[i], mi, alpha(p.radius()[j], 3000.0) * h0);
    CHECK((e.force[i] - f).norm() <= 1e-12 * f.norm());
  }
  const double step = 2e-9;
  for (Index i = 0; i < x.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      FixedInducedDipoles<UniformField> m1{UniformField(h0)}, m2{UniformField(h0)};
      const double du = (evaluate(m1, build(i, axis, step)).energy_J -
                         evaluate(m2, build(i, axis, -step)).energy_J) /
                        (2 * step);
      CHECK(e.force[i][axis] == doctest::Approx(-du).epsilon(1e-6).scale(e.force[i].norm()));
    }
  }
}

TEST_CASE("non-magnetic particles carry no moment and change nothing") {
  Particles p;
  add(p, Vec3(0, 0, 0));
  add(p, Vec3(0, 0, 2.4 * kA), kA, 1.0);
  add(p, Vec3(0, 0, 4.8 * kA));
  MutualDipoles<UniformField> model{
      UniformField(Vec3(0, 0, 5e4)), {}, with_solver(MutualSolver::conjugate_gradient)};
  const Evaluation e = evaluate(model, p);
  CHECK(e.moment[1].norm() == 0.0);
  CHECK(e.force[1].norm() == 0.0);
  const double beta = clausius_mossotti_factor(3000.0), r = 4.8 * kA;
  CHECK(e.moment[0].z() ==
        relative(alpha(kA, 3000.0) * 5e4 / (1 - 2 * beta * std::pow(kA / r, 3)), 1e-10));
}

TEST_CASE("no applied field (the magnets at J = 0): zero moments, forces and energy, then a field solves again") {
  Particles p;
  add(p, Vec3(0, 0, 0));
  add(p, Vec3(0, 0, 2.2 * kA));
  add(p, Vec3(1e-5, 3e-6, 1e-6));
  MutualDipoles<CuboidMagnets> model{paper_magnets(0.0)};
  const Evaluation e = evaluate(model, p);
  for (Index i = 0; i < p.size(); ++i) {
    CHECK(e.moment[i].norm() == 0.0);
    CHECK(e.force[i].norm() == 0.0);
  }
  CHECK(e.energy_J == 0.0);
  CHECK(e.flags.size() == 0);
  CHECK(model.last_solve().converged);
  // The same particles in the 0.3 T magnets: the solver runs and the moments are those of a
  // model that never saw the zero field (the zero-field evaluation leaves no stale warm start).
  model.sources() = paper_magnets(0.3);
  MutualDipoles<CuboidMagnets> fresh{paper_magnets(0.3)};
  const Evaluation on = evaluate(model, p), expected = evaluate(fresh, p);
  for (Index i = 0; i < p.size(); ++i) CHECK((on.moment[i] - expected.moment[i]).norm() <= 1e-7 * expected.moment[i].norm());
  CHECK(on.moment[0].norm() > 0.0);
}
