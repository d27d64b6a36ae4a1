// The sphere-wall contact kernel against hand-computed forces: geometry of both walls, the
// moving wall's friction and boundary work, the recorded wall forces, validation, checkpoints
// and the stability limit.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/contact/plane_walls.hpp>

#include <cmath>
#include <vector>

using namespace mrfluid;
using contact::PlaneWalls;
using contact::WallContacts;
using mrfluid::test::relative;

namespace {

constexpr double k_n = 3.0, c_n = 1e-6, mu = 0.5;
constexpr double radius = 5e-6, density = 7870.0;
const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};

PlaneWalls::Parameters table1() {
  return {.normal_stiffness_N_m = k_n,
          .normal_damping_N_s_m = c_n,
          .tangential_stiffness_N_m = k_n,
          .tangential_damping_N_s_m = c_n,
          .friction_coefficient = mu};
}

StepContext context(double dt_s, FlagBuffer& flags) {
  StepContext c;
  c.dt_s = dt_s;
  c.flags = &flags;
  return c;
}

}  // namespace

static_assert(BodyForce<PlaneWalls> && HasParticleState<PlaneWalls> && !PairForce<PlaneWalls>);
static_assert(BitwiseSerializable<WallContacts>);

TEST_CASE("each wall pushes an overlapping sphere back into the box with k delta") {
  const PlaneWalls walls{table1(), box};
  CHECK(walls.wall(PlaneWalls::lower).z_m == 0.0);
  CHECK(walls.wall(PlaneWalls::upper).z_m == 1e-4);
  Particles p;
  const double overlap = 2e-8;
  p.add({.position_m = Vec3(5e-5, 5e-5, radius - overlap),
         .radius_m = radius,
         .density_kg_m3 = density});
  p.add({.position_m = Vec3(5e-5, 5e-5, 1e-4 - radius + overlap),
         .radius_m = radius,
         .density_kg_m3 = density});
  p.add({.position_m = Vec3(5e-5, 5e-5, 5e-5), .radius_m = radius, .density_kg_m3 = density});
  FlagBuffer flags;
  std::vector<WallContacts> states(3);
  for (Index i = 0; i < 3; ++i) {
    const BodyResult r = walls.body_force(p, i, states[i], context(0.0, flags));
    const double expected_z = i == 0 ? k_n * overlap : (i == 1 ? -k_n * overlap : 0.0);
    CHECK(r.force_N[2] == relative(expected_z, 1e-12));
    CHECK(r.force_N.head<2>().norm() == 0.0);
    CHECK(r.stored_energy_J ==
          relative(i < 2 ? 0.5 * k_n * overlap * overlap : 0.0, 1e-12));
  }
  CHECK(states[0].force_N[PlaneWalls::lower][2] > 0.0);
  CHECK(states[0].force_N[PlaneWalls::upper].norm() == 0.0);
  CHECK(states[1].force_N[PlaneWalls::upper][2] < 0.0);
  const auto on_walls = PlaneWalls::force_on_walls_N(states);
  CHECK(on_walls[PlaneWalls::lower][2] == relative(-k_n * overlap, 1e-12));
  CHECK(on_walls[PlaneWalls::upper][2] == relative(k_n * overlap, 1e-12));
  CHECK(flags.size() == 0);
}

TEST_CASE("a wall moving along x drags a resting sphere with friction and does work on it") {
  const double wall_speed = 0.1;  // m/s, the paper's shear case
  const PlaneWalls walls{table1(), box, Vec3::Zero(), Vec3(wall_speed, 0, 0)};
  Particles p;
  const double overlap = 2e-8;
  p.add({.position_m = Vec3(5e-5, 5e-5, 1e-4 - radius + overlap),
         .radius_m = radius,
         .density_kg_m3 = density});
  FlagBuffer flags;
  std::vector<WallContacts> states(1);
  const BodyResult initial = walls.body_force(p, 0, states[0], context(0.0, flags));
  // Already sliding at the initial evaluation: the tangential dashpot's c_s 0.1 m/s = 1e-7 N
  // exceeds mu F_n = 3e-8 N, so friction is at the Coulomb limit from the start.
  CHECK(initial.force_N[0] == relative(mu * -initial.force_N[2], 1e-12));
  const double dt = 1e-8;
  const BodyResult r = walls.body_force(p, 0, states[0], context(dt, flags));
  // Sliding (the contact point moves at -0.1 m/s relative to the wall): f_x = mu F_n, along +x.
  const double normal = -r.force_N[2];
  CHECK(normal > 0.0);
  CHECK(r.force_N[0] == relative(mu * normal, 1e-12));
  // Torque on the sphere: l n x f with n = +z, l = R - delta/2: along +y.
  CHECK(r.torque_Nm[1] == relative((radius - overlap / 2) * r.force_N[0], 1e-12));
  // Boundary work: the wall's force at the wall's velocity, averaged over the two half kicks
  // (trapezoidal: the initial evaluation's force and this one's).
  CHECK(r.boundary_work_J ==
        relative(0.5 * (initial.force_N[0] + r.force_N[0]) * wall_speed * dt, 1e-12));
  CHECK(r.dissipated_energy_J > 0.0);
  CHECK(PlaneWalls::force_on_walls_N(states)[PlaneWalls::upper][0] ==
        relative(-r.force_N[0], 1e-12));
}

