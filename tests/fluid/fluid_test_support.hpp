#pragma once
// Shared by the fluid tests: the paper's materials (Table 1), a constant force and a one-particle
// scene. Expected values are computed in the tests from the formulas of PHYSICS.md, never by the
// code under test.
#include "approx.hpp"

#include <doctest/doctest.h>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <limits>

namespace fluid_test {

using namespace mrfluid;

inline constexpr double oil_density_kg_m3 = 828.5;   // Table 1
inline constexpr double oil_viscosity_Pa_s = 0.01;   // Table 1
inline constexpr double iron_density_kg_m3 = 7870.0; // Table 1
inline constexpr double table1_radius_m = 5e-6;      // diameter 0.01 mm
inline constexpr double pi = 3.14159265358979323846;

inline double sphere_volume(double a) { return 4.0 / 3.0 * pi * a * a * a; }

/// A constant force and torque on every particle (the test's own body policy).
struct ConstantForce {
  Vec3 force_N = Vec3::Zero();
  Vec3 torque_Nm = Vec3::Zero();
  BodyResult body_force(const Particles& p, Index i, const StepContext&) const {
    BodyResult r;
    r.force_N = force_N;
    r.torque_Nm = torque_Nm;
    r.stored_energy_J = -force_N.dot(p.position()[i]);  // potential of a constant force
    return r;
  }
};

/// One sphere at x in an open periodic box (no walls).
inline Particles one_sphere(double radius_m, double density_kg_m3, const Vec3& x = Vec3::Zero(),
                            const Vec3& v = Vec3::Zero(), const Vec3& w = Vec3::Zero()) {
  Particles p;
  p.add({.position_m = x, .velocity_m_s = v, .angular_velocity_rad_s = w, .radius_m = radius_m,
         .density_kg_m3 = density_kg_m3});
  return p;
}

inline const Domain open_box{Vec3::Constant(-1e3), Vec3::Constant(1e3), {true, true, true}};

template <class... P>
using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Forces<P...>>;

/// A purely relative doctest::Approx (tests/approx.hpp): doctest's own adds epsilon * 1.0 (its
/// default scale) to the tolerance, which would make every check on a small SI quantity pass.
/// Set the tolerance with .epsilon(); the default is doctest's, 100 float epsilons.
inline doctest::Approx rel(double value) {
  constexpr double doctest_default = 100.0 * std::numeric_limits<float>::epsilon();
  return mrfluid::test::relative(value, doctest_default);
}

inline double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

}  // namespace fluid_test
