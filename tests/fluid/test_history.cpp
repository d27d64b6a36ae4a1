// The Basset history force against the closed-form unsteady-Stokes solution of PHYSICS.md for a
// sphere started from rest under a constant force, evaluated here independently (the Faddeeva
// function by Gauss-Legendre quadrature of its Laplace-type integral); the tail kernel against
// tau^(-1/2); error against window length and dt; stability for a light particle; checkpoints.
#include <doctest/doctest.h>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/history_force.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>

#include "fluid_test_support.hpp"

#include <array>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

using namespace mrfluid;
using namespace fluid_test;
using complex = std::complex<double>;

namespace {

const fluid::FluidProperties oil{oil_density_kg_m3, oil_viscosity_Pa_s};

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the Chebyshev guesses).
template <int N>
struct GaussLegendre {
  std::array<double, N> x{}, w{};
  GaussLegendre() {
    for (int i = 0; i < N; ++i) {
      double z = std::cos(pi * (i + 0.75) / (N + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= N; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = N * (z * p1 - p0) / (z * z - 1.0);
        const double step = p1 / dp;
        z -= step;
        if (std::abs(step) < 1e-16) break;
      }
      x[static_cast<std::size_t>(i)] = z;
      w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

/// Faddeeva w(z) = exp(-z^2) erfc(-i z) for Im z >= 0, from w(z) = pi^(-1/2) int_0^inf
/// exp(-s^2/4 + i z s) ds (Abramowitz & Stegun 7.1.3-7.1.4, Laplace form), by composite
/// 20-point Gauss-Legendre on [0, 15] (the Gaussian is 1e-24 there).
complex faddeeva(complex z) {
  static const GaussLegendre<20> gl;
  const int panels = 60;
  const double length = 15.0 / panels;
  complex sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) * length;
    for (std::size_t k = 0; k < 20; ++k) {
      const double s = mid + 0.5 * length * gl.x[k];
      sum += 0.5 * length * gl.w[k] * std::exp(complex(-0.25 * s * s, 0.0) + complex(0.0, 1.0) * z * s);
    }
  }
  return sum / std::sqrt(pi);
}

/// PHYSICS.md: v(t) for m_e dv/dt = F - 6 pi mu a v - 6 a^2 sqrt(pi rho mu) int_0^t v'(s)/sqrt(t-s) ds.
struct UnsteadyStokes {
  double force_N, effective_mass_kg, radius_m;
  complex l1, l2;
  UnsteadyStokes(double force, double m_e, double a) : force_N(force), effective_mass_kg(m_e), radius_m(a) {
    const double A = 6 * pi * a * a * std::sqrt(oil_density_kg_m3 * oil_viscosity_Pa_s) / m_e;
    const double B = 6 * pi * oil_viscosity_Pa_s * a / m_e;
    const complex root = std::sqrt(complex(A * A - 4 * B, 0.0));
    l1 = 0.5 * (A + root);
    l2 = 0.5 * (A - root);
  }
  [[nodiscard]] double velocity(double t) const {
    auto E = [&](complex l) { return faddeeva(complex(0.0, 1.0) * l * std::sqrt(t)); };
    const complex v = force_N / effective_mass_kg / (l2 - l1) * ((1.0 - E(l1)) / l1 - (1.0 - E(l2)) / l2);
    return v.real();
  }
};

template <std::size_t W, std::size_t M = 24>
using History = fluid::BassetHistory<fluid::StillFluid, W, M>;

/// Largest relative error of the simulated velocity against the closed form, 0.1 tau .. 20 tau.
template <std::size_t W, std::size_t M = 24>
double history_error(double density, double dt_over_tau, double horizon_windows = 1e5) {
  const double a = table1_radius_m;
  const double m_e = (density + 0.5 * oil_density_kg_m3) * sphere_volume(a);
  const double tau = m_e / (6 * pi * oil_viscosity_Pa_s * a);
  const double dt = dt_over_tau * tau;
  const double force = 1e-9;
  const UnsteadyStokes reference(force, m_e, a);
  Sim<ConstantForce, fluid::StokesDrag<>, fluid::AddedMass<>, History<W, M>> sim{
      one_sphere(a, density), open_box,
      Forces{ConstantForce{Vec3(force, 0, 0)}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil},
             History<W, M>{oil, {.time_step_s = dt, .tail_horizon_windows = horizon_windows}}},
      {.time_step_s = dt}};
  const auto steps = static_cast<std::uint64_t>(std::llround(20.0 / dt_over_tau));
  const auto every = std::max<std::uint64_t>(1, steps / 200);
  double worst = 0.0;
  for (std::uint64_t n = 1; n <= steps; ++n) {
    sim.step();
    if (n % every == 0 && sim.time_s() >= 0.1 * tau) {
      worst = std::max(worst, relative_error(sim.particles().velocity()[0][0], reference.velocity(sim.time_s())));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("the test's Faddeeva function: w(1), w(1 + i), and w(i y) = exp(y^2) erfc(y)") {
  // w(x) = exp(-x^2) + 2 i / sqrt(pi) D(x), Dawson D(1) = 0.538079506912768 (A&S 7.1.29, Table 7.5)
  const complex w1 = faddeeva(complex(1.0, 0.0));
  CHECK(w1.real() == rel(std::exp(-1.0)).epsilon(1e-13));
  CHECK(w1.imag() == rel(2.0 / std::sqrt(pi) * 0.538079506912768).epsilon(1e-13));
  // w(1 + i) = 0.3047442052569126 + 0.2082189382028316 i (a standard reference value)
  const complex w2 = faddeeva(complex(1.0, 1.0));
  CHECK(w2.real() == rel(0.3047442052569126).epsilon(1e-12));
  CHECK(w2.imag() == rel(0.2082189382028316).epsilon(1e-12));
  for (const double y : {0.01, 0.5, 2.0, 5.0}) {
    CHECK(faddeeva(complex(0.0, y)).real() == rel(std::exp(y * y) * std::erfc(y)).epsilon(1e-12));
  }
}

TEST_CASE("the closed form behaves: v ~ F t / m_e at first, v -> v_T (1 - a / sqrt(pi nu t)) late") {
  const double a = table1_radius_m, force = 1e-9;
  const double m_e = (iron_density_kg_m3 + 0.5 * oil_density_kg_m3) * sphere_volume(a);
  const UnsteadyStokes ref(force, m_e, a);
  CHECK(ref.l1.imag() != 0.0);  // complex roots for iron in oil
  const double tau = m_e / (6 * pi * oil_viscosity_Pa_s * a);
  CHECK(ref.velocity(1e-6 * tau) / (force * 1e-6 * tau / m_e) == rel(1.0).epsilon(1e-3));
  const double nu = oil_viscosity_Pa_s / oil_density_kg_m3, t = 1e4 * tau;
  const double v_T = force / (6 * pi * oil_viscosity_Pa_s * a);
  CHECK(ref.velocity(t) / (v_T * (1.0 - a / std::sqrt(pi * nu * t))) == rel(1.0).epsilon(2e-4));
}

TEST_CASE("tail kernel: positive weights, max relative error against tau^(-1/2) within the stated bounds") {
  auto worst_on = [](const auto& kernel, double horizon) {
    double worst = 0.0;
    for (double tau = 1.0; tau <= horizon; tau *= 1.01) worst = std::max(worst, std::abs(kernel(tau) * std::sqrt(tau) - 1.0));
    return worst;
  };
  const auto k24 = fluid::inverse_sqrt_kernel<24>(1e5);
  const auto k32 = fluid::inverse_sqrt_kernel<32>(1e6);
  for (const double w : k24.weight) CHECK(w > 0.0);
  const double e24 = worst_on(k24, 1e5), e32 = worst_on(k32, 1e6);
  MESSAGE("tail kernel max relative error: 24 terms on [T, 1e5 T]: " << e24 << "; 32 terms on [T, 1e6 T]: " << e32);
  CHECK(e24 < 1.2e-4);
  CHECK(e32 < 2.5e-5);
  CHECK_THROWS_WITH_AS(static_cast<void>(fluid::inverse_sqrt_kernel<24>(1.0)), doctest::Contains("horizon"), InvalidArgument);
}

TEST_CASE("history force from rest under a constant force: within 1e-3 of the closed form from 0.1 tau to 20 tau") {
  // Table 1 iron sphere (complex roots) and a light sphere rho_p = rho_f / 100 (real roots,
  // where the implicit history mass m_H is 50x the particle's own mass at dt = tau/400).
  const double e_iron = history_error<16>(iron_density_kg_m3, 1.0 / 400.0);
  const double e_light = history_error<16>(oil_density_kg_m3 / 100.0, 1.0 / 400.0);
  MESSAGE("history force, default window (16 steps, 24 tail modes), dt = tau/400: max relative error iron "
          << e_iron << ", light " << e_light);
  CHECK(e_iron < 1e-3);
  CHECK(e_light < 1e-3);
}

TEST_CASE("history force: error against window length and dt (reported)") {
  const double e1 = history_error<1>(iron_density_kg_m3, 1.0 / 400.0);
  const double e4 = history_error<4>(iron_density_kg_m3, 1.0 / 400.0);
  const double e64 = history_error<64>(iron_density_kg_m3, 1.0 / 400.0);
  const double e16_few = history_error<16, 12>(iron_density_kg_m3, 1.0 / 400.0);
  MESSAGE("history force, dt = tau/400, max relative error 0.1..20 tau by window length: W = 1: " << e1 << ", W = 4: "
          << e4 << ", W = 64: " << e64 << "; W = 16 with 12 tail modes: " << e16_few);
  CHECK(e1 < 2e-3);
  CHECK(e64 < 1e-3);
  const double c1 = history_error<16>(iron_density_kg_m3, 1.0 / 100.0);
  const double c2 = history_error<16>(iron_density_kg_m3, 1.0 / 200.0);
  const double c4 = history_error<16>(iron_density_kg_m3, 1.0 / 400.0);
  MESSAGE("history force, W = 16: max relative error at dt = tau/100, /200, /400: " << c1 << ", " << c2 << ", " << c4
          << "; observed orders " << std::log2(c1 / c2) << ", " << std::log2(c2 / c4));
  CHECK(c4 < c2);
  CHECK(c2 < c1);
}

TEST_CASE("history force: bounded memory, checkpoint round trip bit-identical, wrong dt stops the run") {
  using H = fluid::BassetHistory<>;
  static_assert(sizeof(H::particle_state_type) < 1100, "per-particle memory is fixed by W and M");
  const double a = table1_radius_m, dt = 2e-8;
  using Physics = Forces<ConstantForce, fluid::StokesDrag<>, fluid::AddedMass<>, H>;
  auto make = [&](double sim_dt) {
    return Simulation<VelocityVerlet, neighbour::AllPairs, Physics>{
        one_sphere(a, iron_density_kg_m3), open_box,
        Physics{ConstantForce{Vec3(1e-9, 2e-10, 0)}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil}, H{oil, {.time_step_s = dt}}},
        {.time_step_s = sim_dt}};
  };
  auto straight = make(dt);
  straight.run(300);
  OutArchive archive;
  straight.save(archive);
  straight.run(300);
  auto resumed = make(dt);
  InArchive in(archive.bytes());
  resumed.load(in);
  CHECK(in.at_end());
  resumed.run(300);
  CHECK(resumed.particles().velocity()[0] == straight.particles().velocity()[0]);
  CHECK(resumed.particles().position()[0] == straight.particles().position()[0]);

  auto wrong = make(2.0 * dt);
  CHECK_THROWS_WITH_AS(wrong.step(), doctest::Contains("time_step_s differs"), SimulationError);
  CHECK_THROWS_WITH_AS(H(oil, {.time_step_s = 0.0}), doctest::Contains("BassetHistory::time_step_s = 0"), InvalidArgument);
}

TEST_CASE("history force with stiff steps: a 1 um iron sphere at dt = 1e-7 s (dt = 2.2 tau) and a light one at dt = 10 tau") {
  for (const double density : {iron_density_kg_m3, oil_density_kg_m3 / 100.0}) {
    const double a = 0.5e-6, force = 1e-12;
    const double m_e = (density + 0.5 * oil_density_kg_m3) * sphere_volume(a);
    const double tau = m_e / (6 * pi * oil_viscosity_Pa_s * a);
    const double dt = density > 1000.0 ? 1e-7 : 10.0 * tau;
    const UnsteadyStokes reference(force, m_e, a);
    Sim<ConstantForce, fluid::StokesDrag<>, fluid::AddedMass<>, fluid::BassetHistory<>> sim{
        one_sphere(a, density), open_box,
        Forces{ConstantForce{Vec3(force, 0, 0)}, fluid::StokesDrag<>{oil}, fluid::AddedMass<>{oil},
               fluid::BassetHistory<>{oil, {.time_step_s = dt}}},
        {.time_step_s = dt}};
    double worst_late = 0.0;
    for (int n = 1; n <= 2000; ++n) {
      sim.step();
      if (sim.time_s() >= 50.0 * tau && n % 20 == 0) {
        worst_late = std::max(worst_late, relative_error(sim.particles().velocity()[0][0], reference.velocity(sim.time_s())));
      }
    }
    MESSAGE("history force, rho_p = " << density << ", dt / tau = " << dt / tau
            << ": max relative error against the closed form for t >= 50 tau: " << worst_late);
    CHECK(worst_late < 1e-3);
  }
}

TEST_CASE("history force relative to a flow: a tracer in Couette flow and a sphere in a uniformly accelerating fluid") {
  // Both reduce to the constant-force problem for the slip w = v - u, with w steady before t = 0:
  // Couette, released at rest at height z: F_eff = 6 pi mu a u(z), v = w + u(z) from w(0) = -u(z);
  // accelerating u = A t e_x: F_eff = (m_f - m_p) A and w(0) = 0 (tests the m_H du/dt term).
  const double a = table1_radius_m;
  const double m_p = iron_density_kg_m3 * sphere_volume(a), m_f = oil_density_kg_m3 * sphere_volume(a);
  const double m_e = m_p + 0.5 * m_f, gamma = 6 * pi * oil_viscosity_Pa_s * a;
  const double tau = m_e / gamma, dt = tau / 400.0;
  {
    const double gap = 1e-4, U = 0.1, z = 0.3e-4;
    const Domain slab{Vec3::Zero(), Vec3::Constant(gap), {true, true, false}};
    const fluid::CouetteFlow flow{{.wall_speed_m_s = U, .z_lower_m = 0.0, .z_upper_m = gap}};
    const double u = U * z / gap;
    const UnsteadyStokes reference(gamma * u, m_e, a);
    using F = fluid::CouetteFlow;
    Sim<fluid::StokesDrag<F>, fluid::AddedMass<F>, fluid::BassetHistory<F>> sim{
        one_sphere(a, iron_density_kg_m3, Vec3(5e-5, 5e-5, z)), slab,
        Forces{fluid::StokesDrag<F>{oil, flow}, fluid::AddedMass<F>{oil, flow}, fluid::BassetHistory<F>{oil, {.time_step_s = dt}, flow}},
        {.time_step_s = dt}};
    double worst = 0.0;
    for (int n = 1; n <= 8000; ++n) {
      sim.step();
      if (n % 40 == 0 && sim.time_s() >= 0.1 * tau) {
        worst = std::max(worst, relative_error(sim.particles().velocity()[0][0], reference.velocity(sim.time_s())));
      }
    }
    MESSAGE("history force, tracer in Couette flow: max relative error 0.1..20 tau: " << worst);
    CHECK(worst < 1e-3);
  }
  {
    const double accel = 50.0;
    auto accelerating = [=](const Vec3&, double t) {
      fluid::FlowSample s;
      s.velocity_m_s = Vec3(accel * t, 0, 0);
      s.material_derivative_m_s2 = Vec3(accel, 0, 0);
      return s;
    };
    using F = fluid::UserFlow<decltype(accelerating)>;
    const F flow{accelerating};
    const UnsteadyStokes reference((m_f - m_p) * accel, m_e, a);
    Sim<fluid::StokesDrag<F>, fluid::AddedMass<F>, fluid::BassetHistory<F>> sim{
        one_sphere(a, iron_density_kg_m3), open_box,
        Forces{fluid::StokesDrag<F>{oil, flow}, fluid::AddedMass<F>{oil, flow}, fluid::BassetHistory<F>{oil, {.time_step_s = dt}, flow}},
        {.time_step_s = dt}};
    double worst = 0.0;
    for (int n = 1; n <= 8000; ++n) {
      sim.step();
      if (n % 40 == 0 && sim.time_s() >= 0.1 * tau) {
        const double slip = sim.particles().velocity()[0][0] - accel * sim.time_s();
        worst = std::max(worst, relative_error(slip, reference.velocity(sim.time_s())));
      }
    }
    MESSAGE("history force, uniformly accelerating fluid: max relative slip error 0.1..20 tau: " << worst);
    CHECK(worst < 1e-3);
  }
}
