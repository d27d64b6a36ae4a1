// All fluid policies in one force set with the DEM contact law: spheres drawn together in shear
// flow collide, the run stays finite, the energy ledger closes, and a checkpoint resumes the run
// bit for bit (pair contact history, per-particle history memory and all).
#include <doctest/doctest.h>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/fluid/fluid.hpp>

#include "fluid_test_support.hpp"

#include <cmath>

using namespace mrfluid;
using namespace fluid_test;

namespace {

const fluid::FluidProperties oil{oil_density_kg_m3, oil_viscosity_Pa_s};
constexpr double box_m = 1e-4;
constexpr double a = table1_radius_m;

/// Pulls every sphere towards the box centre (so that they meet), with its potential energy.
struct Trap {
  double stiffness_N_m = 0.02;
  BodyResult body_force(const Particles& p, Index i, const StepContext&) const {
    const Vec3 offset = p.position()[i] - Vec3::Constant(0.5 * box_m);
    BodyResult r;
    r.force_N = -stiffness_N_m * offset;
    r.stored_energy_J = 0.5 * stiffness_N_m * offset.squaredNorm();
    return r;
  }
};

using Flow = fluid::CouetteFlow;
using Physics = Forces<contact::LinearSpringDashpot, Trap, fluid::Drag<fluid::SchillerNaumann, Flow>, fluid::AddedMass<Flow>,
                       fluid::RotationalDrag<Flow>, fluid::BassetHistory<Flow>, fluid::Lubrication, fluid::WallLubrication>;
using Scene = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;

Scene make_scene() {
  const double dt = 1e-7;  // Table 1
  const Flow flow{{.wall_speed_m_s = 0.1, .z_lower_m = 0.0, .z_upper_m = box_m}};
  Particles p;
  const Vec3 c = Vec3::Constant(0.5 * box_m);
  const double d = 2.6 * a;
  for (const Vec3& offset : {Vec3(-d, 0, 0), Vec3(d, 0, 0), Vec3(0, -d, 0.2 * a), Vec3(0, d, -0.2 * a), Vec3(0, 0, 3 * a),
                             Vec3(0.3 * a, 0.1 * a, -3 * a)}) {
    p.add({.position_m = c + offset, .radius_m = a, .density_kg_m3 = iron_density_kg_m3});
  }
  const fluid::LubricationGaps gaps{.minimum_gap_m = 0.1 * a, .maximum_gap_m = 0.5 * a};
  return Scene{p, Domain{Vec3::Zero(), Vec3::Constant(box_m), {true, true, false}},
               Physics{contact::LinearSpringDashpot{{.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = 1e-6,
                                                     .tangential_stiffness_N_m = 3.0, .tangential_damping_N_s_m = 1e-6,
                                                     .friction_coefficient = 0.5}},
                       Trap{}, fluid::Drag<fluid::SchillerNaumann, Flow>{oil, flow}, fluid::AddedMass<Flow>{oil, flow},
                       fluid::RotationalDrag<Flow>{oil, flow}, fluid::BassetHistory<Flow>{oil, {.time_step_s = dt}, flow},
                       fluid::Lubrication{oil, gaps}, fluid::WallLubrication{oil, gaps}},
               {.time_step_s = dt}};
}

}  // namespace

// A scene that leaves the fluid out compiles none of it: no drag, no added mass in its set.
static_assert(!Forces<contact::LinearSpringDashpot>::any_linear_drag && !Forces<contact::LinearSpringDashpot>::any_added_mass);
static_assert(Physics::any_linear_drag && Physics::any_added_mass && Physics::any_pair && Physics::any_body);

TEST_CASE("contact, trap and every fluid policy in one force set: collisions in shear flow, ledger, checkpoint") {
  Scene sim = make_scene();
  const double e0 = sim.energy().total_J();
  double deepest_overlap = 0.0;
  auto watch = [&](const Snapshot& s) {
    for (const auto& pair : s.pairs) {
      const double distance = s.domain.minimum_image(s.particles.position()[pair.j] - s.particles.position()[pair.i]).norm();
      deepest_overlap = std::max(deepest_overlap, 2 * a - distance);
    }
  };
  sim.run(1500, watch);
  OutArchive archive;
  sim.save(archive);
  sim.run(1500, watch);
  MESSAGE("composition: deepest overlap " << deepest_overlap / a << " a; ledger: dissipated " << sim.energy().dissipated_J
          << " J, drag work " << sim.energy().drag_work_J << " J, |total - total_0| " << std::abs(sim.energy().total_J() - e0) << " J");
  CHECK(deepest_overlap > 0.0);  // the spheres did collide
  CHECK(deepest_overlap < 0.05 * a);
  for (Index i = 0; i < sim.particles().size(); ++i) {
    CHECK(sim.particles().velocity()[i].allFinite());
    CHECK(sim.particles().angular_velocity()[i].norm() > 0.0);  // shear spins them
  }
  // The ledger: everything the trap released went to kinetic energy, dissipation and drag work
  // (the flow's work on the particles enters the drag work with the opposite sign).
  const double scale = std::abs(sim.energy().drag_work_J) + sim.energy().dissipated_J;
  CHECK(std::abs(sim.energy().total_J() - e0) < 5e-3 * scale);

  Scene resumed = make_scene();
  InArchive in(archive.bytes());
  resumed.load(in);
  resumed.run(1500);
  for (Index i = 0; i < sim.particles().size(); ++i) {
    CHECK(resumed.particles().position()[i] == sim.particles().position()[i]);
    CHECK(resumed.particles().velocity()[i] == sim.particles().velocity()[i]);
    CHECK(resumed.particles().angular_velocity()[i] == sim.particles().angular_velocity()[i]);
  }
}
