// The overlap-regularised (volume-averaged) dipole kernel of Magnetics II part 1a: against an
// independent surface-integral quadrature of the mean field of one uniformly magnetized sphere
// over another, exactness outside contact, continuity, derivatives, positive definiteness of
// collapsed clusters, and the force-energy identity through overlap.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/integrate/forces.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using mrfluid::test::relative;

namespace {
constexpr double kPi = constants::pi;
constexpr double kA = 5e-6;

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
struct GaussLegendre {
  std::vector<double> node, weight;
  explicit GaussLegendre(int n) {
    for (int k = 0; k < n; ++k) {
      double x = std::cos(kPi * (k + 0.75) / (n + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = x;
        for (int l = 2; l <= n; ++l) {
          const double p2 = ((2.0 * l - 1.0) * x * p1 - (l - 1.0) * p0) / l;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1.0);
        x -= p1 / dp;
      }
      node.push_back(x);
      weight.push_back(2.0 / ((1.0 - x * x) * dp * dp));
    }
  }
  template <class F>
  double integrate(F f, double lo, double hi) const {
    double s = 0.0;
    for (std::size_t k = 0; k < node.size(); ++k)
      s += weight[k] * f(0.5 * (lo + hi) + 0.5 * (hi - lo) * node[k]);
    return 0.5 * (hi - lo) * s;
  }
};

/// Mean over ball i (radius a, centre 0) of the field of sphere j (radius b, centre -d z, unit
/// moment), by the divergence theorem: -(1/V_i) surface integral of its potential times n. The
/// potential m.rho f(|rho|), f = 1/(4 pi |rho|^3) outside ball j, 1/(4 pi b^3) inside; the polar
/// integral (u = cos theta) is split where the sphere crosses ball j's surface.
struct Reference {
  double isotropic, axial;  // A = T_xx, B = T_zz - T_xx
};
Reference mean_field(double a, double b, double d) {
  const GaussLegendre rule(40);
  auto f = [&](double u) {
    const double rho = std::sqrt(a * a + d * d + 2 * a * d * u);
    return rho < b ? 1.0 / (4 * kPi * b * b * b) : 1.0 / (4 * kPi * rho * rho * rho);
  };
  const double kink = std::clamp((b * b - a * a - d * d) / (2 * a * d), -1.0, 1.0);
  auto both = [&](auto g) { return rule.integrate(g, -1.0, kink) + rule.integrate(g, kink, 1.0); };
  const double volume = 4.0 / 3.0 * kPi * a * a * a;
  const double t_zz =
      -2 * kPi * a * a / volume * both([&](double u) { return (a * u + d) * u * f(u); });
  const double t_xx =
      -kPi * a * a * a / volume * both([&](double u) { return (1 - u * u) * f(u); });
  return {t_xx, t_zz - t_xx};
}
}  // namespace

TEST_CASE(
    "volume-averaged kernel: the mean field of one uniformly magnetized sphere over another") {
  const VolumeAveragedDipole kernel;
  struct Case {
    double a, b, d;
  };
  const std::vector<Case> cases{{5, 5, 0.3}, {5, 5, 3.0}, {5, 5, 7.0}, {5, 5, 9.9}, {5, 5, 12.0},
                                {5, 3, 1.5}, {5, 3, 2.5}, {5, 3, 4.0}, {5, 3, 7.9}, {3, 5, 2.5},
                                {3, 5, 6.0}, {3, 5, 9.0}, {4, 6, 0.5}, {4, 6, 1.0}};
  for (const Case& c : cases) {
    const double a = c.a * 1e-6, b = c.b * 1e-6, d = c.d * 1e-6;
    const Reference ref = mean_field(a, b, d);
    const DipoleCoupling k = kernel.coupling(d, a, b);
    const double scale = std::abs(ref.isotropic) + std::abs(ref.axial);
    CAPTURE(c.a);
    CAPTURE(c.b);
    CAPTURE(c.d);
    CHECK(std::abs(k.isotropic_per_m3 - ref.isotropic) <= 1e-10 * scale);
    CHECK(std::abs(k.axial_per_m3 - ref.axial) <= 1e-10 * scale);
  }
}

TEST_CASE(
    "volume-averaged kernel: point dipole outside contact, continuous, derivatives consistent") {
  const VolumeAveragedDipole kernel;
  const PointDipole point;
  for (double r : {2.0 * kA, 2.01 * kA, 3 * kA, 10 * kA}) {
    const DipoleCoupling k = kernel.coupling(r, kA, kA), p = point.coupling(r, kA, kA);
    CHECK(k.isotropic_per_m3 == p.isotropic_per_m3);
    CHECK(k.axial_slope_per_m4 == p.axial_slope_per_m4);
  }
  for (const auto& [a, b] :
       {std::pair{kA, kA}, std::pair{kA, 0.6 * kA}, std::pair{0.7 * kA, 1.2 * kA}}) {
    for (double boundary : {a + b, std::abs(a - b)}) {
      if (boundary == 0.0) continue;
      const DipoleCoupling lo = kernel.coupling(boundary * (1 - 1e-9), a, b);
      const DipoleCoupling hi = kernel.coupling(boundary * (1 + 1e-9), a, b);
      const double s3 = 1.0 / std::pow(boundary, 3), s4 = s3 / boundary;
      CHECK(std::abs(lo.isotropic_per_m3 - hi.isotropic_per_m3) < 1e-7 * s3);
      CHECK(std::abs(lo.axial_per_m3 - hi.axial_per_m3) < 1e-7 * s3);
      CHECK(std::abs(lo.isotropic_slope_per_m4 - hi.isotropic_slope_per_m4) < 1e-6 * s4);
      CHECK(std::abs(lo.axial_slope_per_m4 - hi.axial_slope_per_m4) < 1e-6 * s4);
    }
    for (double x : {0.05, 0.3, 0.9, 1.4, 1.99}) {  // slopes by finite differences, inside overlap
      const double r = x * kA, h = 1e-7 * kA;
      if (r <= std::abs(a - b) + 2 * h && r >= std::abs(a - b) - 2 * h) continue;
      const DipoleCoupling k = kernel.coupling(r, a, b);
      const DipoleCoupling up = kernel.coupling(r + h, a, b), down = kernel.coupling(r - h, a, b);
      const double s4 = 1.0 / std::pow(kA, 4);
      CHECK(k.isotropic_slope_per_m4 ==
            doctest::Approx((up.isotropic_per_m3 - down.isotropic_per_m3) / (2 * h)).scale(s4));
      CHECK(k.axial_slope_per_m4 ==
            doctest::Approx((up.axial_per_m3 - down.axial_per_m3) / (2 * h)).scale(s4));
    }
  }
  // Concentric equal spheres: the field inside a uniformly magnetized sphere, -m / (3 V).
  const DipoleCoupling c = kernel.coupling(1e-12 * kA, kA, kA);
  CHECK(c.isotropic_per_m3 == relative(-1.0 / (4 * kPi * std::pow(kA, 3)), 1e-9));
  CHECK(std::abs(c.axial_per_m3) < 1e-9 / std::pow(kA, 3));
}

TEST_CASE(
    "collapsed clusters stay positive definite with the regularised kernel, not with point "
    "dipoles") {
  const double mu_r = 3000.0, beta = clausius_mossotti_factor(mu_r);
  const Domain open{Vec3::Constant(-1.0), Vec3::Constant(1.0), {false, false, false}};
  struct Shape {
    int nx, ny, nz;
  };
  double worst_condition = 0.0;
  for (const Shape& shape :
       {Shape{1, 1, 2}, Shape{1, 1, 6}, Shape{2, 2, 2}, Shape{1, 3, 5}, Shape{3, 3, 3}}) {
    for (double fraction : {0.1, 0.5, 0.8, 0.95, 1.0}) {
      Particles p;
      for (int i = 0; i < shape.nx; ++i)
        for (int j = 0; j < shape.ny; ++j)
          for (int k = 0; k < shape.nz; ++k)
            p.add({.position_m = fraction * 2 * kA * Vec3(i, j, k),
                   .radius_m = kA,
                   .density_kg_m3 = 7870,
                   .relative_permeability = mu_r});
      Eigen::MatrixXd g;
      IsolatedSum<VolumeAveragedDipole>{}.assemble(p, open, g);
      const double alpha = sphere_polarizability_m3(kA, mu_r);
      const Eigen::MatrixXd system = Eigen::MatrixXd::Identity(g.rows(), g.cols()) - alpha * g;
      const Eigen::VectorXd eig =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(system).eigenvalues();
      CAPTURE(p.size());
      CAPTURE(fraction);
      CHECK(eig.minCoeff() >= (1 - beta) * (1 - 1e-9));
      worst_condition = std::max(worst_condition, eig.maxCoeff() / eig.minCoeff() * (1 - beta));
      // The solve converges to bounded moments: |y| <= |S H0| / (1 - beta).
      MutualSolverParameters params;
      params.solver = MutualSolver::conjugate_gradient;
      MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<VolumeAveragedDipole>> model{
          UniformField(Vec3(0, 0, 1e5)), {}, params};
      std::vector<Vec3> force(p.size(), Vec3::Zero()), torque(p.size(), Vec3::Zero()),
          moment(p.size());
      FlagBuffer flags;
      FieldOutput out{force, torque, moment, 0.0};
      model.compute_field(p, open, StepContext{0, 0, 0, &open, &flags}, out);
      CHECK(model.last_solve().converged);
      CHECK_FALSE(flags.has_error());
      double y_sq = 0.0;
      for (const Vec3& m : moment) y_sq += m.squaredNorm() / alpha;
      CHECK(std::sqrt(y_sq) <=
            std::sqrt(alpha * static_cast<double>(p.size())) * 1e5 / (1 - beta) * (1 + 1e-9));
      if (fraction <= 0.5) {  // the point-dipole system has lost definiteness
        IsolatedSum<PointDipole>{}.assemble(p, open, g);
        const Eigen::MatrixXd point = Eigen::MatrixXd::Identity(g.rows(), g.cols()) - alpha * g;
        CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(point).eigenvalues().minCoeff() < 0.0);
      }
    }
  }
  MESSAGE("largest condition number x (1 - beta) over the collapsed clusters: " << worst_condition);
  CHECK(worst_condition < 30.0);
}

