// Lubrication: the squeeze-film kernel against 6 pi mu a*^2 (dh/dt) / h with its cut-offs, a sphere
// pushed towards a wall and two spheres pushed together, against an independent RK4 solution of
// m_e dv/dt = F - 6 pi mu a v - 6 pi mu a*^2 s v / h and the quasi-steady lubrication asymptote
// dh/dt = -F / (6 pi mu a (1 + a / h)); the explicit time-step bound.
#include <doctest/doctest.h>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/lubrication.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>
#include <mrfluid/fluid/wall_lubrication.hpp>

#include "fluid_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

using namespace mrfluid;
using namespace fluid_test;

namespace {

const fluid::FluidProperties oil{oil_density_kg_m3, oil_viscosity_Pa_s};
constexpr double a = table1_radius_m;
const fluid::LubricationGaps gaps{.minimum_gap_m = 0.02 * a, .maximum_gap_m = a};

/// Independent reference: a sphere (or each of a symmetric pair) pushed by F, gap h, approach
/// dh/dt = -closing v, m_e dv/dt = F - 6 pi mu a v - 6 pi mu a*^2 closing v / max(h, h_min) (0 above
/// h_max), by RK4 with `substeps` per output step.
struct ApproachReference {
  double force, effective_mass, reduced_radius, closing;
  [[nodiscard]] double resistance(double h) const {
    const double lub = h > gaps.maximum_gap_m ? 0.0
                                               : 6 * pi * oil_viscosity_Pa_s * reduced_radius * reduced_radius * closing /
                                                     std::max(h, gaps.minimum_gap_m);
    return 6 * pi * oil_viscosity_Pa_s * a + lub;
  }
  void advance(double& h, double& v, double dt, int substeps) const {
    const double k = dt / substeps;
    auto acc = [&](double hh, double vv) { return (force - resistance(hh) * vv) / effective_mass; };
    for (int s = 0; s < substeps; ++s) {
      const double h1 = -closing * v, v1 = acc(h, v);
      const double h2 = -closing * (v + 0.5 * k * v1), v2 = acc(h + 0.5 * k * h1, v + 0.5 * k * v1);
      const double h3 = -closing * (v + 0.5 * k * v2), v3 = acc(h + 0.5 * k * h2, v + 0.5 * k * v2);
      const double h4 = -closing * (v + k * v3), v4 = acc(h + k * h3, v + k * v3);
      h += k / 6 * (h1 + 2 * h2 + 2 * h3 + h4);
      v += k / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
    }
  }
};


TEST_CASE("lubrication kernel: 6 pi mu a*^2 (dh/dt) / h along n for unequal spheres, held at h_min, zero above h_max") {
  const fluid::Lubrication lub{oil, gaps};
  CHECK(lub.interaction_gap(Particles{}) == gaps.maximum_gap_m);
  Particles p;
  p.add({.position_m = Vec3::Zero(), .radius_m = a, .density_kg_m3 = iron_density_kg_m3});
  p.add({.position_m = Vec3(1, 0, 0), .radius_m = 3 * a, .density_kg_m3 = iron_density_kg_m3});
  const double a_star = a * 3 * a / (4 * a);
  for (const double h : {0.001 * a, 0.05 * a, 0.3 * a, 0.99 * a, 1.01 * a}) {
    PairKinematics k;
    k.normal = Vec3(0.6, 0.8, 0.0);
    k.radius_i_m = a;
    k.radius_j_m = 3 * a;
    k.effective_radius_m = a_star;
    k.overlap_m = -h;
    k.velocity_i_m_s = Vec3(1e-3, 2e-3, 0);   // approaching j: dh/dt = (v_j - v_i).n < 0
    k.velocity_j_m_s = Vec3(-1e-3, 0, 5e-4);
    const double closing = (k.velocity_j_m_s - k.velocity_i_m_s).dot(k.normal);
    const StepContext ctx{0.0, 1e-8};
    const PairResult r = lub.pair_force(k, ctx);
    const double h_used = std::max(h, gaps.minimum_gap_m);
    const double expected = h > gaps.maximum_gap_m ? 0.0 : 6 * pi * oil_viscosity_Pa_s * a_star * a_star * closing / h_used;
    INFO("h / a = " << h / a);
    CHECK((r.force_i_N - expected * k.normal).norm() <= 1e-14 * std::abs(expected));
    if (h <= gaps.maximum_gap_m) CHECK(r.force_i_N.dot(k.normal) < 0.0);  // pushes i away from j
    CHECK(std::abs(r.dissipated_energy_J - expected * closing * 1e-8) <= 1e-13 * std::abs(expected * closing * 1e-8));
    CHECK(r.torque_i_Nm.norm() == 0.0);
  }
  // continuous variant: 6 pi mu a*^2 (1/h - 1/h_max), zero at h_max
  fluid::LubricationGaps smooth = gaps;
  smooth.vanish_at_maximum_gap = true;
  const fluid::Lubrication continuous{oil, smooth};
  for (const double h : {0.001 * a, 0.3 * a, a}) {
    const double h_used = std::max(h, gaps.minimum_gap_m);
    const double expected = 6 * pi * oil_viscosity_Pa_s * a_star * a_star * (1 / h_used - 1 / gaps.maximum_gap_m);
    CHECK(std::abs(continuous.resistance_kg_s(a_star, h) - expected) <= 1e-14 * std::abs(lub.resistance_kg_s(a_star, h)));
  }
  CHECK(continuous.resistance_kg_s(a_star, gaps.maximum_gap_m) == 0.0);
}

struct ApproachErrors {
  double gap = 0.0;             ///< max |h - h_ref| / a
  double speed = 0.0;           ///< max |v - v_ref| / v_ref
  double quasi_steady = 0.0;    ///< max deviation from the asymptote in 0.05 < h/a < 0.8 (wall)
  double floor_speed = 0.0;     ///< speed at the end, below h_min (wall)
  double ledger = 0.0;          ///< |Delta total energy| / work (wall)
  double momentum = 0.0;        ///< max |p_1 + p_2| / |p_1| (pair)
  double final_gap = 0.0;       ///< h / a at the end
  int steps = 0;
};

ApproachErrors wall_approach(double force, double dt) {
  const Domain box{Vec3::Zero(), Vec3(1e-4, 1e-4, 1e-4), {true, true, false}};
  const double h0 = 1.5 * a;
  const double m = iron_density_kg_m3 * sphere_volume(a), m_e = m + 0.5 * oil_density_kg_m3 * sphere_volume(a);
  using Physics = Forces<ConstantForce, fluid::StokesDrag<>, fluid::AddedMass<>, fluid::WallLubrication>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      one_sphere(a, iron_density_kg_m3, Vec3(5e-5, 5e-5, a + h0)), box,
      Physics{ConstantForce{Vec3(0, 0, -force)}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil}, fluid::WallLubrication{oil, gaps}},
      {.time_step_s = dt}};
  const ApproachReference ref{force, m_e, a, 1.0};
  double h_ref = h0, v_ref = 0.0;
  const double gamma = 6 * pi * oil_viscosity_Pa_s * a;
  const double e0 = sim.energy().total_J();
  ApproachErrors e;
  while (h_ref > -0.5 * gaps.minimum_gap_m && e.steps < 1000000) {
    sim.step();
    ref.advance(h_ref, v_ref, dt, 10);
    ++e.steps;
    const double h = sim.particles().position()[0][2] - a;
    const double v = -sim.particles().velocity()[0][2];
    e.gap = std::max(e.gap, std::abs(h - h_ref) / a);
    e.speed = std::max(e.speed, std::abs(v - v_ref) / v_ref);
    if (h > 0.05 * a && h < 0.8 * a) {
      e.quasi_steady = std::max(e.quasi_steady, relative_error(v, force / (gamma * (1 + a / h))));
    }
  }
  e.floor_speed = -sim.particles().velocity()[0][2];
  e.ledger = std::abs(sim.energy().total_J() - e0) / (force * (h0 - h_ref));
  e.final_gap = (sim.particles().position()[0][2] - a) / a;
  return e;
}

