// Hard case 2 (issue 8): collapsed clusters of mu_r = 3000 spheres (a = 5 um) in the paper's
// 0.5 T centre field, H0 = 1.56e5 A/m along z: a 3x3x3 simple-cubic block and a chain along the
// field, pressed to 90% and 50% of the contact distance 2a. Every combination of kernel (point
// dipoles, volume-averaged), long-range treatment (isolated; slab Ewald in the paper's periodic
// cell, chain of 10 spanning its gap), solver (direct, CG) and law (linear, Frohlich-Kennelly)
// either converges to bounded moments or raises the documented error flag; never a NaN moment,
// never more iterations than the caps.
//
// Bounds. Volume-averaged kernel: every eigenvalue of I - S G S is >= 1 - beta (docs/magnetics.md,
// from the magnetostatic energy), so ||S^-1 m|| <= ||S H_ext|| / (1 - beta), i.e. for equal
// spheres in a uniform field sqrt(sum |m_i|^2) <= sqrt(N) alpha H0 / (1 - beta). Saturating law:
// |m_i| < Ms V_i for any field.
#include "magnetic/dipole_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/saturating_magnetization.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <string>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {

constexpr double kH0 = 1.56e5;  // A/m, paper_magnets(0.5) at the cell centre
constexpr double kMs = 1.36e6;  // A/m, FrohlichKennelly's default
const Vec3 kCentre = Vec3::Constant(5e-5);
const Domain kSlab{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};

Particles block(double fraction_of_contact) {
  Particles p;
  const double s = fraction_of_contact * 2.0 * kA;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) add(p, kCentre + s * Vec3(i, j, k));
  return p;
}
Particles chain(double fraction_of_contact, int n) {
  Particles p;
  const double s = fraction_of_contact * 2.0 * kA;
  for (int k = 0; k < n; ++k) add(p, kCentre + s * (k - 0.5 * (n - 1)) * Vec3::UnitZ());
  return p;
}

struct Outcome {
  bool error = false;
  std::string cause;
  double rms_moment_ratio = 0.0;  ///< sqrt(mean |m|^2) / (alpha H0)
  double max_moment_ratio = 0.0;  ///< max |m| / (alpha H0)
  Index iterations = 0, newton_iterations = 0;
  bool converged = false;
};

template <class Law, class Sum>
Outcome solve(const Particles& p, const Domain& d, MutualSolver solver, Law law, Sum sum,
              const MutualSolverParameters& base = MutualSolverParameters{}) {
  MutualSolverParameters params = base;
  params.solver = solver;
  MutualDipoles<UniformField, Law, Sum> model{UniformField(Vec3(0, 0, kH0)), law, params, sum};
  const Evaluation e = evaluate(model, p, d);
  Outcome o;
  o.error = e.flags.has_error();
  if (o.error) o.cause = e.flags[0].cause;
  const double scale = alpha(kA, 3000.0) * kH0;
  double sum_sq = 0.0;
  for (const Vec3& m : e.moment) {
    REQUIRE(m.allFinite());  // never NaN, error or not
    sum_sq += m.squaredNorm();
    o.max_moment_ratio = std::max(o.max_moment_ratio, m.norm() / scale);
  }
  o.rms_moment_ratio = std::sqrt(sum_sq / static_cast<double>(p.size())) / scale;
  const MutualSolveReport& r = model.last_solve();
  o.iterations = r.iterations;
  o.newton_iterations = r.newton_iterations;
  o.converged = r.converged;
  // The caps: conjugate-gradient iterations per linear solve, Newton iterations per evaluation.
  CHECK(r.newton_iterations <= params.max_newton_iterations);
  CHECK(r.iterations <=
        params.max_iterations * (Law::is_linear ? 1 : params.max_newton_iterations));
  return o;
}

/// A slab sum whose lattice (Ewald sums and table) is built for the paper's cell.
template <class Sum>
Sum with_lattice(Sum sum) {
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &kSlab, &flags};
  sum.prepare(chain(1.0, 2), kSlab, ctx);
  REQUIRE_FALSE(flags.has_error());
  return sum;
}

bool documented(const std::string& cause) {
  return cause.find("not positive definite") != std::string::npos ||
         cause.find("did not converge") != std::string::npos;
}

/// One row of the outcome table, checked against the bound or the documented error.
template <class Law, class Sum>
void check_case(const char* shape, const Particles& p, const Domain& d, double fraction,
                const char* kernel, bool regularised, const char* sum_name, Sum sum,
                const char* law_name, Law law) {
  const double beta = (3000.0 - 1.0) / (3000.0 + 2.0);
  for (MutualSolver solver : {MutualSolver::direct, MutualSolver::conjugate_gradient}) {
    const Outcome o = solve(p, d, solver, law, sum);
    const bool saturating = !Law::is_linear;
    MESSAGE(std::string(shape)
            << " at " << fraction << " of contact, " << std::string(kernel) << ", "
            << std::string(sum_name) << ", " << std::string(law_name) << ", "
            << std::string(solver == MutualSolver::direct ? "direct" : "CG") << ": "
            << (o.error
                    ? "error: " + o.cause
                    : "converged, rms |m| / (alpha H0) = " + std::to_string(o.rms_moment_ratio) +
                          ", max " + std::to_string(o.max_moment_ratio))
            << " (" << o.iterations << " CG, " << o.newton_iterations << " Newton iterations)");
    if (o.error) {
      CHECK(documented(o.cause));
      CHECK_FALSE(o.converged);
    } else {
      CHECK(o.converged);
      if (regularised) CHECK(o.rms_moment_ratio <= 1.0 / (1.0 - beta));
      if (saturating)
        CHECK(o.max_moment_ratio * alpha(kA, 3000.0) * kH0 <
              kMs * 4.0 / 3.0 * kPi * std::pow(kA, 3));
    }
    // The regularised system is positive definite for every configuration: it must converge.
    if (regularised) CHECK_FALSE(o.error);
    // Point dipoles at half the contact distance are past the polarization catastrophe
    // (r = a < 1.26 a): the linear system is indefinite, and that must be said.
    if (!regularised && !saturating && fraction == 0.5) CHECK(o.error);
  }
}

}  // namespace