TEST_CASE("the wall history is forgotten once the sphere leaves the wall") {
  const PlaneWalls walls{table1(), box};
  Particles p;
  p.add({.position_m = Vec3(5e-5, 5e-5, radius - 1e-8),
         .velocity_m_s = Vec3(0.05, 0, 0.02),
         .radius_m = radius,
         .density_kg_m3 = density});
  FlagBuffer flags;
  WallContacts s;
  (void)walls.body_force(p, 0, s, context(0.0, flags));
  (void)walls.body_force(p, 0, s, context(1e-8, flags));
  CHECK(s.history[PlaneWalls::lower].touching);
  CHECK(s.history[PlaneWalls::lower].tangential_displacement_m.norm() > 0.0);
  p.position()[0][2] = radius + 1e-9;
  (void)walls.body_force(p, 0, s, context(1e-8, flags));
  CHECK(!s.history[PlaneWalls::lower].touching);
  CHECK(s.history[PlaneWalls::lower].tangential_displacement_m.norm() == 0.0);
}

TEST_CASE("wall geometry and velocities are validated") {
  using Wall = PlaneWalls::Wall;
  CHECK_THROWS_WITH_AS((PlaneWalls{table1(), Wall{1e-4}, Wall{0.0}}),
                       doctest::Contains("upper wall z_m = 0"), InvalidArgument);
  CHECK_THROWS_WITH_AS((PlaneWalls{table1(), Wall{0.0, Vec3(0, 0, 1)}, Wall{1e-4}}),
                       doctest::Contains("lower wall velocity_m_s[z] = 1"), InvalidArgument);
  CHECK_THROWS_WITH_AS((PlaneWalls{table1(), Wall{}, Wall{1e-4}}),
                       doctest::Contains("lower wall z_m = nan"), InvalidArgument);
  const Domain periodic{Vec3::Zero(), Vec3::Constant(1.0), {true, true, true}};
  CHECK_THROWS_WITH_AS((PlaneWalls{table1(), periodic}), doctest::Contains("periodic z"),
                       InvalidArgument);
  auto bad = table1();
  bad.normal_stiffness_N_m = -3.0;
  CHECK_THROWS_WITH_AS((PlaneWalls{bad, box}),
                       doctest::Contains("PlaneWalls::Parameters::normal_stiffness_N_m = -3"),
                       InvalidArgument);
  PlaneWalls walls{table1(), box};
  CHECK_THROWS_AS(walls.set_wall_velocity(2, Vec3::Zero()), InvalidArgument);
  walls.set_wall_velocity(PlaneWalls::upper, Vec3(0.1, 0, 0));
  CHECK(walls.wall(PlaneWalls::upper).velocity_m_s[0] == 0.1);
}

TEST_CASE("a sphere whose centre reaches the wall raises an error flag") {
  const PlaneWalls walls{table1(), box};
  Particles p;
  p.add({.position_m = Vec3(5e-5, 5e-5, 0.0), .radius_m = radius, .density_kg_m3 = density});
  FlagBuffer flags;
  WallContacts s;
  (void)walls.body_force(p, 0, s, context(0.0, flags));
  CHECK(flags.has_error());
  CHECK(flags[0].id_i == 0);
}

TEST_CASE("wall stability limit: the wall side drops out of the effective masses") {
  Particles p;
  p.add({.position_m = Vec3(1e-5, 1e-5, 1e-5), .radius_m = radius, .density_kg_m3 = density});
  p.add({.position_m = Vec3(3e-5, 1e-5, 1e-5), .radius_m = 2 * radius, .density_kg_m3 = density});
  const double m = p.mass()[0];
  auto limit = [](double k, double c, double mass) {  // resolved timing: zeta -> 2 zeta
    const double zeta = 2.0 * c / (2.0 * std::sqrt(k * mass));
    return 2.0 * (std::sqrt(1.0 + zeta * zeta) - zeta) / std::sqrt(k / mass);
  };
  const double expected = std::min(limit(k_n, c_n, m), limit(k_n, c_n, m / 3.5));
  CHECK(PlaneWalls{table1(), box}.max_time_step(p) == relative(expected, 1e-12));
}