TEST_CASE("through overlap the regularised force is minus the gradient of the energy") {
  const Domain open{Vec3::Constant(-1.0), Vec3::Constant(1.0), {false, false, false}};
  const std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(1e-6, 2e-6, 6e-6), Vec3(-3e-6, 4e-6, 1e-6)};
  const std::vector<double> radius{kA, 0.8 * kA, 0.6 * kA};
  using Model = MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<VolumeAveragedDipole>>;
  MutualSolverParameters params;
  params.solver = MutualSolver::direct;
  auto run = [&](Index moved, int axis, double shift, std::vector<Vec3>* force_out) {
    Particles p;
    for (Index i = 0; i < x.size(); ++i) {
      p.add({.position_m = x[i] + (i == moved ? shift : 0.0) * Vec3::Unit(axis),
             .radius_m = radius[i],
             .density_kg_m3 = 7870,
             .relative_permeability = 3000});
    }
    Model model{UniformField(Vec3(2e4, 0, 8e4)), {}, params};
    std::vector<Vec3> force(p.size(), Vec3::Zero()), torque(p.size(), Vec3::Zero()),
        moment(p.size());
    FlagBuffer flags;
    FieldOutput out{force, torque, moment, 0.0};
    model.compute_field(p, open, StepContext{0, 0, 0, &open, &flags}, out);
    if (force_out != nullptr) *force_out = force;
    return out.stored_energy_J;
  };
  std::vector<Vec3> force;
  run(0, 0, 0.0, &force);
  double f_max = 0.0;
  for (const Vec3& f : force) f_max = std::max(f_max, f.norm());
  const double step = 1e-10;
  for (Index i = 0; i < x.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      const double du = (run(i, axis, step, nullptr) - run(i, axis, -step, nullptr)) / (2 * step);
      CHECK(std::abs(force[i][axis] + du) <= 1e-6 * f_max);
    }
  }
}

