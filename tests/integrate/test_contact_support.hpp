#pragma once
// Shared by tests/integrate/test_contact_*.cpp: the paper's Table 1 material and contact law, the
// closed forms of PHYSICS.md for the linear spring-dashpot, and single-impact scenes run through
// the Simulation with the contact quantities measured from the snapshots (not from the law).
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <vector>

namespace contact_test {

using namespace mrfluid;

constexpr double k_table1 = 3.0;   // N/m (Table 1, k_s = k_n)
constexpr double c_table1 = 1e-6;  // N s/m (c_s = c_n)
constexpr double mu_table1 = 0.5;
constexpr double radius = 5e-6;     // m (10 um diameter)
constexpr double density = 7870.0;  // kg/m^3 (carbonyl iron)

inline contact::SpringDashpotParameters table1(bool allow_tension = false) {
  return {.normal_stiffness_N_m = k_table1,
          .normal_damping_N_s_m = c_table1,
          .tangential_stiffness_N_m = k_table1,
          .tangential_damping_N_s_m = c_table1,
          .friction_coefficient = mu_table1,
          .allow_tension = allow_tension};
}

inline double sphere_mass(double r) { return density * 4.0 / 3.0 * constants::pi * r * r * r; }

/// Restitution and contact duration of the linear spring-dashpot with reduced mass m (PHYSICS.md).
struct ClosedForm {
  double restitution;
  double duration_s;
};
inline ClosedForm closed_form(double k, double c, double m, bool allow_tension) {
  const double omega0 = std::sqrt(k / m);
  const double zeta = c / (2.0 * std::sqrt(k * m));
  const double omega_d = omega0 * std::sqrt(1.0 - zeta * zeta);
  if (allow_tension) {  // the contact ends at delta = 0
    return {std::exp(-constants::pi * zeta / std::sqrt(1.0 - zeta * zeta)),
            constants::pi / omega_d};
  }
  // Schwager & Poschel 2007: the contact ends at F_n = 0; e = -delta'(t_c) / v0 from
  // delta(t) = (v0 / omega_d) exp(-zeta omega0 t) sin(omega_d t).
  const double t_c = (constants::pi - std::atan(2.0 * zeta * std::sqrt(1.0 - zeta * zeta) /
                                                (1.0 - 2.0 * zeta * zeta))) /
                     omega_d;
  const double rate = std::exp(-zeta * omega0 * t_c) *
                      (std::cos(omega_d * t_c) - zeta * omega0 / omega_d * std::sin(omega_d * t_c));
  return {-rate, t_c};
}

/// Linear interpolation of the zero of f between (t0, f0) and (t1, f1).
inline double zero_crossing(double t0, double f0, double t1, double f1) {
  return t0 + (t1 - t0) * f0 / (f0 - f1);
}

/// Measures a normal impact from the overlap delta(t) and its rate (full-step states): contact
/// from the upward zero of delta to the zero of delta (tension allowed) or of the law's normal
/// force k delta + c delta' (no tension); restitution from the final separating speed.
struct ImpactMeter {
  double k, c;
  bool allow_tension;
  double t_prev = 0.0, delta_prev = 0.0, force_prev = 0.0;
  bool started = false, ended = false, first = true;
  double t_start = NAN, t_end = NAN, max_overlap = 0.0;
  void sample(double t, double delta, double delta_rate) {
    const double force = k * delta + c * delta_rate;
    if (!first) {
      if (!started && delta > 0.0 && delta_prev <= 0.0) {
        started = true;
        t_start = zero_crossing(t_prev, delta_prev, t, delta);
      } else if (started && !ended) {
        if (allow_tension && delta <= 0.0 && delta_prev > 0.0) {
          ended = true;
          t_end = zero_crossing(t_prev, delta_prev, t, delta);
        } else if (!allow_tension && force <= 0.0 && force_prev > 0.0) {
          ended = true;
          t_end = zero_crossing(t_prev, force_prev, t, force);
        }
      }
    }
    if (delta > max_overlap) max_overlap = delta;
    first = false;
    t_prev = t;
    delta_prev = delta;
    force_prev = force;
  }
};

struct ImpactResult {
  double restitution = NAN;
  double duration_s = NAN;
  double max_overlap_m = 0.0;
};

/// Head-on impact of spheres of radii r_i, r_j at relative speed v0 [m/s] (zero total momentum),
/// starting (N0 + phase) steps before touching so that the onset falls at `phase` of a step.
inline ImpactResult pair_impact(const contact::SpringDashpotParameters& law, double r_i, double r_j,
                                double v0, double dt, double phase) {
  const double m_i = sphere_mass(r_i), m_j = sphere_mass(r_j);
  const double gap = v0 * (5.0 + phase) * dt;
  Particles p;
  p.add({.position_m = Vec3(-r_i - 0.5 * gap, 0, 0),
         .velocity_m_s = Vec3(v0 * m_j / (m_i + m_j), 0, 0),
         .radius_m = r_i,
         .density_kg_m3 = density});
  p.add({.position_m = Vec3(r_j + 0.5 * gap, 0, 0),
         .velocity_m_s = Vec3(-v0 * m_i / (m_i + m_j), 0, 0),
         .radius_m = r_j,
         .density_kg_m3 = density});
  const Domain box{Vec3::Constant(-1e-3), Vec3::Constant(1e-3), {false, false, false}};
  Simulation<VelocityVerlet, neighbour::AllPairs, Forces<contact::LinearSpringDashpot>> sim{
      std::move(p), box, Forces{contact::LinearSpringDashpot{law}},
      SimulationOptions{.time_step_s = dt}};
  ImpactMeter meter{law.normal_stiffness_N_m, law.normal_damping_N_s_m, law.allow_tension};
  auto observe = [&] {
    const auto x = sim.particles().position();
    const auto v = sim.particles().velocity();
    meter.sample(sim.time_s(), r_i + r_j - (x[1] - x[0]).norm(), (v[0] - v[1])[0]);
  };
  observe();
  for (int step = 0; step < 1000000 && !(meter.ended && meter.delta_prev < -gap); ++step) {
    sim.step();
    observe();
  }
  const auto v = sim.particles().velocity();
  return {-(v[0] - v[1])[0] / v0, meter.t_end - meter.t_start, meter.max_overlap};
}

/// A sphere hitting the lower wall: the whole trajectory, for normal and oblique impacts.
struct WallSample {
  double t;
  Vec3 x, v, w;
};
inline std::vector<WallSample> wall_impact(const contact::SpringDashpotParameters& law, double r,
                                           const Vec3& v_start, const Vec3& w_start, double dt,
                                           double phase, const Vec3& wall_velocity = Vec3::Zero()) {
  const double v_n = -v_start[2];
  const double gap = v_n * (5.0 + phase) * dt;
  Particles p;
  p.add({.position_m = Vec3(5e-5, 5e-5, r + gap),
         .velocity_m_s = v_start,
         .angular_velocity_rad_s = w_start,
         .radius_m = r,
         .density_kg_m3 = density});
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-3), {true, true, false}};
  Simulation<VelocityVerlet, neighbour::AllPairs, Forces<contact::PlaneWalls>> sim{
      std::move(p), box, Forces{contact::PlaneWalls{law, box, wall_velocity}},
      SimulationOptions{.time_step_s = dt}};
  std::vector<WallSample> samples;
  auto observe = [&] {
    const Particles& q = sim.particles();
    samples.push_back({sim.time_s(), q.position()[0], q.velocity()[0], q.angular_velocity()[0]});
  };
  observe();
  for (int step = 0; step < 1000000; ++step) {
    sim.step();
    observe();
    if (samples.back().v[2] > 0.0 && samples.back().x[2] > r + gap) break;
  }
  return samples;
}

/// A normal wall impact measured like pair_impact.
inline ImpactResult wall_normal_impact(const contact::SpringDashpotParameters& law, double r,
                                       double v0, double dt, double phase) {
  const auto samples = wall_impact(law, r, Vec3(0, 0, -v0), Vec3::Zero(), dt, phase);
  ImpactMeter meter{law.normal_stiffness_N_m, law.normal_damping_N_s_m, law.allow_tension};
  for (const auto& s : samples) meter.sample(s.t, r - s.x[2], -s.v[2]);
  return {samples.back().v[2] / v0, meter.t_end - meter.t_start, meter.max_overlap};
}

}  // namespace contact_test
