// The sphere-sphere contact kernel, one evaluation at a time, against hand-computed forces:
// validation, sign convention, Eqs. 1-5, the no-tension rule, the Coulomb cap, torques and their
// balance, the rotation and reset of the tangential history, checkpoints and the stability limit.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/contact/linear_spring_dashpot.hpp>

#include <cmath>
#include <vector>

using namespace mrfluid;
using contact::ContactHistory;
using contact::LinearSpringDashpot;
using mrfluid::test::relative;

namespace {

constexpr double k_table1 = 3.0;   // N/m, Table 1
constexpr double c_table1 = 1e-6;  // N s/m
constexpr double mu_table1 = 0.5;
constexpr double radius = 5e-6;     // m, 10 um spheres
constexpr double density = 7870.0;  // kg/m^3

LinearSpringDashpot::Parameters table1() {
  return {.normal_stiffness_N_m = k_table1,
          .normal_damping_N_s_m = c_table1,
          .tangential_stiffness_N_m = k_table1,
          .tangential_damping_N_s_m = c_table1,
          .friction_coefficient = mu_table1};
}

/// Two spheres, i at the origin and j on the unit direction `n` at distance d, with velocities.
struct Pair {
  Particles particles;
  PairKinematics k;
  Pair(double r_i, double r_j, double distance, const Vec3& n, const Vec3& v_i = Vec3::Zero(),
       const Vec3& v_j = Vec3::Zero(), const Vec3& w_i = Vec3::Zero(),
       const Vec3& w_j = Vec3::Zero()) {
    particles.add({.position_m = Vec3::Zero(),
                   .velocity_m_s = v_i,
                   .angular_velocity_rad_s = w_i,
                   .radius_m = r_i,
                   .density_kg_m3 = density});
    particles.add({.position_m = distance * n,
                   .velocity_m_s = v_j,
                   .angular_velocity_rad_s = w_j,
                   .radius_m = r_j,
                   .density_kg_m3 = density});
    k.i = 0;
    k.j = 1;
    k.id_i = 0;
    k.id_j = 1;
    k.separation_m = distance * n;
    k.distance_m = distance;
    k.normal = n;
    k.radius_i_m = r_i;
    k.radius_j_m = r_j;
    k.overlap_m = r_i + r_j - distance;
    k.velocity_i_m_s = v_i;
    k.velocity_j_m_s = v_j;
    k.angular_velocity_i_rad_s = w_i;
    k.angular_velocity_j_rad_s = w_j;
    k.effective_radius_m = r_i * r_j / (r_i + r_j);
    k.effective_mass_kg =
        particles.mass()[0] * particles.mass()[1] / (particles.mass()[0] + particles.mass()[1]);
    k.particles = &particles;
  }
};

StepContext context(double dt_s, FlagBuffer& flags) {
  StepContext c;
  c.dt_s = dt_s;
  c.flags = &flags;
  return c;
}

}  // namespace

static_assert(PairForce<LinearSpringDashpot>);
static_assert(HasPairState<LinearSpringDashpot>);
static_assert(LimitsTimeStep<LinearSpringDashpot>);
static_assert(BitwiseSerializable<ContactHistory>);
static_assert(!BodyForce<LinearSpringDashpot>);

