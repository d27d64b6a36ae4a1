// Background flows and rotational drag: Couette tracer and spin against u(z) and half the
// vorticity, the Couette start-up against an independent Crank-Nicolson solution, a user flow,
// and an isolated 1 um particle whose translational and rotational relaxation times are far
// below dt (stiff drag), against the exponentials.
#include <doctest/doctest.h>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/rotational_drag.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>

#include "fluid_test_support.hpp"

#include <cmath>
#include <vector>

using namespace mrfluid;
using namespace fluid_test;

namespace {

const fluid::FluidProperties oil{oil_density_kg_m3, oil_viscosity_Pa_s};
constexpr double gap_m = 1e-4;            // the paper's cell height
constexpr double wall_speed_m_s = 0.1;    // §3.3
const Domain slab{Vec3::Zero(), Vec3::Constant(gap_m), {true, true, false}};
const fluid::CouetteFlow couette{{.wall_speed_m_s = wall_speed_m_s, .z_lower_m = 0.0, .z_upper_m = gap_m}};

/// Crank-Nicolson for u_t = nu u_zz on [0, h], u(0) = 0, u(h) = U, u(z, 0) = 0, started with
/// four backward-Euler steps (Rannacher) against the wall discontinuity. Returns u at the nodes.
std::vector<double> diffusion_reference(double nu, double h, double u_wall, double t_end, int cells, int steps) {
  const double dz = h / cells, dt = t_end / steps;
  std::vector<double> u(static_cast<std::size_t>(cells) + 1, 0.0);
  u.back() = u_wall;
  const int n = cells - 1;  // interior unknowns
  std::vector<double> a(n), b(n), c(n), d(n);
  for (int step = 0; step < steps; ++step) {
    const double theta = step < 4 ? 1.0 : 0.5;
    const double hdt = step < 4 ? 0.25 * dt : dt;  // four quarter steps of backward Euler first
    const int repeat = step < 4 ? 4 : 1;
    for (int r = 0; r < repeat; ++r) {
      const double lambda = nu * hdt / (dz * dz);
      for (int k = 0; k < n; ++k) {
        const std::size_t m = static_cast<std::size_t>(k) + 1;
        a[k] = -theta * lambda;
        b[k] = 1.0 + 2.0 * theta * lambda;
        c[k] = -theta * lambda;
        d[k] = u[m] + (1.0 - theta) * lambda * (u[m - 1] - 2.0 * u[m] + u[m + 1]);
      }
      d[n - 1] += theta * lambda * u_wall;  // boundary values are fixed; u(0) = 0 adds nothing
      for (int k = 1; k < n; ++k) {  // Thomas algorithm
        const double w = a[k] / b[k - 1];
        b[k] -= w * c[k - 1];
        d[k] -= w * d[k - 1];
      }
      u[static_cast<std::size_t>(n)] = d[n - 1] / b[n - 1];
      for (int k = n - 2; k >= 0; --k) {
        u[static_cast<std::size_t>(k) + 1] = (d[k] - c[k] * u[static_cast<std::size_t>(k) + 2]) / b[k];
      }
    }
  }
  return u;
}

}  // namespace

TEST_CASE("a tracer released at rest in Couette flow reaches u(z) = U z / h to 1e-6, along the exponential") {
  Particles p;
  const std::vector<double> heights{0.2 * gap_m, 0.5 * gap_m, 0.85 * gap_m};
  const std::vector<double> radii{2e-6, 5e-6, 1e-6};
  for (std::size_t k = 0; k < heights.size(); ++k) {
    p.add({.position_m = Vec3(3e-5 * static_cast<double>(k), 5e-5, heights[k]), .radius_m = radii[k],
           .density_kg_m3 = iron_density_kg_m3});
  }
  using Physics = Forces<fluid::StokesDrag<fluid::CouetteFlow>, fluid::AddedMass<fluid::CouetteFlow>>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, slab, Physics{fluid::StokesDrag<fluid::CouetteFlow>{oil, couette}, fluid::AddedMass<fluid::CouetteFlow>{oil, couette}},
      {.time_step_s = 1e-7}};
  double worst_transient = 0.0;
  for (int n = 0; n < 4000; ++n) {
    sim.step();
    for (std::size_t k = 0; k < heights.size(); ++k) {
      const double a = radii[k];
      const double tau = (iron_density_kg_m3 + 0.5 * oil_density_kg_m3) * sphere_volume(a) / (6 * pi * oil_viscosity_Pa_s * a);
      const double u = wall_speed_m_s * heights[k] / gap_m;
      const double expected = u * (1.0 - std::exp(-sim.time_s() / tau));
      worst_transient = std::max(worst_transient, relative_error(sim.particles().velocity()[k][0], expected));
    }
  }
  CHECK(worst_transient < 1e-6);
  for (std::size_t k = 0; k < heights.size(); ++k) {
    const Vec3 u(wall_speed_m_s * heights[k] / gap_m, 0, 0);
    CHECK((sim.particles().velocity()[k] - u).norm() / u.norm() < 1e-6);
    CHECK(sim.particles().position()[k][2] == heights[k]);  // no lift in this model
  }
}