ApproachErrors pair_approach(double force, double dt, double duration) {
  const double h0 = 0.8 * a;
  const double m = iron_density_kg_m3 * sphere_volume(a), m_e = m + 0.5 * oil_density_kg_m3 * sphere_volume(a);
  Particles p;
  p.add({.position_m = Vec3(-a - 0.5 * h0, 0, 0), .radius_m = a, .density_kg_m3 = iron_density_kg_m3});
  p.add({.position_m = Vec3(a + 0.5 * h0, 0, 0), .radius_m = a, .density_kg_m3 = iron_density_kg_m3});
  struct Squeeze {  // +F on the left sphere, -F on the right one
    double force_N;
    BodyResult body_force(const Particles& ps, Index i, const StepContext&) const {
      BodyResult r;
      r.force_N = Vec3(ps.position()[i][0] < 0 ? force_N : -force_N, 0, 0);
      return r;
    }
  };
  using Physics = Forces<Squeeze, fluid::StokesDrag<>, fluid::AddedMass<>, fluid::Lubrication>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, open_box, Physics{Squeeze{force}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil}, fluid::Lubrication{oil, gaps}},
      {.time_step_s = dt}};
  const ApproachReference ref{force, m_e, 0.5 * a, 2.0};
  double h_ref = h0, v_ref = 0.0;
  ApproachErrors e;
  e.steps = static_cast<int>(std::lround(duration / dt));
  for (int n = 0; n < e.steps; ++n) {
    sim.step();
    ref.advance(h_ref, v_ref, dt, 10);
    const auto v = sim.particles().velocity();
    e.speed = std::max(e.speed, std::abs(v[0][0] - v_ref) / v_ref);
    e.momentum = std::max(e.momentum, (v[0] + v[1]).norm() / v[0].norm());
  }
  const double h = sim.particles().position()[1][0] - sim.particles().position()[0][0] - 2 * a;
  e.gap = std::abs(h - h_ref) / a;
  e.final_gap = h / a;
  return e;
}

}  // namespace