TEST_CASE("contact parameters are required and validated, naming the field and its value") {
  CHECK_NOTHROW(LinearSpringDashpot{table1()});
  auto missing = table1();
  missing.tangential_damping_N_s_m = std::nan("");
  CHECK_THROWS_WITH_AS(
      LinearSpringDashpot{missing},
      doctest::Contains("LinearSpringDashpot::Parameters::tangential_damping_N_s_m = nan"),
      InvalidArgument);
  CHECK_THROWS_WITH_AS(LinearSpringDashpot{LinearSpringDashpot::Parameters{}},
                       doctest::Contains("normal_stiffness_N_m = nan (not set)"), InvalidArgument);
  auto negative = table1();
  negative.friction_coefficient = -0.1;
  CHECK_THROWS_WITH_AS(
      LinearSpringDashpot{negative},
      doctest::Contains("friction_coefficient = -0.1 is invalid: expected a finite number >= 0"),
      InvalidArgument);
  auto zero_stiffness = table1();
  zero_stiffness.normal_stiffness_N_m = 0.0;
  CHECK_THROWS_WITH_AS(
      LinearSpringDashpot{zero_stiffness},
      doctest::Contains("normal_stiffness_N_m = 0 is invalid: expected a finite number > 0"),
      InvalidArgument);
  auto infinite = table1();
  infinite.normal_damping_N_s_m = INFINITY;
  CHECK_THROWS_AS(LinearSpringDashpot{infinite}, InvalidArgument);
}

TEST_CASE("two overlapping spheres at rest repel with k_n delta (sign convention)") {
  const LinearSpringDashpot law{table1()};
  FlagBuffer flags;
  const Vec3 n = Vec3(1.0, 2.0, -0.5).normalized();
  const double overlap = 1e-8;
  Pair pair(radius, radius, 2 * radius - overlap, n);
  ContactHistory h;
  const PairResult r = law.pair_force(pair.k, h, context(0.0, flags));
  // The force on i points from j to i (away from j): -n, magnitude k delta.
  CHECK(pair.k.overlap_m == relative(overlap, 1e-10));
  CHECK((r.force_i_N + k_table1 * pair.k.overlap_m * n).norm() <= 1e-15 * k_table1 * overlap);
  CHECK(r.force_i_N.dot(n) < 0.0);
  CHECK(r.torque_i_Nm.norm() == 0.0);
  CHECK(r.stored_energy_J ==
        relative(0.5 * k_table1 * pair.k.overlap_m * pair.k.overlap_m, 1e-14));
  CHECK(r.dissipated_energy_J == 0.0);
  CHECK(h.touching);
  CHECK(flags.size() == 0);
}

TEST_CASE("normal dashpot: F_n = k delta + c d(delta)/dt, and the no-tension rule") {
  FlagBuffer flags;
  const Vec3 n = Vec3::UnitX();
  const double overlap = 1e-8;
  SUBCASE("approaching: the dashpot adds to the spring") {
    const LinearSpringDashpot law{table1()};
    Pair pair(radius, radius, 2 * radius - overlap, n, Vec3(0.05, 0, 0), Vec3(-0.05, 0, 0));
    ContactHistory h;
    const PairResult r = law.pair_force(pair.k, h, context(0.0, flags));
    CHECK(r.force_i_N[0] == relative(-(k_table1 * overlap + c_table1 * 0.1), 1e-14));
  }
  SUBCASE("separating faster than k delta / c: no tension, the contact has ended") {
    const LinearSpringDashpot law{table1()};
    Pair pair(radius, radius, 2 * radius - overlap, n, Vec3(-0.05, 0, 0), Vec3(0.05, 0, 0),
              Vec3(0, 0, 3e4), Vec3(0, 0, 3e4));
    ContactHistory h;
    h.touching = true;
    h.pressed = true;
    h.overlap_m = overlap;
    h.tangential_displacement_m = Vec3(0, 1e-9, 0);
    const PairResult r = law.pair_force(pair.k, h, context(1e-9, flags));
    CHECK(r.force_i_N.norm() == 0.0);
    CHECK(r.torque_i_Nm.norm() == 0.0);
    CHECK(r.stored_energy_J == 0.0);
    CHECK(h.tangential_displacement_m.norm() == 0.0);  // history reset at F_n = 0
    CHECK(!h.pressed);
    CHECK(h.touching);  // the spheres still overlap
  }
  SUBCASE("separating with tension allowed: the dashpot pulls") {
    auto p = table1();
    p.allow_tension = true;
    const LinearSpringDashpot law{p};
    Pair pair(radius, radius, 2 * radius - overlap, n, Vec3(-0.05, 0, 0), Vec3(0.05, 0, 0));
    ContactHistory h;
    const PairResult r = law.pair_force(pair.k, h, context(0.0, flags));
    CHECK(r.force_i_N[0] == relative(-(k_table1 * overlap - c_table1 * 0.1), 1e-14));
    CHECK(r.force_i_N[0] > 0.0);  // towards j: tension
  }
}

