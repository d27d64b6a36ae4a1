#pragma once
// A test-only repulsive pair law and a small periodic random gas, to run Simulations that differ
// only in their neighbour search.
#include "neighbour_test_support.hpp"

#include <mrfluid/core/concepts.hpp>
#include <mrfluid/core/interaction.hpp>
#include <mrfluid/integrate/forces.hpp>
#include <mrfluid/integrate/simulation.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace neighbour_test {

/// A soft harmonic repulsion that reaches a surface gap `range_m` beyond contact:
/// F_i = -k s n_ij for s = R_i + R_j + range_m - |r_ij| > 0, energy k s^2 / 2.
struct SoftRepulsion {
  double stiffness_N_m = 3.0;
  double range_m = 0.3e-6;

  [[nodiscard]] double interaction_gap(const mrfluid::Particles&) const noexcept { return range_m; }
  [[nodiscard]] mrfluid::PairResult pair_force(const mrfluid::PairKinematics& k,
                                               const mrfluid::StepContext&) const noexcept {
    mrfluid::PairResult out;
    const double squeeze = k.overlap_m + range_m;
    if (squeeze > 0.0) {
      out.force_i_N = -stiffness_N_m * squeeze * k.normal;
      out.stored_energy_J = 0.5 * stiffness_N_m * squeeze * squeeze;
    }
    return out;
  }
  /// 2 / omega for the lightest pair, omega^2 = k / m*, m* >= m_min / 2.
  [[nodiscard]] double max_time_step(const mrfluid::Particles& p) const {
    const double m_min = *std::min_element(p.mass().begin(), p.mass().end());
    return 2.0 / std::sqrt(stiffness_N_m / (0.5 * m_min));
  }
};
static_assert(mrfluid::PairForce<SoftRepulsion>);

/// A periodic random gas: radii in [2, 10] um (5x), no initial overlap (random sequential
/// addition), random velocities of ~0.5 m/s and spins.
inline Particles random_gas(std::size_t n, const Domain& d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec3> x;
  std::vector<double> r;
  while (x.size() < n) {
    const double radius = 2e-6 * (1.0 + 4.0 * unit(rng));
    Vec3 c;
    for (int a = 0; a < 3; ++a) c[a] = d.lo()[a] + unit(rng) * d.length()[a];
    bool free = true;
    for (std::size_t k = 0; k < x.size() && free; ++k) {
      free = d.minimum_image(c - x[k]).norm() > radius + r[k] + 0.5e-6;
    }
    if (free) {
      x.push_back(c);
      r.push_back(radius);
    }
  }
  Particles p = make_particles(x, r);
  for (std::size_t i = 0; i < n; ++i) {
    p.velocity()[i] = 0.5 * Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5) * 2.0;
    p.angular_velocity()[i] = 1e4 * Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
  }
  return p;
}

inline mrfluid::SimulationOptions gas_options() {
  mrfluid::SimulationOptions o;
  o.time_step_s = 5e-8;
  return o;
}

/// Largest difference of unwrapped positions [m] and of velocities [m/s] between two states.
template <class A, class B>
std::pair<double, double> largest_difference(const A& a, const B& b) {
  double dx = 0.0;
  double dv = 0.0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    dx = std::max(dx, (a.particles().unwrapped_position(i, a.domain()) -
                       b.particles().unwrapped_position(i, b.domain()))
                          .norm());
    dv = std::max(dv, (a.particles().velocity()[i] - b.particles().velocity()[i]).norm());
  }
  return {dx, dv};
}

}  // namespace neighbour_test
