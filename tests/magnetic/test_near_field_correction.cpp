// Multiple time stepping with the near-field correction (magnetic/near_field_correction.hpp):
// the pair law against the point-dipole force and energy of dipole.hpp, and in a Simulation the
// lag of a K-step magnetic interval with and without the correction against K = 1 (which
// test_dynamics.cpp checks against an independent ODE integration).
#include <doctest/doctest.h>
#include <mrfluid/integrate/forces.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/near_field_correction.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include "dipole_test_support.hpp"

#include <cmath>
#include <cstdint>

using namespace mrfluid;
using namespace mrfluid::magnetic;

namespace {
constexpr double kA = 5e-6;          // radius [m]
constexpr double kDensity = 7870.0;  // [kg/m^3]
constexpr double kViscosity = 0.01;  // [Pa s]
constexpr double kMuR = 3000.0;

struct StokesDrag {
  [[nodiscard]] LinearDrag linear_drag(const Particles& p, Index i, const StepContext&) const {
    const double a = p.radius()[i];
    return LinearDrag{6 * constants::pi * kViscosity * a, 8 * constants::pi * kViscosity * a * a * a,
                      Vec3::Zero(), Vec3::Zero()};
  }
};

Particles pair_at(const Vec3& r_ij) {
  Particles p;
  p.add({.position_m = -0.5 * r_ij, .radius_m = kA, .density_kg_m3 = kDensity, .relative_permeability = kMuR});
  p.add({.position_m = 0.5 * r_ij, .radius_m = kA, .density_kg_m3 = kDensity, .relative_permeability = kMuR});
  return p;
}

PairKinematics kinematics(const Particles& p) {
  PairKinematics k;
  k.i = 0;
  k.j = 1;
  k.separation_m = p.position()[1] - p.position()[0];
  k.distance_m = k.separation_m.norm();
  k.normal = k.separation_m / k.distance_m;
  k.radius_i_m = k.radius_j_m = kA;
  k.overlap_m = 2 * kA - k.distance_m;
  k.particles = &p;
  return k;
}
}  // namespace

TEST_CASE("near-field correction: zero at a refresh, then F(r) - F(r_refresh) at the held moments") {
  const NearFieldCorrection<PointDipole> law{{.reach_gap_m = 4 * kA}};
  const Vec3 m_i(1e-9, 2e-10, 3e-9), m_j(-2e-10, 5e-10, 2.5e-9);  // [A m^2]
  const Vec3 r_refresh(1e-6, -2e-6, 2.3e-5), r_now(3e-6, 1e-6, 2.05e-5);
  FlagBuffer flags;

  Particles p = pair_at(r_refresh);
  p.magnetic_moment()[0] = m_i;
  p.magnetic_moment()[1] = m_j;
  NearFieldReference reference;
  StepContext ctx{0.0, 1e-7, 10, nullptr, &flags, true};
  const PairResult at_refresh = law.pair_force(kinematics(p), reference, ctx);
  CHECK(at_refresh.force_i_N.norm() == 0.0);
  CHECK(at_refresh.stored_energy_J == 0.0);
  REQUIRE(reference.valid);

  Particles later = pair_at(r_now);
  later.magnetic_moment()[0] = m_i;
  later.magnetic_moment()[1] = m_j;
  ctx.slow_refresh = false;
  ctx.step = 13;
  const PairResult r = law.pair_force(kinematics(later), reference, ctx);
  const Vec3 expected = dipole_pair_force(r_now, m_i, m_j) - dipole_pair_force(r_refresh, m_i, m_j);
  CHECK((r.force_i_N - expected).norm() <= 1e-12 * expected.norm());
  const double expected_energy = dipole_pair_energy(r_now, m_i, m_j) - dipole_pair_energy(r_refresh, m_i, m_j);
  CHECK(std::abs(r.stored_energy_J - expected_energy) <= 1e-12 * std::abs(expected_energy));
  CHECK(r.torque_i_Nm.norm() == 0.0);

  NearFieldReference never_refreshed;  // a pair that came within reach after the last solve
  CHECK(law.pair_force(kinematics(later), never_refreshed, ctx).force_i_N.norm() == 0.0);
}