TEST_CASE("tangential spring-dashpot: displacement accumulates v_t dt; the force opposes it") {
  // Plain timing, constant velocities: after n steps u = n v_t dt and f = -k_s u - c_s v_t exactly.
  auto p = table1();
  p.timing = contact::ContactTiming::plain;
  p.friction_coefficient = 100.0;  // stick
  const LinearSpringDashpot law{p};
  FlagBuffer flags;
  const double overlap = 2e-8;
  const Vec3 v_i(0, 0.01, 0);  // i slides along +y relative to j
  Pair pair(radius, radius, 2 * radius - overlap, Vec3::UnitX(), v_i);
  ContactHistory h;
  const double dt = 1e-8;
  PairResult r = law.pair_force(pair.k, h, context(0.0, flags));
  for (int step = 1; step <= 5; ++step) {
    r = law.pair_force(pair.k, h, context(dt, flags));
    const Vec3 u = step * dt * v_i;
    CHECK((h.tangential_displacement_m - u).norm() <= 1e-12 * u.norm());
    const Vec3 expected = -k_table1 * overlap * Vec3::UnitX() - k_table1 * u - c_table1 * v_i;
    CHECK((r.force_i_N - expected).norm() <= 1e-12 * expected.norm());
  }
  CHECK(r.force_i_N[1] < 0.0);
}

TEST_CASE("Coulomb cap: sliding gives |f_s| = mu |F_n| with the spring carrying it") {
  const LinearSpringDashpot law{table1()};
  FlagBuffer flags;
  const double overlap = 2e-8;
  const Vec3 n = Vec3::UnitZ();
  const Vec3 v_i(0.3, -0.4, 0.0);  // fast sliding
  Pair pair(radius, radius, 2 * radius - overlap, n, v_i);
  ContactHistory h;
  PairResult r = law.pair_force(pair.k, h, context(0.0, flags));
  for (int step = 0; step < 4; ++step) r = law.pair_force(pair.k, h, context(1e-8, flags));
  const double normal = -r.force_i_N.dot(n);
  const Vec3 tangential = r.force_i_N + normal * n;
  CHECK(normal == relative(k_table1 * overlap, 1e-12));  // at rest along n
  CHECK(tangential.norm() == relative(mu_table1 * normal, 1e-12));
  CHECK((tangential.normalized() + v_i.normalized()).norm() < 1e-12);  // opposes the sliding
  CHECK(h.tangential_displacement_m.norm() * k_table1 ==
        relative(tangential.norm(), 1e-12));
  CHECK(h.tangential_displacement_m.dot(v_i) > 0.0);
}

