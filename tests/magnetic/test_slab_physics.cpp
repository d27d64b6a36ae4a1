// Magnetics II part 3 (and 1d with the periodic default): the choice of long-range treatment is
// physics. A random 2D-periodic layer of mutual dipoles in a uniform field across it has the
// slab's demagnetization: its mean moment is about 1/(1 + 2 phi beta) of an isolated sphere's
// (Lorentz cavity plus the layer's own field -M), while the same spheres as an isolated cube
// are near 1 (demagnetization 1/3 cancels the cavity field). Collapsed clusters stay positive
// definite under the slab sum with the regularised kernel.
#include "dipole_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/integrate/forces.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {
constexpr double kL = 1e-4;
const Domain kSlab{Vec3::Zero(), Vec3::Constant(kL), {true, true, false}};

/// n spheres at random, centres uniform in the cell (z in [0, L]), no two closer than 2.1 a
/// (minimum image in x and y).
Particles random_layer(Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  while (p.size() < n) {
    const Vec3 x(kL * u(rng), kL * u(rng), kL * u(rng));
    bool free = true;
    for (Index j = 0; j < p.size() && free; ++j) {
      free = kSlab.minimum_image(p.position()[j] - x).norm() > 2.1 * kA;
    }
    if (free) add(p, x);
  }
  return p;
}

template <class Sum>
double mean_moment_ratio(const Particles& p, double h0) {
  MutualDipoles<UniformField, LinearMagnetization, Sum> model(
      UniformField(Vec3(0, 0, h0)), LinearMagnetization{},
      with_solver(MutualSolver::conjugate_gradient, 1e-10));
  const Evaluation e = evaluate(model, p, kSlab);
  REQUIRE(model.last_solve().converged);
  double mean = 0.0;
  for (const Vec3& m : e.moment) mean += m.z();
  return mean / static_cast<double>(p.size()) / (alpha(kA, 3000.0) * h0);
}
}  // namespace

TEST_CASE(
    "Mean moment of a random periodic layer: 1/(1 + 2 phi beta) with the slab sum, not as an "
    "isolated cell") {
  const double beta = (3000.0 - 1.0) / (3000.0 + 2.0);
  double slab = 0.0, isolated = 0.0;
  const int samples = 2;
  for (int s = 0; s < samples; ++s) {
    const Particles p = random_layer(362, 100 + s);  // the paper's N, phi = 0.19
    slab += mean_moment_ratio<SlabEwaldSum<VolumeAveragedDipole>>(p, 9.34e4) / samples;
    isolated += mean_moment_ratio<IsolatedSum<VolumeAveragedDipole>>(p, 9.34e4) / samples;
  }
  const double phi = 362 * 4.0 / 3.0 * kPi * std::pow(kA, 3) / std::pow(kL, 3);
  const double slab_theory = 1.0 / (1.0 + 2.0 * phi * beta);
  MESSAGE("phi = " << phi << ": <m_z>/(alpha H0) slab Ewald " << slab
                   << " (1/(1 + 2 phi beta) = " << slab_theory << "), isolated cell " << isolated);
  CHECK(slab == doctest::Approx(slab_theory).epsilon(0.03).scale(0.0));
  CHECK(std::abs(isolated - slab_theory) > 0.15);
  CHECK(isolated == doctest::Approx(1.0).epsilon(0.1).scale(0.0));
}

TEST_CASE(
    "Slab sum with the regularised kernel: collapsed periodic clusters stay positive definite") {
  const double beta = (3000.0 - 1.0) / (3000.0 + 2.0);
  double worst_low = 1e300, worst_cond = 0.0;
  for (double fraction : {0.2, 0.5, 0.8, 1.0}) {
    for (int side : {2, 3}) {
      Particles p;
      const double spacing = 2 * kA * fraction;
      for (int i = 0; i < side; ++i)
        for (int j = 0; j < side; ++j)
          for (int k = 0; k < side; ++k)
            add(p, Vec3(0.5 * kL + i * spacing, 0.1 * kL + j * spacing, 0.5 * kL + k * spacing));
      // and a pressed row of six across the periodic face x = L
      for (int k = 0; k < 6; ++k)
        add(p, Vec3(std::fmod(0.98 * kL + k * spacing, kL), 0.7 * kL, 0.3 * kL));
      SlabEwaldSum<VolumeAveragedDipole> sum;
      FlagBuffer flags;
      const StepContext ctx{0.0, 0.0, 0, &kSlab, &flags};
      sum.prepare(p, kSlab, ctx);
      Eigen::MatrixXd g;
      sum.assemble(p, kSlab, g);
      const double al = alpha(kA, 3000.0);
      const Eigen::MatrixXd system = Eigen::MatrixXd::Identity(g.rows(), g.cols()) - al * g;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(system);
      const double low = eig.eigenvalues().minCoeff(), high = eig.eigenvalues().maxCoeff();
      worst_low = std::min(worst_low, low / (1 - beta));
      worst_cond = std::max(worst_cond, high / low * (1 - beta));
      CHECK(low >= (1 - beta) * (1 - 1e-9));
    }
  }
  MESSAGE("slab sum, collapsed clusters: smallest eigenvalue / (1 - beta) >= "
          << worst_low << ", condition number x (1 - beta) <= " << worst_cond);
  CHECK(worst_cond < 1.0);
}

TEST_CASE("End to end: a pair drifting across the periodic face moves as one away from it") {
  using Model =
      MutualDipoles<UniformField, LinearMagnetization, SlabEwaldSum<VolumeAveragedDipole>>;
  using Physics = Forces<contact::LinearSpringDashpot, Model>;
  const contact::LinearSpringDashpot spring({.normal_stiffness_N_m = 3.0,
                                             .normal_damping_N_s_m = 1e-6,
                                             .tangential_stiffness_N_m = 3.0,
                                             .tangential_damping_N_s_m = 1e-6,
                                             .friction_coefficient = 0.5});
  auto run = [&](double x0) {
    Particles p;
    for (double z : {0.4 * kL, 0.4 * kL + 2.4 * kA}) {
      p.add({.position_m = Vec3(x0, 0.3 * kL, z),
             .velocity_m_s = Vec3(0.1, 0.02, 0.0),
             .radius_m = kA,
             .density_kg_m3 = 7870.0,
             .relative_permeability = 3000.0});
    }
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
        p, kSlab, Physics{spring, Model{UniformField(Vec3(0, 0, 9.34e4))}},
        SimulationOptions{.time_step_s = 2e-8}};
    sim.run(2000);
    return sim;
  };
  const auto inside = run(0.5 * kL);
  const auto across = run(kL - 1e-6);  // crosses x = L after 10 us of the 40 us
  const auto& a = inside.particles();
  const auto& b = across.particles();
  const Vec3 sep_a = kSlab.minimum_image(a.position()[1] - a.position()[0]);
  const Vec3 sep_b = kSlab.minimum_image(b.position()[1] - b.position()[0]);
  MESSAGE("separation after 40 us: " << sep_a.transpose() << " (inside), " << sep_b.transpose()
                                     << " (across the face)");
  CHECK(sep_a.z() < 2 * kA);  // they met and touch
  CHECK((sep_b - sep_a).norm() < 1e-9 * sep_a.norm());
  CHECK(b.position()[0].x() < 0.1 * kL);  // wrapped
  CHECK(b.image()[0].x() == 1);
  CHECK((b.velocity()[0] - a.velocity()[0]).norm() < 1e-9 * a.velocity()[0].norm());
}