TEST_CASE("in shear a sphere spins up to half the vorticity, (0, U / 2h, 0), to 1e-6; in still fluid its spin decays with tau_rot") {
  const double a = table1_radius_m;
  const double inertia = 0.4 * iron_density_kg_m3 * sphere_volume(a) * a * a;
  const double tau_rot = inertia / (8 * pi * oil_viscosity_Pa_s * a * a * a);
  {
    Sim<fluid::RotationalDrag<fluid::CouetteFlow>> sim{one_sphere(a, iron_density_kg_m3, Vec3(5e-5, 5e-5, 4e-5)), slab,
                                                       Forces{fluid::RotationalDrag<fluid::CouetteFlow>{oil, couette}},
                                                       {.time_step_s = 1e-7}};
    sim.run(static_cast<std::uint64_t>(std::ceil(30 * tau_rot / 1e-7)));
    const Vec3 half_vorticity(0, wall_speed_m_s / (2 * gap_m), 0);
    CHECK((sim.particles().angular_velocity()[0] - half_vorticity).norm() / half_vorticity.norm() < 1e-6);
  }
  {
    const Vec3 spin(3e4, -1e4, 2e4);
    Sim<fluid::RotationalDrag<>> sim{one_sphere(a, iron_density_kg_m3, Vec3::Zero(), Vec3::Zero(), spin), open_box,
                                     Forces{fluid::RotationalDrag<>{oil}}, {.time_step_s = 0.1 * tau_rot}};
    double worst = 0.0;
    for (int n = 0; n < 200; ++n) {
      sim.step();
      const Vec3 expected = spin * std::exp(-sim.time_s() / tau_rot);
      worst = std::max(worst, (sim.particles().angular_velocity()[0] - expected).norm() / expected.norm());
    }
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("isolated 1 um iron sphere at dt = 1e-7 s (dt / tau_rot = 7.6), and at dt / tau_rot = 8 and 70: exponential relaxation to 1e-6") {
  const double a = 0.5e-6;  // 1 um diameter
  const double mass = iron_density_kg_m3 * sphere_volume(a);
  const double m_f = oil_density_kg_m3 * sphere_volume(a);
  const double gamma = 6 * pi * oil_viscosity_Pa_s * a;
  const double tau_p = mass / gamma;
  const double tau = (mass + 0.5 * m_f) / gamma;
  const double inertia = 0.4 * mass * a * a;
  const double tau_rot = inertia / (8 * pi * oil_viscosity_Pa_s * a * a * a);
  CHECK(tau_p == rel(4.4e-8).epsilon(0.01));   // the numbers
  CHECK(tau_rot == rel(1.3e-8).epsilon(0.01));
  CHECK(tau_rot / tau_p == rel(0.3).epsilon(1e-12));
  const Vec3 force(1e-12, 2e-12, 0), torque(0, 0, 3e-20);
  const Vec3 v_inf = force / gamma;
  const Vec3 w_inf = torque / (8 * pi * oil_viscosity_Pa_s * a * a * a);
  for (const double dt : {1e-7, 8.0 * tau_rot, 70.0 * tau_rot}) {
    using Physics = Forces<ConstantForce, fluid::StokesDrag<>, fluid::AddedMass<>, fluid::RotationalDrag<>>;
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
        one_sphere(a, iron_density_kg_m3), open_box,
        Physics{ConstantForce{force, torque}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil}, fluid::RotationalDrag<>{oil}},
        {.time_step_s = dt}};
    double worst_v = 0.0, worst_w = 0.0;
    for (int n = 0; n < 50; ++n) {
      sim.step();
      const double t = sim.time_s();
      const Vec3 v = v_inf * (-std::expm1(-t / tau));
      const Vec3 w = w_inf * (-std::expm1(-t / tau_rot));
      worst_v = std::max(worst_v, (sim.particles().velocity()[0] - v).norm() / v.norm());
      worst_w = std::max(worst_w, (sim.particles().angular_velocity()[0] - w).norm() / w.norm());
    }
    INFO("dt / tau_rot = " << dt / tau_rot);
    CHECK(worst_v < 1e-6);
    CHECK(worst_w < 1e-6);
  }
}

