// Single impacts through the Simulation against the closed forms of PHYSICS.md: normal impacts
// (restitution and contact duration, with and without the no-tension rule, their convergence
// order) and oblique sphere-wall impacts across the sliding/sticking transition (rigid-body
// impulse theory in gross sliding, the tangential oscillator in sticking).
#include <doctest/doctest.h>
#include "approx.hpp"

#include "test_contact_support.hpp"

#include <algorithm>
#include <cmath>
#include <string>

using namespace contact_test;
using mrfluid::test::relative;

namespace {

enum class Scene { equal_spheres, sphere_wall, unequal_spheres };

const char* name(Scene s) {
  return s == Scene::equal_spheres
             ? "two equal spheres"
             : (s == Scene::sphere_wall ? "sphere on a wall" : "spheres R and 5R");
}

double reduced_mass(Scene s) {
  const double m = sphere_mass(radius);
  if (s == Scene::equal_spheres) return m / 2;
  if (s == Scene::sphere_wall) return m;
  const double big = sphere_mass(5 * radius);
  return m * big / (m + big);
}

ImpactResult impact(Scene s, const contact::SpringDashpotParameters& law, double dt, double phase) {
  constexpr double v0 = 0.1;  // m/s
  if (s == Scene::sphere_wall) return wall_normal_impact(law, radius, v0, dt, phase);
  return pair_impact(law, radius, s == Scene::equal_spheres ? radius : 5 * radius, v0, dt, phase);
}

/// The largest relative errors of restitution and duration over onset phases spread across a
/// step (a contact may start anywhere within a step).
struct Errors {
  double restitution = 0.0;
  double duration = 0.0;
};
Errors worst_errors(Scene s, bool allow_tension, double dt) {
  const ClosedForm exact = closed_form(k_table1, c_table1, reduced_mass(s), allow_tension);
  Errors worst;
  constexpr int phases = 8;
  for (int k = 0; k < phases; ++k) {
    const ImpactResult r = impact(s, table1(allow_tension), dt, (k + 0.5) / phases);
    worst.restitution =
        std::max(worst.restitution, std::abs(r.restitution / exact.restitution - 1));
    worst.duration = std::max(worst.duration, std::abs(r.duration_s / exact.duration_s - 1));
  }
  return worst;
}

}  // namespace

TEST_CASE("normal impacts with Table 1: restitution and duration against the closed forms") {
  for (const Scene scene : {Scene::equal_spheres, Scene::sphere_wall, Scene::unequal_spheres}) {
    for (const bool allow_tension : {false, true}) {
      const ClosedForm exact = closed_form(k_table1, c_table1, reduced_mass(scene), allow_tension);
      const std::string label =
          std::string(name(scene)) +
          (allow_tension ? ", tension allowed" : ", no tension (Schwager-Poschel)");
      CAPTURE(label);
      // dt study from t_c/25 to t_c/200, halving: errors and their convergence order.
      double previous_e = 0.0, previous_t = 0.0;
      std::string table;
      for (const double steps_per_contact : {25.0, 50.0, 100.0, 200.0}) {
        const double dt = exact.duration_s / steps_per_contact;
        const Errors err = worst_errors(scene, allow_tension, dt);
        table += "  dt = t_c/" + std::to_string(static_cast<int>(steps_per_contact)) +
                 ": |e error| " + std::to_string(err.restitution) + ", |t_c error| " +
                 std::to_string(err.duration);
        if (steps_per_contact >= 100.0) {
          CHECK(err.restitution < 0.01);
          CHECK(err.duration < 0.01);
        }
        if (previous_e > 0.0) {
          const double order_e = std::log2(previous_e / err.restitution);
          const double order_t = std::log2(previous_t / err.duration);
          table += " (orders " + std::to_string(order_e) + ", " + std::to_string(order_t) + ")";
          CHECK(order_e >= 1.0);
          CHECK(order_t >= 1.0);
        }
        table += "\n";
        previous_e = err.restitution;
        previous_t = err.duration;
      }
      // The paper's time step.
      const Errors paper = worst_errors(scene, allow_tension, 1e-7);
      CHECK(paper.restitution < 0.03);
      CHECK(paper.duration < 0.03);
      MESSAGE(label << ": e = " << exact.restitution << ", t_c = " << exact.duration_s
                    << " s; at dt = 1e-7 s (t_c/" << exact.duration_s / 1e-7 << "): |e error| "
                    << paper.restitution << ", |t_c error| " << paper.duration << "\n"
                    << table);
    }
  }
}