TEST_CASE("a sphere pushed towards a wall slows as the lubrication asymptote predicts") {
  // F = 2e-8 N on a Table 1 sphere: the approach takes ~1.4 ms against tau = 4.6 us, so the speed
  // follows F / (6 pi mu a (1 + a/h)) up to the inertial lag tau_eff d ln v / dt (~ 0.3%).
  const ApproachErrors e = wall_approach(2e-8, 2e-8);
  const ApproachErrors half = wall_approach(2e-8, 1e-8);
  const double gamma = 6 * pi * oil_viscosity_Pa_s * a;
  MESSAGE("wall approach, " << e.steps << " steps of 2e-8 s: max |h - h_ref| / a = " << e.gap << ", max |v - v_ref| / v_ref = "
          << e.speed << " (dt / 2: " << half.speed << "); max deviation from F / (6 pi mu a (1 + a/h)) for 0.05 < h/a < 0.8: "
          << e.quasi_steady << "; ledger drift / work = " << e.ledger);
  CHECK(e.gap < 1e-4);
  CHECK(e.speed < 2e-3);  // largest at the step that crosses h_max, where the force switches on
  CHECK(half.speed < 0.8 * e.speed);  // (the crossing of the switch makes the order irregular)
  CHECK(e.quasi_steady < 5e-3);
  CHECK(e.final_gap < 0.0);  // reached the floor h < h_min, where the resistance is held
  CHECK(e.floor_speed == rel(2e-8 / (gamma * (1 + a / gaps.minimum_gap_m))).epsilon(1e-3));
  CHECK(e.ledger < 1e-3);
}

TEST_CASE("two equal spheres pushed together: symmetric, momentum conserved, against the RK4 reference") {
  const ApproachErrors e = pair_approach(1e-7, 2e-8, 8e-5);
  const ApproachErrors half = pair_approach(1e-7, 1e-8, 8e-5);
  MESSAGE("sphere pair: final gap h/a " << e.final_gap << ", max |h - h_ref| / a = " << e.gap << ", max |v - v_ref| / v_ref = "
          << e.speed << " (dt / 2: " << half.speed << ")");
  CHECK(e.final_gap < 0.1);
  CHECK(e.gap < 1e-4);
  CHECK(e.speed < 2e-3);  // largest in the first steps from rest
  CHECK(half.speed == rel(0.5 * e.speed).epsilon(0.2));
  CHECK(e.momentum < 1e-12);
}

TEST_CASE("lubrication: explicit time-step bound enforced, bad gaps refused") {
  Particles p = one_sphere(a, iron_density_kg_m3, Vec3(0, 0, 2 * a));
  const fluid::Lubrication lub{oil, gaps};
  const double bound = 2 * gaps.minimum_gap_m * iron_density_kg_m3 * sphere_volume(a) / (6 * pi * oil_viscosity_Pa_s * a * a);
  CHECK(lub.max_time_step(p) == rel(bound).epsilon(1e-14));
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  CHECK_THROWS_AS((Sim<fluid::Lubrication>{p, box, Forces{lub}, {.time_step_s = 0.5 * bound}}), InvalidArgument);
  CHECK_NOTHROW((Sim<fluid::Lubrication>{p, box, Forces{lub}, {.time_step_s = 0.2 * bound}}));
  CHECK_THROWS_WITH_AS(fluid::Lubrication(oil, {.minimum_gap_m = 1e-7, .maximum_gap_m = 1e-8}),
                       doctest::Contains("Lubrication::maximum_gap_m = 1e-08"), InvalidArgument);
  CHECK_THROWS_WITH_AS(fluid::WallLubrication(oil, {.minimum_gap_m = 0.0, .maximum_gap_m = 1e-8}),
                       doctest::Contains("WallLubrication::minimum_gap_m = 0"), InvalidArgument);
  // a periodic z axis has no walls: the run stops with a clear error
  CHECK_THROWS_WITH_AS((Sim<fluid::WallLubrication>{p, open_box, Forces{fluid::WallLubrication{oil, gaps}}, {.time_step_s = 1e-9}}),
                       doctest::Contains("bounded z axis"), SimulationError);
}
