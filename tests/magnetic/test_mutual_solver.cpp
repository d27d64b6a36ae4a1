// The mutual solve: saturating (Newton) solves against a scalar solve written here and the
// force-energy identity, direct against iterative, warm starts, momentum conservation, error
// reporting, checkpoints.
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

TEST_CASE("saturating mutual pair: moments against a scalar solve written in the test") {
  const double ms = 1.36e6, r = 2.2 * kA, chi0 = 2999.0, volume = 4.0 / 3.0 * kPi * std::pow(kA, 3);
  auto fk = [&](double h) {  // M(h) by bisection on M = chi0 Ms (h - M/3) / (Ms + chi0 (h - M/3))
    double lo = 0.0, hi = std::min(ms, 3.0 * h);
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (lo + hi), u = h - m / 3.0;
      (chi0 * ms * u / (ms + chi0 * u) > m ? lo : hi) = m;
    }
    return 0.5 * (lo + hi);
  };
  for (double h0 : {1e3, 3e4, 3e5, 3e6, 3e7}) {
    // Symmetric coaxial pair: m = V M(H0 + 2 m / (4 pi r^3)), a scalar fixed point: bisection on m.
    double lo = 0.0, hi = volume * ms;
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (lo + hi);
      (volume * fk(h0 + 2.0 * m / (4 * kPi * r * r * r)) > m ? lo : hi) = m;
    }
    const double m_ref = 0.5 * (lo + hi);
    for (MutualSolver solver : {MutualSolver::direct, MutualSolver::conjugate_gradient}) {
      Particles p;
      add(p, Vec3(0, 0, 0));
      add(p, Vec3(0, 0, r));
      MutualDipoles<UniformField, FrohlichKennelly> model{
          UniformField(Vec3(0, 0, h0)), FrohlichKennelly(), with_solver(solver, 1e-12)};
      const Evaluation e = evaluate(model, p);
      CAPTURE(h0);
      CHECK(e.moment[0].z() == relative(m_ref, 1e-9));
      CHECK(e.moment[1].z() == relative(m_ref, 1e-9));
      CHECK(e.force[0].z() ==
            relative(3 * kMu0 * m_ref * m_ref / (2 * kPi * std::pow(r, 4)), 1e-8));
      CHECK(model.last_solve().converged);
      CHECK(model.last_solve().newton_iterations >= 1);
      CHECK(e.flags.size() == 0);
    }
  }
}

TEST_CASE("saturating mutual dipoles: the force is minus the gradient of the stored energy") {
  const auto magnets = paper_magnets(0.5);
  const std::vector<Vec3> x{Vec3(4e-5, 5e-5, 8e-6), Vec3(4.6e-5, 5.4e-5, 1.7e-5),
                            Vec3(3.3e-5, 4.4e-5, 1.4e-5)};
  auto build = [&](Index moved, int axis, double shift) {
    Particles p;
    for (Index i = 0; i < x.size(); ++i)
      add(p, x[i] + (i == moved ? shift : 0.0) * Vec3::Unit(axis));
    return p;
  };
  // A low Ms so that the particles are well into saturation at 0.5 T.
  const FrohlichKennelly law({.saturation_magnetization_A_m = 2e5});
  auto energy = [&](const Particles& p) {
    MutualDipoles<CuboidMagnets, FrohlichKennelly> model{magnets, law,
                                                         with_solver(MutualSolver::direct, 1e-13)};
    return evaluate(model, p).energy_J;
  };
  MutualDipoles<CuboidMagnets, FrohlichKennelly> model{magnets, law,
                                                       with_solver(MutualSolver::direct, 1e-13)};
  const Evaluation e = evaluate(model, build(0, 0, 0.0));
  const double saturation_moment = 4.0 / 3.0 * kPi * std::pow(kA, 3) * 2e5;
  CHECK(e.moment[0].norm() > 0.5 * saturation_moment);
  double f_max = 0.0;
  for (const Vec3& f : e.force) f_max = std::max(f_max, f.norm());
  const double step = 2e-9;
  for (Index i = 0; i < x.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      const double du = (energy(build(i, axis, step)) - energy(build(i, axis, -step))) / (2 * step);
      CHECK(std::abs(e.force[i][axis] + du) <= 1e-6 * f_max);
    }
  }
}