namespace {
struct Spring {  // test-local linear contact spring (Table 1: k = 3 N/m)
  double stiffness_N_m = 3.0;
  [[nodiscard]] double interaction_gap(const Particles&) const { return 0.0; }
  [[nodiscard]] PairResult pair_force(const PairKinematics& k, const StepContext&) const {
    PairResult r;
    if (k.overlap_m > 0) r.force_i_N = -stiffness_N_m * k.overlap_m * k.normal;
    return r;
  }
};
struct Drag {  // test-local Stokes drag, 0.01 Pa s
  [[nodiscard]] LinearDrag linear_drag(const Particles& p, Index i, const StepContext&) const {
    const double a = p.radius()[i];
    return LinearDrag{6 * kPi * 0.01 * a, 8 * kPi * 0.01 * a * a * a, Vec3::Zero(), Vec3::Zero()};
  }
};
}  // namespace

TEST_CASE(
    "regularised law: a touching pair at 9.34e4 A/m settles at its static balance k delta = F") {
  // Independent: for equal spheres 4 pi a W = 6/5 - x^2/2 + 3x^3/16 - x^5/160 (x = d/a, the
  // Coulomb energy of two overlapping uniform balls), so T_zz = W'' and the coaxial force is
  // -mu0 W''' m^2 with m = alpha H0 / (1 - alpha W'').
  const double h0 = 9.34e4, k = 3.0, mu_r = 3000.0, alpha = sphere_polarizability_m3(kA, mu_r);
  auto force = [&](double r) {
    const double x = r / kA;
    const double w2 = (-1 + 9 * x / 8 - x * x * x / 8) / (4 * kPi * std::pow(kA, 3));
    const double w3 = (9.0 / 8 - 3 * x * x / 8) / (4 * kPi * std::pow(kA, 4));
    const double m = alpha * h0 / (1 - alpha * w2);
    return -constants::mu0 * w3 * m * m;
  };
  double lo = 0.0, hi = 0.3 * kA;  // k delta - F(2a - delta) changes sign once in here
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (k * mid < force(2 * kA - mid) ? lo : hi) = mid;
  }
  const double overlap_ref = 0.5 * (lo + hi);

  Particles p;
  for (double z : {-1.05 * kA, 1.05 * kA}) {
    p.add({.position_m = Vec3(0, 0, z),
           .radius_m = kA,
           .density_kg_m3 = 7870,
           .relative_permeability = mu_r});
  }
  using Model = MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<VolumeAveragedDipole>>;
  using Physics = Forces<Spring, Model, Drag>;
  const Domain box{Vec3::Constant(-1e-4), Vec3::Constant(1e-4), {false, false, false}};
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, box, Physics{Spring{k}, Model{UniformField(Vec3(0, 0, h0))}, Drag{}},
      SimulationOptions{.time_step_s = 1e-8}};
  sim.run(30000);
  const double overlap =
      2 * kA - (sim.particles().position()[1] - sim.particles().position()[0]).norm();
  MESSAGE("settled overlap " << overlap / (2 * kA) << " of the diameter (balance "
                             << overlap_ref / (2 * kA) << "; contact force / k at touching "
                             << force(2 * kA) / k / (2 * kA) << ")");
  CHECK(overlap == relative(overlap_ref, 1e-6));
  CHECK(sim.particles().velocity()[0].norm() < 1e-9);
}