TEST_CASE("Couette start-up from rest against an independent Crank-Nicolson solution, to 2e-5 U") {
  const double nu = oil_viscosity_Pa_s / oil_density_kg_m3;
  const fluid::CouetteFlow startup{{.wall_speed_m_s = wall_speed_m_s, .z_lower_m = 0.0, .z_upper_m = gap_m,
                                    .develops_from_rest = true, .kinematic_viscosity_m2_s = nu, .start_time_s = 0.0}};
  CHECK(startup.development_time_s() == rel(gap_m * gap_m / nu).epsilon(1e-15));
  CHECK(startup.development_time_s() == rel(0.83e-3).epsilon(0.005));  // the 0.83 ms
  const int cells = 400;
  for (const double s : {0.01, 0.04, 0.06, 0.3, 1.0}) {  // on both sides of the series switch at 0.05
    const double t = s * gap_m * gap_m / nu;
    const auto reference = diffusion_reference(nu, gap_m, wall_speed_m_s, t, cells, 2000);
    double worst = 0.0;
    for (int k = 0; k <= cells; k += 8) {
      const double z = gap_m * k / cells;
      worst = std::max(worst, std::abs(startup.velocity(Vec3(0, 0, z), t)[0] - reference[static_cast<std::size_t>(k)]));
    }
    INFO("nu t / h^2 = " << s);
    CHECK(worst / wall_speed_m_s < 2e-5);
  }
  // After h^2 / nu the slowest mode is left: deviation (2/pi) e^(-pi^2) U = 3.3e-5 U at mid-height.
  const double t_dev = startup.development_time_s();
  const double deviation = std::abs(startup.velocity(Vec3(0, 0, 0.5 * gap_m), t_dev)[0] - 0.5 * wall_speed_m_s);
  CHECK(deviation / wall_speed_m_s == rel(2.0 / pi * std::exp(-pi * pi)).epsilon(1e-6));
  CHECK(startup.velocity(Vec3(0, 0, 0.5 * gap_m), -1e-9)[0] == 0.0);
}

TEST_CASE("Couette start-up: gradient and du/dt agree with finite differences; du/dt = nu d2u/dz2; the series agree at the switch") {
  const double nu = oil_viscosity_Pa_s / oil_density_kg_m3;
  const fluid::CouetteFlow startup{{.wall_speed_m_s = wall_speed_m_s, .z_lower_m = 1e-5, .z_upper_m = 1e-5 + gap_m,
                                    .develops_from_rest = true, .kinematic_viscosity_m2_s = nu, .start_time_s = 2e-5}};
  const double t_h = gap_m * gap_m / nu;
  for (const double s : {0.005, 0.03, 0.2, 0.8}) {
    const double t = 2e-5 + s * t_h;
    for (const double eta : {0.1, 0.5, 0.9}) {
      const Vec3 x(0, 0, 1e-5 + eta * gap_m);
      const double dz = 1e-4 * gap_m, dt = 1e-4 * s * t_h;
      auto u = [&](double dz_, double dt_) { return startup.velocity(Vec3(x + Vec3(0, 0, dz_)), t + dt_)[0]; };
      const double grad_fd = (u(dz, 0) - u(-dz, 0)) / (2 * dz);
      const double rate_fd = (u(0, dt) - u(0, -dt)) / (2 * dt);
      const double curvature_fd = (u(dz, 0) - 2 * u(0, 0) + u(-dz, 0)) / (dz * dz);
      const double scale_grad = wall_speed_m_s / gap_m, scale_rate = wall_speed_m_s / t_h;
      INFO("s = " << s << ", eta = " << eta);
      CHECK(std::abs(startup.velocity_gradient(x, t)(0, 2) - grad_fd) / scale_grad < 1e-6);
      CHECK(std::abs(startup.material_derivative(x, t)[0] - rate_fd) / scale_rate < 1e-5);
      CHECK(std::abs(startup.material_derivative(x, t)[0] - nu * curvature_fd) / scale_rate < 1e-3);
    }
  }
  const double s_switch = 0.05;
  for (const double eta : {0.02, 0.3, 0.7, 0.98}) {
    const Vec3 x(0, 0, 1e-5 + eta * gap_m);
    const double below = 2e-5 + s_switch * (1 - 1e-13) * t_h, above = 2e-5 + s_switch * (1 + 1e-13) * t_h;
    CHECK(startup.velocity(x, below)[0] == rel(startup.velocity(x, above)[0]).epsilon(1e-11));
    CHECK(startup.velocity_gradient(x, below)(0, 2) == rel(startup.velocity_gradient(x, above)(0, 2)).epsilon(1e-10));
    CHECK(startup.material_derivative(x, below)[0] == rel(startup.material_derivative(x, above)[0]).epsilon(1e-9));
  }
}