TEST_CASE("torques on both spheres; the contact-point lever arm balances the force couple") {
  FlagBuffer flags;
  const double r_i = radius, r_j = 2.5 * radius, overlap = 3e-8;
  const Vec3 n = Vec3(0.3, -0.2, 0.9).normalized();
  const Vec3 v_i(0.02, 0.05, -0.01), w_i(1e3, -2e3, 5e2), w_j(-4e2, 1e2, 3e3);
  for (const auto lever : {contact::LeverArm::contact_point, contact::LeverArm::radius}) {
    auto p = table1();
    p.lever_arm = lever;
    const LinearSpringDashpot law{p};
    Pair pair(r_i, r_j, r_i + r_j - overlap, n, v_i, Vec3::Zero(), w_i, w_j);
    ContactHistory h;
    PairResult r = law.pair_force(pair.k, h, context(0.0, flags));
    r = law.pair_force(pair.k, h, context(1e-8, flags));
    const Vec3 tangential = r.force_i_N - r.force_i_N.dot(n) * n;
    REQUIRE(tangential.norm() > 0.0);
    const double l_i = lever == contact::LeverArm::contact_point ? r_i - overlap / 2 : r_i;
    const double l_j = lever == contact::LeverArm::contact_point ? r_j - overlap / 2 : r_j;
    CHECK((r.torque_i_Nm - l_i * n.cross(tangential)).norm() <= 1e-12 * r.torque_i_Nm.norm());
    CHECK((r.torque_j_Nm - l_j * n.cross(tangential)).norm() <= 1e-12 * r.torque_j_Nm.norm());
    // Total torque about the origin: x_i x F + x_j x (-F) + T_i + T_j.
    const Vec3 x_j = (r_i + r_j - overlap) * n;
    const Vec3 total = -x_j.cross(r.force_i_N) + r.torque_i_Nm + r.torque_j_Nm;
    const double scale = r_j * r.force_i_N.norm();
    if (lever == contact::LeverArm::contact_point) {
      CHECK(total.norm() <= 1e-14 * scale);
    } else {  // the paper's r: an unbalanced torque delta n x f_s
      CHECK((total - overlap * n.cross(tangential)).norm() <= 1e-14 * scale);
    }
  }
}

TEST_CASE("tangential history: rotated into the new tangent plane keeping its length") {
  auto p = table1();
  p.friction_coefficient = 100.0;
  const LinearSpringDashpot law{p};
  FlagBuffer flags;
  const double overlap = 2e-8;
  ContactHistory h;
  h.touching = true;
  h.pressed = true;
  h.overlap_m = overlap;
  const Vec3 u_old(0, 3e-9, 4e-9);  // in the plane normal to x
  h.tangential_displacement_m = u_old;
  // The pair has turned: n now at 0.3 rad from x in the x-y plane; no relative motion.
  const Vec3 n(std::cos(0.3), std::sin(0.3), 0.0);
  Pair pair(radius, radius, 2 * radius - overlap, n);
  (void)law.pair_force(pair.k, h, context(1e-8, flags));
  CHECK(std::abs(h.tangential_displacement_m.dot(n)) <= 1e-15 * 5e-9);
  CHECK(h.tangential_displacement_m.norm() == relative(5e-9, 1e-12));
  // Along the projection of the old displacement onto the new plane.
  const Vec3 projected = u_old - u_old.dot(n) * n;
  CHECK((h.tangential_displacement_m - 5e-9 * projected.normalized()).norm() <= 1e-12 * 5e-9);
}

TEST_CASE("the history is forgotten when the spheres separate, after booking the last half step") {
  const LinearSpringDashpot law{table1()};
  FlagBuffer flags;
  ContactHistory h;
  h.touching = true;
  h.pressed = true;
  h.overlap_m = 1e-9;
  h.tangential_displacement_m = Vec3(0, 1e-9, 0);
  h.non_spring_force_N = Vec3(0, -1e-9, 0);
  Pair pair(radius, radius, 2 * radius + 1e-9, Vec3::UnitX(), Vec3(-0.1, 0.0, 0));
  const PairResult r = law.pair_force(pair.k, h, context(1e-8, flags));
  CHECK(!h.touching);
  CHECK(h.tangential_displacement_m.norm() == 0.0);
  CHECK(h.non_spring_force_N.norm() == 0.0);
  CHECK(r.stored_energy_J == 0.0);
  // The spring energy it held, 1/2 k u^2, is part of this step's dissipation.
  CHECK(r.dissipated_energy_J >= 0.5 * k_table1 * 1e-18 * (1 - 1e-12));
  // A pair that never touched costs nothing and stays untouched.
  ContactHistory fresh;
  const PairResult none = law.pair_force(pair.k, fresh, context(1e-8, flags));
  CHECK(none.force_i_N.norm() == 0.0);
  CHECK(!fresh.touching);
}