TEST_CASE("near-field correction: a reach that is not positive is refused with its name") {
  CHECK_THROWS_WITH_AS(NearFieldCorrection<PointDipole>({.reach_gap_m = 0.0}),
                       doctest::Contains("NearFieldCorrection::reach_gap_m"), InvalidArgument);
}

namespace {
/// Time [s] at which two spheres released head to tail in H0 along z touch, with the magnetics
/// solved every `interval` steps, with or without the near-field correction.
template <bool Corrected>
double contact_time(std::uint64_t interval) {
  const double h0 = 5e4, r0 = 4 * kA, dt = 1e-8;
  using Magnetics = MutualDipoles<UniformField>;
  const Domain box{Vec3::Constant(-2e-4), Vec3::Constant(2e-4), {false, false, false}};
  const SimulationOptions options{.time_step_s = dt, .slow_interval_steps = interval};
  auto run = [](auto sim) { return test_support::time_to_contact(sim, 200000); };
  const Magnetics magnetics{UniformField(Vec3(0, 0, h0))};
  if constexpr (Corrected) {
    using Physics = Forces<Slow<Magnetics>, NearFieldCorrection<PointDipole>, StokesDrag>;
    return run(Simulation<VelocityVerlet, neighbour::AllPairs, Physics>{
        pair_at(Vec3(0, 0, r0)), box,
        Physics{Slow<Magnetics>{magnetics}, NearFieldCorrection<PointDipole>{{.reach_gap_m = 4 * kA}}, StokesDrag{}},
        options});
  } else {
    using Physics = Forces<Slow<Magnetics>, StokesDrag>;
    return run(Simulation<VelocityVerlet, neighbour::AllPairs, Physics>{
        pair_at(Vec3(0, 0, r0)), box, Physics{Slow<Magnetics>{magnetics}, StokesDrag{}}, options});
  }
}
}  // namespace

TEST_CASE("near-field correction removes most of the lag of a K-step magnetic interval") {
  const double reference = contact_time<false>(1);
  REQUIRE(reference > 0);
  CHECK(contact_time<true>(1) == doctest::Approx(reference).epsilon(1e-12));  // K = 1: nothing to correct
  for (const std::uint64_t k : {10, 50, 200}) {
    const double held = contact_time<false>(k);
    const double corrected = contact_time<true>(k);
    const double held_error = std::abs(held - reference) / reference;
    const double corrected_error = std::abs(corrected - reference) / reference;
    MESSAGE("K = " << k << ": contact time error held " << held_error << ", corrected " << corrected_error);
    CHECK(corrected_error < 0.2 * held_error);
  }
}

TEST_CASE("near-field correction: the energy ledger of a free two-sphere approach drifts less than with held forces") {
  // No drag, no contact: E_total = kinetic + stored is conserved at K = 1 to O(dt^2). Held
  // forces do work that no stored energy accounts for until the next solve; the correction's
  // work is balanced by its own stored energy within an interval.
  using Magnetics = MutualDipoles<UniformField>;
  const Domain box{Vec3::Constant(-2e-4), Vec3::Constant(2e-4), {false, false, false}};
  auto drift = [&](double reach_gap_m, std::uint64_t interval) {
    using Physics = Forces<Slow<Magnetics>, NearFieldCorrection<PointDipole>>;
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
        pair_at(Vec3(0, 0, 3 * kA)), box,
        Physics{Slow<Magnetics>{Magnetics{UniformField(Vec3(0, 0, 5e4))}},
                NearFieldCorrection<PointDipole>{{.reach_gap_m = reach_gap_m}}},
        SimulationOptions{.time_step_s = 1e-8, .slow_interval_steps = interval}};
    const double e0 = sim.energy().total_J();
    sim.run(400);  // ends on a solve for interval 50
    return std::abs(sim.energy().total_J() - e0) / std::abs(sim.energy().stored_J);
  };
  const double exact = drift(4 * kA, 1);
  const double held = drift(1e-30, 50);  // a reach no pair is within: no correction
  const double corrected = drift(4 * kA, 50);
  MESSAGE("relative ledger drift after 400 steps: K = 1 " << exact << ", K = 50 held " << held
                                                          << ", corrected " << corrected);
  CHECK(exact < 1e-8);
  CHECK(corrected < 0.25 * held);
}
