// Shared helpers of the dipole-model tests: particles, one field evaluation, random
// non-overlapping spheres, a dense Gauss elimination and the PHYSICS.md dipole formulas,
// written independently of the library.
#pragma once
#include <mrfluid/core/diagnostics.hpp>
#include <mrfluid/core/domain.hpp>
#include <mrfluid/core/interaction.hpp>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/magnetic/mutual_solve.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace mrfluid::magnetic::test_support {

inline constexpr double kPi = constants::pi;
inline constexpr double kMu0 = constants::mu0;
inline constexpr double kA = 5e-6;  // radius [m]

inline const Domain kOpen{Vec3::Constant(-1.0), Vec3::Constant(1.0), {false, false, false}};

/// Steps `sim` until the centres of particles 0 and 1 are `contact_distance_m` apart; returns
/// that time [s], interpolated within the step, or -1 if it has not happened after max_steps.
template <class Sim>
double time_to_contact(Sim& sim, std::uint64_t max_steps, double contact_distance_m = 2 * kA) {
  auto distance = [&] {
    return (sim.particles().position()[1] - sim.particles().position()[0]).norm();
  };
  double before = distance();
  for (std::uint64_t k = 0; k < max_steps; ++k) {
    const double t0 = sim.time_s();
    sim.step();
    const double after = distance();
    if (after <= contact_distance_m) {
      return t0 + (sim.time_s() - t0) * (before - contact_distance_m) / (before - after);
    }
    before = after;
  }
  return -1.0;
}

inline Index add(Particles& p, const Vec3& x, double radius = kA, double mu_r = 3000.0) {
  return p.add({.position_m = x,
                .radius_m = radius,
                .density_kg_m3 = 7870.0,
                .relative_permeability = mu_r});
}

struct Evaluation {
  std::vector<Vec3> force, torque, moment;
  double energy_J = 0.0;
  FlagBuffer flags;
};

template <class Model>
Evaluation evaluate(Model& model, const Particles& p, const Domain& d = kOpen) {
  Evaluation e;
  e.force.assign(p.size(), Vec3::Zero());
  e.torque.assign(p.size(), Vec3::Zero());
  e.moment.assign(p.size(), Vec3::Zero());
  const StepContext ctx{0.0, 0.0, 0, &d, &e.flags};
  FieldOutput out{e.force, e.torque, e.moment, 0.0};
  model.compute_field(p, d, ctx, out);
  e.energy_J = out.stored_energy_J;
  return e;
}

inline double alpha(double radius, double mu_r) {
  return 4.0 * kPi * std::pow(radius, 3) * (mu_r - 1) / (mu_r + 2);
}

/// Non-overlapping spheres in a cube of side `box` [m], radii in [0.7, 1.3] a, gaps >= 0.2 a.
inline Particles random_spheres(Index n, double box, unsigned seed, bool polydisperse = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  while (p.size() < n) {
    const Vec3 x(box * u(rng), box * u(rng), box * u(rng));
    const double r = polydisperse ? kA * (0.7 + 0.6 * u(rng)) : kA;
    bool free = true;
    for (Index j = 0; j < p.size() && free; ++j) {
      free = (p.position()[j] - x).norm() > r + p.radius()[j] + 0.2 * kA;
    }
    if (free) add(p, x, r, polydisperse ? 1000.0 + 2000.0 * u(rng) : 3000.0);
  }
  return p;
}

/// Gauss elimination with partial pivoting (the test's own dense solver).
inline std::vector<double> gauss_solve(std::vector<std::vector<double>> a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(a[r][c]) > std::abs(a[piv][c])) piv = r;
    std::swap(a[c], a[piv]);
    std::swap(b[c], b[piv]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  std::vector<double> x(n);
  for (std::size_t r = n; r-- > 0;) {
    double s = b[r];
    for (std::size_t k = r + 1; k < n; ++k) s -= a[r][k] * x[k];
    x[r] = s / a[r][r];
  }
  return x;
}

/// T(r) m / the PHYSICS.md pair force, written independently of the library.
inline Vec3 field_of(const Vec3& r, const Vec3& m) {
  const double d = r.norm();
  return (3.0 * m.dot(r) * r / std::pow(d, 5) - m / std::pow(d, 3)) / (4.0 * kPi);
}
inline Vec3 force_on_i(const Vec3& r_ij, const Vec3& mi, const Vec3& mj) {
  const double d = r_ij.norm();
  const Vec3 n = r_ij / d;
  return -3.0 * kMu0 / (4.0 * kPi * std::pow(d, 4)) *
         (mi.dot(n) * mj + mj.dot(n) * mi + mi.dot(mj) * n - 5.0 * mi.dot(n) * mj.dot(n) * n);
}

inline MutualSolverParameters with_solver(MutualSolver s, double tol = 1e-12) {
  MutualSolverParameters p;
  p.solver = s;
  p.relative_tolerance = tol;
  return p;
}
}  // namespace mrfluid::magnetic::test_support