TEST_CASE("an overlap reaching the smaller radius raises an error flag naming the pair") {
  const LinearSpringDashpot law{table1()};
  FlagBuffer flags;
  Pair pair(radius, 3 * radius, 2.9 * radius, Vec3::UnitY());  // overlap = 1.1 radius
  pair.k.id_i = 7;
  pair.k.id_j = 9;
  ContactHistory h;
  (void)law.pair_force(pair.k, h, context(0.0, flags));
  REQUIRE(flags.size() == 1);
  CHECK(flags.has_error());
  CHECK(flags[0].id_i == 7);
  CHECK(flags[0].id_j == 9);
  CHECK(flags[0].value == relative(1.1 * radius, 1e-12));
}

TEST_CASE("the history round-trips through a checkpoint archive bit for bit") {
  std::vector<ContactHistory> states(3);
  states[1].tangential_displacement_m = Vec3(1e-9, -2e-9, 3e-9);
  states[1].touching = true;
  states[2].overlap_m = 4e-8;
  states[2].time_step_s = 1e-7;
  OutArchive out;
  out.write(states);
  InArchive in(out.bytes());
  std::vector<ContactHistory> back;
  in.read(back);
  REQUIRE(back.size() == 3);
  CHECK(back[1].tangential_displacement_m == states[1].tangential_displacement_m);
  CHECK(back[1].touching);
  CHECK(back[2].overlap_m == 4e-8);
  CHECK(back[2].time_step_s == 1e-7);
  CHECK(in.at_end());
}

TEST_CASE("stability limit: normal and tangential-rotational modes of the lightest pair") {
  // Independent: omega = sqrt(k / m), zeta = c / (2 sqrt(k m)); plain: omega dt < 2(sqrt(1 + zeta^2)
  // - zeta); resolved (extrapolated dashpot velocity): zeta -> 2 zeta.
  auto limit = [](double k, double c, double m, double zeta_factor) {
    const double omega = std::sqrt(k / m);
    const double zeta = zeta_factor * c / (2.0 * std::sqrt(k * m));
    return 2.0 * (std::sqrt(1.0 + zeta * zeta) - zeta) / omega;
  };
  Particles p;
  for (const double r : {radius, 2 * radius, 0.8 * radius, 3 * radius}) {
    p.add({.position_m = Vec3(10 * r, 0, 0), .radius_m = r, .density_kg_m3 = density});
  }
  const double m1 = p.mass()[2], m2 = p.mass()[0];  // the two lightest
  const double normal_mass = m1 * m2 / (m1 + m2);
  const double tangential_mass = 1.0 / (3.5 / m1 + 3.5 / m2);  // 1/m + R^2/(2/5 m R^2)
  for (const auto timing : {contact::ContactTiming::resolved, contact::ContactTiming::plain}) {
    auto params = table1();
    params.timing = timing;
    const double factor = timing == contact::ContactTiming::resolved ? 2.0 : 1.0;
    const double expected = std::min(limit(k_table1, c_table1, normal_mass, factor),
                                     limit(k_table1, c_table1, tangential_mass, factor));
    CHECK(LinearSpringDashpot{params}.max_time_step(p) == relative(expected, 1e-12));
  }
  // Undamped: 2/omega exactly.
  auto undamped = table1();
  undamped.normal_damping_N_s_m = undamped.tangential_damping_N_s_m = 0.0;
  undamped.tangential_stiffness_N_m = 0.0;
  CHECK(LinearSpringDashpot{undamped}.max_time_step(p) ==
        relative(2.0 / std::sqrt(k_table1 / normal_mass), 1e-12));
  Particles single;
  single.add({.radius_m = radius, .density_kg_m3 = density});
  CHECK(std::isinf(LinearSpringDashpot{table1()}.max_time_step(single)));
}