TEST_CASE("direct and iterative solves agree to the tolerance; warm starts cut the iterations") {
  const Particles p = random_spheres(150, 1e-4, 7);
  const UniformField field(Vec3(1e4, 0, 9e4));
  MutualDipoles<UniformField> direct{field, {}, with_solver(MutualSolver::direct)};
  MutualDipoles<UniformField> iterative{
      field, {}, with_solver(MutualSolver::conjugate_gradient, 1e-10)};
  const Evaluation ed = evaluate(direct, p);
  const Evaluation ei = evaluate(iterative, p);
  double m_max = 0.0, diff = 0.0, f_max = 0.0, f_diff = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    m_max = std::max(m_max, ed.moment[i].norm());
    diff = std::max(diff, (ed.moment[i] - ei.moment[i]).norm());
    f_max = std::max(f_max, ed.force[i].norm());
    f_diff = std::max(f_diff, (ed.force[i] - ei.force[i]).norm());
  }
  CHECK(diff <= 1e-8 * m_max);
  CHECK(f_diff <= 1e-8 * f_max);
  CHECK(direct.last_solve().relative_residual < 1e-13);
  CHECK(iterative.last_solve().relative_residual <= 1e-10);
  const Index cold_iterations = iterative.last_solve().iterations;
  CHECK(cold_iterations > 5);
  MESSAGE("cold CG iterations (N = 150, tol 1e-10): " << cold_iterations);

  // Move every particle by 2e-5 a, one time step of the paper's scene (1e-3 m/s x 1e-7 s): the
  // warm start begins with a residual of that order and needs fewer iterations.
  Particles moved = p;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 2e-5 * kA);
  for (Vec3& x : moved.position()) x += Vec3(g(rng), g(rng), g(rng));
  evaluate(iterative, moved);
  const Index warm_iterations = iterative.last_solve().iterations;
  CHECK(iterative.last_solve().warm_started);
  CHECK(iterative.last_solve().converged);
  MutualDipoles<UniformField> cold{field, {}, with_solver(MutualSolver::conjugate_gradient, 1e-10)};
  evaluate(cold, moved);
  CHECK_FALSE(cold.last_solve().warm_started);
  MESSAGE("after a 2e-5 a move: warm " << warm_iterations << ", cold "
                                       << cold.last_solve().iterations);
  CHECK(3 * warm_iterations <= 2 * cold.last_solve().iterations);
}

TEST_CASE("internal magnetic forces sum to zero (momentum), and no torques") {
  const Particles p = random_spheres(80, 8e-5, 5);
  MutualDipoles<UniformField> model{UniformField(Vec3(3e4, -2e4, 8e4))};
  const Evaluation e = evaluate(model, p);
  Vec3 total = Vec3::Zero();
  double scale = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    total += e.force[i];
    scale += e.force[i].norm();
    CHECK(e.torque[i].norm() == 0.0);
  }
  CHECK(total.norm() <= 1e-13 * scale);
  FixedInducedDipoles<UniformField> fixed{UniformField(Vec3(3e4, -2e4, 8e4))};
  const Evaluation f = evaluate(fixed, p);
  total.setZero();
  for (const Vec3& force : f.force) total += force;
  CHECK(total.norm() <= 1e-13 * scale);
}

TEST_CASE("non-convergence and loss of definiteness are errors that say so") {
  const Particles p = random_spheres(60, 6e-5, 3);
  MutualSolverParameters params = with_solver(MutualSolver::conjugate_gradient, 1e-12);
  params.max_iterations = 2;
  MutualDipoles<UniformField> model{UniformField(Vec3(0, 0, 1e5)), {}, params};
  const Evaluation e = evaluate(model, p);
  REQUIRE(e.flags.has_error());
  CHECK(std::string(e.flags[0].cause).find("did not converge") != std::string::npos);
  CHECK(e.flags[0].value == relative(model.last_solve().relative_residual, 1e-12));
  CHECK(e.flags[0].value > 1e-12);
  CHECK(model.last_solve().iterations == 2);
  CHECK_FALSE(model.last_solve().converged);

  // Two spheres at r = a along the field: past the polarization catastrophe (2 beta)^(1/3) a.
  Particles collapsed;
  add(collapsed, Vec3(0, 0, 0));
  add(collapsed, Vec3(0, 0, 1.0 * kA));
  for (MutualSolver solver : {MutualSolver::direct, MutualSolver::conjugate_gradient}) {
    MutualDipoles<UniformField> m{UniformField(Vec3(0, 0, 1e5)), {}, with_solver(solver)};
    const Evaluation c = evaluate(m, collapsed);
    REQUIRE(c.flags.has_error());
    CHECK(std::string(c.flags[0].cause).find("not positive definite") != std::string::npos);
    CHECK_FALSE(m.last_solve().positive_definite);
  }
  MutualSolverParameters bad;
  bad.relative_tolerance = 0.0;
  CHECK_THROWS_WITH_AS(MutualDipoles<UniformField>(UniformField(), {}, bad),
                       doctest::Contains("relative_tolerance = 0"), InvalidArgument);
  bad = MutualSolverParameters{};
  bad.max_iterations = 0;
  CHECK_THROWS_WITH_AS(MutualDipoles<UniformField>(UniformField(), {}, bad),
                       doctest::Contains("max_iterations"), InvalidArgument);
}

TEST_CASE("checkpoint: a restored model warm-starts exactly like the original") {
  const Particles p = random_spheres(40, 5e-5, 9);
  const auto params = with_solver(MutualSolver::conjugate_gradient, 1e-9);
  MutualDipoles<UniformField> original{UniformField(Vec3(0, 0, 5e4)), {}, params};
  evaluate(original, p);
  OutArchive out;
  original.save(out);
  MutualDipoles<UniformField> restored{UniformField(Vec3(0, 0, 5e4)), {}, params};
  InArchive in(out.bytes());
  restored.load(in);
  CHECK(in.at_end());
  Particles moved = p;
  for (Vec3& x : moved.position()) x.x() += 1e-9;
  const Evaluation a = evaluate(original, moved);
  const Evaluation b = evaluate(restored, moved);
  CHECK(original.last_solve().iterations == restored.last_solve().iterations);
  for (Index i = 0; i < p.size(); ++i) CHECK(a.moment[i] == b.moment[i]);
}