namespace {

/// Contact-point velocity along x of a sphere on the lower wall, lever l: v_x - l omega_y.
double contact_point_velocity(const WallSample& s, double lever) { return s.v[0] - lever * s.w[1]; }

double wall_contact_start(const std::vector<WallSample>& samples, double r) {
  for (std::size_t n = 1; n < samples.size(); ++n) {
    const double d0 = r - samples[n - 1].x[2], d1 = r - samples[n].x[2];
    if (d0 <= 0.0 && d1 > 0.0) return zero_crossing(samples[n - 1].t, d0, samples[n].t, d1);
  }
  return NAN;
}

}  // namespace

TEST_CASE("oblique sphere-wall impacts: gross sliding follows the rigid-body impulse solution") {
  // Walton 1993 / Maw, Barber & Fawcett 1976 (PHYSICS.md): sliding throughout when
  // v_t / v_n > (7/2) mu (1 + e_n); then v_t' = v_t - mu (1 + e_n) v_n, R omega' = (5/2) mu (1 + e_n) v_n.
  const double m = sphere_mass(radius);
  const double e_n = closed_form(k_table1, c_table1, m, false).restitution;
  const double v_n = 0.1;
  const double threshold = 3.5 * mu_table1 * (1 + e_n);
  const double impulse_speed = mu_table1 * (1 + e_n) * v_n;  // tangential impulse / m
  const double dt = closed_form(k_table1, c_table1, m, false).duration_s / 100;
  std::string table;
  double worst_sliding[2] = {0.0, 0.0};  // relative deviations from rigid-body theory, per lever
  for (const auto lever : {contact::LeverArm::radius, contact::LeverArm::contact_point}) {
    auto law = table1();
    law.lever_arm = lever;
    for (const double ratio : {0.25, 0.5, 1.0, 2.0, 2.5, 3.5, 5.0, 10.0}) {
      CAPTURE(ratio);
      const auto samples =
          wall_impact(law, radius, Vec3(ratio * v_n, 0, -v_n), Vec3::Zero(), dt, 0.3);
      const WallSample& end = samples.back();
      double max_overlap = 0.0;
      for (const auto& s : samples) max_overlap = std::max(max_overlap, radius - s.x[2]);
      // Coulomb bounds every impact: the tangential impulse is at most mu times the normal one.
      const double normal_impulse_speed = end.v[2] + v_n;  // (1 + e) v_n, measured
      CHECK(ratio * v_n - end.v[0] <= mu_table1 * normal_impulse_speed * (1 + 1e-9));
      // The spin is the tangential impulse's moment: I omega = l J_t (l = R, or R - delta/2).
      const double spin_from_impulse = 2.5 * (ratio * v_n - end.v[0]);  // R omega, lever R
      if (lever == contact::LeverArm::radius) {
        CHECK(radius * end.w[1] == relative(spin_from_impulse, 1e-9));
      } else {
        CHECK(radius * end.w[1] <= spin_from_impulse * (1 + 1e-9));
        CHECK(radius * end.w[1] >= spin_from_impulse * (1 - max_overlap / radius));
      }
      table += "  lever " + std::string(lever == contact::LeverArm::radius ? "R" : "R - delta/2") +
               ", v_t/v_n = " + std::to_string(ratio) +
               ": v_t'/v_t = " + std::to_string(end.v[0] / (ratio * v_n)) +
               ", R omega'/v_t = " + std::to_string(radius * end.w[1] / (ratio * v_n)) + "\n";
      if (ratio > threshold) {  // gross sliding
        const double tolerance =
            (lever == contact::LeverArm::radius ? 1e-3 : max_overlap / radius) * impulse_speed;
        const double v_error = std::abs(end.v[0] - (ratio * v_n - impulse_speed)) / impulse_speed;
        const double w_error =
            std::abs(radius * end.w[1] - 2.5 * impulse_speed) / (2.5 * impulse_speed);
        CHECK(v_error <= 1e-3);
        CHECK(w_error <= tolerance / impulse_speed);
        double& worst = worst_sliding[lever == contact::LeverArm::radius ? 0 : 1];
        worst = std::max({worst, v_error, w_error});
      }
    }
  }
  MESSAGE("oblique impacts, Table 1, e_n = "
          << e_n << ", gross sliding above v_t/v_n = " << threshold << " (rigid body: v_t' = v_t - "
          << impulse_speed << " m/s); worst relative deviation in gross sliding: "
          << worst_sliding[0] << " (lever R), " << worst_sliding[1] << " (lever R - delta/2)\n"
          << table);
}