TEST_CASE(
    "collapsed clusters, isolated: converged and bounded, or the documented error; never NaN") {
  for (const double fraction : {0.9, 0.5}) {
    for (const bool is_block : {true, false}) {
      const Particles p = is_block ? block(fraction) : chain(fraction, 30);
      const char* shape = is_block ? "3x3x3 block" : "chain of 30";
      check_case(shape, p, kOpen, fraction, "point dipoles", false, "isolated",
                 IsolatedSum<PointDipole>{}, "linear", LinearMagnetization{});
      check_case(shape, p, kOpen, fraction, "point dipoles", false, "isolated",
                 IsolatedSum<PointDipole>{}, "saturating", FrohlichKennelly{});
      check_case(shape, p, kOpen, fraction, "volume-averaged", true, "isolated",
                 IsolatedSum<VolumeAveragedDipole>{}, "linear", LinearMagnetization{});
      check_case(shape, p, kOpen, fraction, "volume-averaged", true, "isolated",
                 IsolatedSum<VolumeAveragedDipole>{}, "saturating", FrohlichKennelly{});
    }
  }
}

TEST_CASE(
    "collapsed clusters in the paper's periodic cell (slab Ewald): converged and bounded, or the "
    "documented error") {
  // Each sum's lattice table built once (prepare) and shared by its copies.
  const auto regularised = with_lattice(SlabEwaldSum<VolumeAveragedDipole>{});
  const auto point = with_lattice(SlabEwaldSum<PointDipole>{});
  for (const double fraction : {0.9, 0.5}) {
    for (const bool is_block : {true, false}) {
      const Particles p = is_block ? block(fraction) : chain(fraction, 10);
      const char* shape = is_block ? "3x3x3 block" : "chain of 10 across the gap";
      check_case(shape, p, kSlab, fraction, "point dipoles", false, "slab Ewald", point, "linear",
                 LinearMagnetization{});
      check_case(shape, p, kSlab, fraction, "volume-averaged", true, "slab Ewald", regularised,
                 "linear", LinearMagnetization{});
      check_case(shape, p, kSlab, fraction, "volume-averaged", true, "slab Ewald", regularised,
                 "saturating", FrohlichKennelly{});
    }
  }
}

TEST_CASE("collapsed clusters: the iteration caps end a slow solve with the documented error") {
  // The regularised block at half contact is positive definite but ill-conditioned (condition
  // number up to 0.47 / (1 - beta), docs/magnetics.md): with 3 CG iterations it cannot converge.
  MutualSolverParameters capped;
  capped.max_iterations = 3;
  capped.relative_tolerance = 1e-12;
  const Outcome linear = solve(block(0.5), kOpen, MutualSolver::conjugate_gradient,
                               LinearMagnetization{}, IsolatedSum<VolumeAveragedDipole>{}, capped);
  CHECK(linear.error);
  CHECK(linear.cause.find("conjugate-gradient solve did not converge within max_iterations") !=
        std::string::npos);
  CHECK(linear.iterations == 3);
  capped.max_newton_iterations = 2;
  capped.max_iterations = 1000;
  const Outcome newton = solve(block(0.5), kOpen, MutualSolver::conjugate_gradient,
                               FrohlichKennelly{}, IsolatedSum<VolumeAveragedDipole>{}, capped);
  CHECK(newton.error);
  CHECK(newton.cause.find("Newton solve did not converge within max_newton_iterations") !=
        std::string::npos);
  CHECK(newton.newton_iterations == 2);
}

TEST_CASE(
    "collapsed clusters in a Simulation: point dipoles past the catastrophe stop it at step 0 with "
    "the cause") {
  using Model = MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<PointDipole>>;
  using Physics = Forces<Model>;
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;
  CHECK_THROWS_WITH_AS(
      Sim(block(0.5), kOpen, Physics{Model{UniformField(Vec3(0, 0, kH0))}}, {.time_step_s = 1e-7}),
      doctest::Contains("step 0"), SimulationError);
  CHECK_THROWS_WITH_AS(
      Sim(block(0.5), kOpen, Physics{Model{UniformField(Vec3(0, 0, kH0))}}, {.time_step_s = 1e-7}),
      doctest::Contains("not positive definite"), SimulationError);
  // The regularised kernel holds the same block.
  using Regularised =
      MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<VolumeAveragedDipole>>;
  using RPhysics = Forces<Regularised>;
  Simulation<VelocityVerlet, neighbour::AllPairs, RPhysics> sim{
      block(0.5),
      kOpen,
      RPhysics{Regularised{UniformField(Vec3(0, 0, kH0))}},
      {.time_step_s = 1e-9}};
  sim.run(10);
  CHECK(sim.forces().get<0>().last_solve().converged);
  for (Index i = 0; i < sim.particles().size(); ++i)
    CHECK(sim.particles().position()[i].allFinite());
}