TEST_CASE("developed Couette flow: profile, gradient, half vorticity; clamped outside the walls; bad parameters refused") {
  CHECK(couette.velocity(Vec3(1, 2, 0.25 * gap_m), 0.0)[0] == rel(0.25 * wall_speed_m_s).epsilon(1e-15));
  CHECK(couette.velocity(Vec3(0, 0, -1e-6), 0.0)[0] == 0.0);
  CHECK(couette.velocity(Vec3(0, 0, 2 * gap_m), 0.0)[0] == wall_speed_m_s);
  const Vec3 omega = fluid::half_vorticity(couette.velocity_gradient(Vec3(0, 0, 0.5 * gap_m), 0.0));
  CHECK(omega[1] == rel(wall_speed_m_s / (2 * gap_m)).epsilon(1e-15));
  CHECK(omega[0] == 0.0);
  CHECK(omega[2] == 0.0);
  CHECK(couette.material_derivative(Vec3(0, 0, 0.5 * gap_m), 1.0).norm() == 0.0);
  CHECK_THROWS_WITH_AS(fluid::CouetteFlow({.wall_speed_m_s = 0.1, .z_lower_m = 1.0, .z_upper_m = 0.5}),
                       doctest::Contains("CouetteFlow::z_upper_m = 0.5"), InvalidArgument);
  CHECK_THROWS_WITH_AS(fluid::CouetteFlow({.wall_speed_m_s = 0.1, .z_lower_m = 0, .z_upper_m = 1, .develops_from_rest = true}),
                       doctest::Contains("kinematic_viscosity_m2_s = 0"), InvalidArgument);
  CHECK_THROWS_AS(fluid::CouetteFlow({.wall_speed_m_s = INFINITY, .z_lower_m = 0, .z_upper_m = 1}), InvalidArgument);
}

TEST_CASE("a user flow: solid-body rotation plus a uniform stream, through the drag and rotational drag hooks") {
  const double rate = 50.0;  // [rad/s]
  const Vec3 stream(1e-3, 0, 0);
  auto rotation = [=](const Vec3& x, double) {
    fluid::FlowSample s;
    s.velocity_m_s = stream + Vec3(0, 0, rate).cross(x);
    s.velocity_gradient_1_s << 0, -rate, 0, rate, 0, 0, 0, 0, 0;
    s.material_derivative_m_s2 = s.velocity_gradient_1_s * s.velocity_m_s;
    return s;
  };
  using Flow = fluid::UserFlow<decltype(rotation)>;
  static_assert(fluid::BackgroundFlow<Flow>);
  const Flow flow{rotation};
  const Vec3 x(1e-4, -2e-4, 3e-5);
  Particles p = one_sphere(2e-6, iron_density_kg_m3, x);
  const StepContext ctx{};
  const LinearDrag d = fluid::StokesDrag<Flow>{oil, flow}.linear_drag(p, 0, ctx);
  CHECK((d.fluid_velocity_m_s - (stream + Vec3(0, 0, rate).cross(x))).norm() < 1e-18);
  CHECK(d.translational_kg_s == rel(6 * pi * oil_viscosity_Pa_s * 2e-6).epsilon(1e-15));
  const LinearDrag r = fluid::RotationalDrag<Flow>{oil, flow}.linear_drag(p, 0, ctx);
  CHECK((r.fluid_angular_velocity_rad_s - Vec3(0, 0, rate)).norm() < 1e-12);
  CHECK(r.rotational_kg_m2_s == rel(8 * pi * oil_viscosity_Pa_s * 8e-18).epsilon(1e-15));
  // du/dt along a path at v: Du/Dt + G (v - u); for a particle at rest: G (0 - u) + G u = 0.
  CHECK(fluid::rate_along_path(flow, x, Vec3::Zero(), 0.0).norm() < 1e-15);
  // and the spin relaxes to the flow's rotation rate through the Simulation
  Sim<fluid::RotationalDrag<Flow>> sim{p, open_box, Forces{fluid::RotationalDrag<Flow>{oil, flow}}, {.time_step_s = 1e-6}};
  sim.run(100);
  CHECK(sim.particles().angular_velocity()[0][2] == rel(rate).epsilon(1e-12));
}