TEST_CASE("oblique impact in sticking: the tangential spring reverses the contact-point velocity") {
  const double m = sphere_mass(radius);
  const double v_n = 0.1;
  SUBCASE(
      "k_s/k_n = c_s/c_n = 2/7: the tangential oscillator copies the normal one, v_ct' = -e_n "
      "v_ct") {
    // m_t = 2m/7 for a solid sphere on a wall, so k_s/m_t = k_n/m and c_s/m_t = c_n/m: the
    // tangential displacement is (v_ct/v_n) delta(t), the ratio f_s/F_n stays (2/7) v_ct/v_n
    // < mu (no slip), and both end together.
    auto law = table1();
    law.tangential_stiffness_N_m = 2.0 / 7.0 * k_table1;
    law.tangential_damping_N_s_m = 2.0 / 7.0 * c_table1;
    law.lever_arm = contact::LeverArm::radius;
    const ClosedForm normal = closed_form(k_table1, c_table1, m, false);
    for (const double ratio : {0.5, 1.0, 1.5}) {
      CAPTURE(ratio);
      const auto samples = wall_impact(law, radius, Vec3(ratio * v_n, 0, -v_n), Vec3::Zero(),
                                       normal.duration_s / 200, 0.3);
      const double after = contact_point_velocity(samples.back(), radius);
      CHECK(after / (ratio * v_n) == doctest::Approx(-normal.restitution).epsilon(2e-3));
    }
  }
  SUBCASE("Table 1 (k_s = k_n): the contact point follows the damped tangential oscillator") {
    // No slip while |f_s| < mu F_n, which holds at the start for v_ct/v_n < mu; the contact
    // point then oscillates at omega_t = sqrt(k_s/m_t), m_t = 2m/7, and is reversed after half a
    // period, before the contact ends.
    const double m_t = 2.0 * m / 7.0;
    const double omega = std::sqrt(k_table1 / m_t);
    const double zeta = c_table1 / (2.0 * std::sqrt(k_table1 * m_t));
    const double omega_d = omega * std::sqrt(1 - zeta * zeta);
    const double ratio = 0.2;
    const double v_ct = ratio * v_n;
    for (const auto lever : {contact::LeverArm::radius, contact::LeverArm::contact_point}) {
      auto law = table1();
      law.lever_arm = lever;
      const double dt = constants::pi / omega_d / 100;
      const auto samples = wall_impact(law, radius, Vec3(v_ct, 0, -v_n), Vec3::Zero(), dt, 0.3);
      const double t0 = wall_contact_start(samples, radius);
      double worst = 0.0, lowest = v_ct;
      for (const auto& s : samples) {
        const double tau = s.t - t0;
        if (tau <= 0.0 || tau > constants::pi / omega_d) continue;
        const double lever_m =
            lever == contact::LeverArm::radius ? radius : radius - 0.5 * (radius - s.x[2]);
        const double expected =
            v_ct * std::exp(-zeta * omega * tau) *
            (std::cos(omega_d * tau) - zeta * omega / omega_d * std::sin(omega_d * tau));
        worst = std::max(worst, std::abs(contact_point_velocity(s, lever_m) - expected));
        lowest = std::min(lowest, contact_point_velocity(s, lever_m));
      }
      const double reversed = -v_ct * std::exp(-zeta * omega * constants::pi / omega_d);
      CAPTURE(worst / v_ct);
      CHECK(worst <= (lever == contact::LeverArm::radius ? 0.01 : 0.02) * v_ct);
      CHECK(lowest <= 0.98 * reversed);  // reversed (reversed < 0)
      const std::string lever_name = lever == contact::LeverArm::radius ? "R" : "R - delta/2";
      MESSAGE("sticking, Table 1, lever "
              << lever_name
              << ": contact-point velocity vs the damped oscillator over half a period: max "
                 "deviation "
              << worst / v_ct << " v_ct; lowest " << lowest / v_ct << " v_ct (oscillator "
              << reversed / v_ct << ")");
    }
  }
}
