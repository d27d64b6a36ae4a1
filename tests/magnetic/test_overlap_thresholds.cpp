// Magnetics II part 1b and 1c: the stability thresholds of soft contacts under the mutual-dipole
// attraction, and the runaway-overlap detector.
//  - Unregularised point dipoles: the field above which a touching pair along the field (and a
//    long chain) has no stable static balance k delta = F_mag(2a - delta), from the closed-form
//    mutual moments (the test's own) and from the library's forces; a quasi-static field ramp
//    with the library's contact and drag holds the pair just below and runs away just above.
//  - The regularised law at 9.34e4 A/m: the balance from the Coulomb energy of two overlapping
//    uniform balls, derived here from the overlap volume of two balls (not the kernel's
//    polynomial), and a full simulation settling there while the detector reports.
#include "dipole_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/fluid/stokes_drag.hpp>
#include <mrfluid/integrate/forces.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/runaway_overlap.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {
/// Purely relative comparison (doctest's Approx adds an absolute scale of 1).
doctest::Approx rel(double value, double epsilon) {
  return doctest::Approx(value).epsilon(epsilon).scale(0.0);
}
constexpr double kK = 3.0;       // Table 1 spring [N/m]
constexpr double kMuR = 3000.0;  // carbonyl iron

double zeta3() {  // sum n^-3 with the Euler-Maclaurin tail
  double s = 0.0;
  const int n = 1000;
  for (int k = 1; k < n; ++k) s += 1.0 / (double(k) * k * k);
  return s + 0.5 / (double(n) * n) + 0.5 / (double(n) * n * n) + 0.25 / std::pow(n, 4.0);
}

/// max over r in (lo, hi) of f by golden section (f unimodal there); returns {r, f(r)}.
std::pair<double, double> golden_max(const std::function<double(double)>& f, double lo, double hi) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = lo, b = hi, c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 200 && b - a > 1e-14 * hi; ++it) {
    if (fc > fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
    }
  }
  return {0.5 * (a + b), f(0.5 * (a + b))};
}

/// Independent closed forms, force per H0^2 [N m^2/A^2] at centre distance r (along H).
double pair_force_per_h2(
    double r) {  // m = alpha H0 / (1 - alpha/(2 pi r^3)), F = 3 mu0 m^2/(2 pi r^4)
  const double al = alpha(kA, kMuR);
  const double m = al / (1.0 - al / (2.0 * kPi * r * r * r));
  return 3.0 * kMu0 * m * m / (2.0 * kPi * std::pow(r, 4));
}
double chain_bond_load_per_h2(
    double r) {  // infinite chain: zeta(3) times the pair law, zeta(3) in m
  const double al = alpha(kA, kMuR), z3 = zeta3();
  const double m = al / (1.0 - al * z3 / (kPi * r * r * r));
  return z3 * 3.0 * kMu0 * m * m / (2.0 * kPi * std::pow(r, 4));
}
/// The field [A/m] above which k (2a - r) = H0^2 g(r) has no solution: H*^2 = max k(2a - r)/g.
double threshold(const std::function<double(double)>& g, double r_lo) {
  return std::sqrt(
      golden_max([&](double r) { return kK * (2 * kA - r) / g(r); }, r_lo, 2 * kA).second);
}

/// The library's compressive load per H0^2 on the middle bond of a chain of n spheres spaced r
/// along z (n = 2: the pair force), from MutualDipoles with point dipoles.
double library_bond_load_per_h2(Index n, double r) {
  Particles p;
  for (Index k = 0; k < n; ++k) add(p, Vec3(0, 0, static_cast<double>(k) * r), kA, kMuR);
  MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<PointDipole>> model(
      UniformField(Vec3(0, 0, 1.0)), LinearMagnetization{}, with_solver(MutualSolver::direct));
  const Evaluation e = evaluate(model, p);
  double load = 0.0;  // force on the lower half from the upper half (internal forces cancel)
  for (Index k = 0; k < n / 2; ++k) load += e.force[k].z();
  return load;
}
}  // namespace

TEST_CASE(
    "Point dipoles: no stable balance of a touching pair above 7.7e4 A/m, of a chain above 2.5e4 "
    "A/m") {
  const double r_pair_catastrophe = std::cbrt(2.0 * (kMuR - 1) / (kMuR + 2)) * kA;  // 1.26 a
  const double r_chain_catastrophe = std::cbrt(4.0 * zeta3() * (kMuR - 1) / (kMuR + 2)) * kA;
  const double h_pair = threshold(pair_force_per_h2, r_pair_catastrophe * 1.0001);
  const double h_chain = threshold(chain_bond_load_per_h2, r_chain_catastrophe * 1.0001);
  MESSAGE("closed forms: pair H* = " << h_pair << " A/m, infinite chain H* = " << h_chain
                                     << " A/m");
  CHECK(h_pair == rel(7.7e4, 0.01));
  CHECK(h_chain == rel(2.5e4, 0.01));

  // The library's forces give the same thresholds: pair exactly, a 61-sphere chain's middle bond
  // within 1% of the infinite chain.
  const double h_pair_lib = threshold([](double r) { return library_bond_load_per_h2(2, r); },
                                      r_pair_catastrophe * 1.0001);
  const double h_chain_lib = threshold([](double r) { return library_bond_load_per_h2(61, r); },
                                       r_chain_catastrophe * 1.02);
  MESSAGE("library: pair H* = " << h_pair_lib << " A/m, 61-sphere chain H* = " << h_chain_lib
                                << " A/m");
  CHECK(h_pair_lib == rel(h_pair, 1e-6));
  CHECK(h_chain_lib == rel(h_chain, 0.01));
}

TEST_CASE(
    "Point dipoles, quasi-static field ramp: the pair holds just below H* and runs away just "
    "above") {
  const double r_cat = std::cbrt(2.0 * (kMuR - 1) / (kMuR + 2)) * kA;
  const double h_star = threshold(pair_force_per_h2, r_cat * 1.0001);
  using Model = MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<PointDipole>>;
  using Detector = RunawayOverlapDetector<PointDipole>;
  using Physics = Forces<contact::LinearSpringDashpot, fluid::StokesDrag<>, Model, Detector>;
  const contact::LinearSpringDashpot spring({.normal_stiffness_N_m = kK,
                                             .normal_damping_N_s_m = 1e-6,
                                             .tangential_stiffness_N_m = kK,
                                             .tangential_damping_N_s_m = 1e-6,
                                             .friction_coefficient = 0.5});
  const fluid::StokesDrag<> oil(fluid::FluidProperties{828.5, 0.01});
  Particles p;
  add(p, Vec3(0, 0, -kA), kA, kMuR);
  add(p, Vec3(0, 0, kA), kA, kMuR);
  const Domain box{Vec3::Constant(-1e-4), Vec3::Constant(1e-4), {false, false, false}};
  RunawayOverlapParameters watch;
  watch.overlap_fraction_threshold = 0.25;
  watch.stop_on_runaway = true;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, box, Physics{spring, oil, Model{UniformField(Vec3(0, 0, 0.5 * h_star))}, Detector{watch}},
      SimulationOptions{.time_step_s = 1e-7}};
  auto& model = sim.forces().get<Model>();
  // Ramp 0.5 H* -> 0.995 H* over 1 ms, hold 0.2 ms: the overlap is the stable root.
  const int ramp = 10000;
  for (int s = 0; s < ramp; ++s) {
    model.sources() = UniformField(Vec3(0, 0, h_star * (0.5 + 0.495 * (s + 1.0) / ramp)));
    sim.step();
  }
  sim.run(2000);
  const double h_hold = 0.995 * h_star;
  double lo = 0.0,
         hi = 2 * kA - golden_max([](double r) { return kK * (2 * kA - r) / pair_force_per_h2(r); },
                                  r_cat * 1.0001, 2 * kA)
                           .first;
  for (int it = 0; it < 200; ++it) {  // the stable root lies below the saddle-node overlap
    const double mid = 0.5 * (lo + hi);
    (kK * mid < h_hold * h_hold * pair_force_per_h2(2 * kA - mid) ? lo : hi) = mid;
  }
  const double overlap =
      2 * kA - (sim.particles().position()[1] - sim.particles().position()[0]).norm();
  MESSAGE("held at 0.995 H*: overlap " << overlap / (2 * kA) << " of d (closed form "
                                       << lo / (2 * kA) << ")");
  CHECK(overlap == rel(lo, 1e-3));
  // Ramp on to 1.01 H*: the overlap runs away and the detector stops the run near H*.
  double field_at_stop = 0.0;
  std::string what;
  try {
    for (int s = 0; s < 20000; ++s) {
      field_at_stop = h_star * std::min(1.01, 0.995 + 0.015 * (s + 1.0) / 3000);
      model.sources() = UniformField(Vec3(0, 0, field_at_stop));
      sim.step();
    }
  } catch (const SimulationError& e) {
    what = e.what();
  }
  MESSAGE(what);
  REQUIRE(what.find("runaway overlap") != std::string::npos);
  CHECK(field_at_stop > h_star);
  CHECK(field_at_stop <= 1.01 * h_star);
}

namespace {
/// W(r) [1/m], the Coulomb energy (kernel 1/(4 pi |x|)) of two overlapping uniform unit-charge
/// balls of radius a, from the overlap volume: W = potential at distance r of the radial density
/// rho(u) = f(u) / V^2, f(u) = V (1 - 3u/(4a) + u^3/(16 a^3)) the overlap volume of two balls
/// offset by u < 2a. Newton's shell theorem: W' = -Q(r)/r^2, Q = int_0^r rho u^2 du, so
/// W'' = 2Q/r^3 - rho(r), W''' = -6Q/r^4 + 2 rho(r)/r - rho'(r). Q by 24-point Gauss-Legendre on [0, min(r, 2a)].
struct BallPair {
  double a;
  double rho(double u) const {
    const double v = 4.0 / 3.0 * kPi * a * a * a;
    return u >= 2 * a ? 0.0 : (1 - 0.75 * u / a + u * u * u / (16 * a * a * a)) / v;
  }
  double drho(double u) const {
    const double v = 4.0 / 3.0 * kPi * a * a * a;
    return u >= 2 * a ? 0.0 : (-0.75 / a + 3 * u * u / (16 * a * a * a)) / v;
  }
  double q(double r) const {
    static const double x[12] = {0.0640568928626056, 0.1911188674736163, 0.3150426796961634,
                                 0.4337935076260451, 0.5454214713888395, 0.6480936519369755,
                                 0.7401241915785544, 0.8200019859739029, 0.8864155270044011,
                                 0.9382745520027328, 0.9747285559713095, 0.9951872199970213};
    static const double w[12] = {0.1279381953467522, 0.1258374563468283, 0.1216704729278034,
                                 0.1155056680537256, 0.1074442701159656, 0.0976186521041139,
                                 0.0861901615319533, 0.0733464814110803, 0.0592985849154368,
                                 0.0442774388174198, 0.0285313886289337, 0.0123412297999872};
    const double top = std::min(r, 2 * a);  // rho vanishes beyond 2a (a polynomial below)
    double s = 0.0;
    for (int k = 0; k < 12; ++k) {
      for (double sign : {-1.0, 1.0}) {
        const double u = 0.5 * top * (1 + sign * x[k]);
        s += w[k] * rho(u) * u * u;
      }
    }
    return 0.5 * top * s;
  }
  // The potential of rho with the kernel 1/(4 pi |x|) is W; T_zz = W'' on the axis (its
  // 4 pi int rho u^2 du = 1 gives 2/(4 pi r^3) outside contact), dT_zz/dr = W'''.
  double w2(double r) const { return 2 * q(r) / (r * r * r) - rho(r); }
  double w3(double r) const { return -6 * q(r) / std::pow(r, 4) + 2 * rho(r) / r - drho(r); }
};
}  // namespace

TEST_CASE(
    "Regularised law: a touching pair at 9.34e4 A/m settles at delta = 5.03% of d, and the "
    "detector reports it") {
  // Independent balance. The field of one uniformly magnetized ball averaged over the other is
  // grad grad W m, W the potential of the self-convolved charge rho (above): T_zz = W'' on the
  // axis, and the coaxial attraction at fixed moments is -mu0 m^2 dT_zz/dr with the mutual
  // moments m = alpha H0 / (1 - alpha T_zz).
  const BallPair balls{kA};
  const double h0 = 9.34e4, al = alpha(kA, kMuR);
  // Outside contact the shell theorem gives the point dipole: check W'' = 2/(4 pi r^3).
  CHECK(balls.w2(2.5 * kA) == rel(2.0 / (4 * kPi * std::pow(2.5 * kA, 3)), 1e-12));
  auto attraction = [&](double r) {
    const double t = balls.w2(r);
    const double m = al * h0 / (1.0 - al * t);
    return -kMu0 * m * m * balls.w3(r);
  };
  double lo = 0.0, hi = 0.3 * kA;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (kK * mid < attraction(2 * kA - mid) ? lo : hi) = mid;
  }
  const double balance = 0.5 * (lo + hi);
  const double first_order = attraction(2 * kA) / kK;
  MESSAGE("regularised balance delta = " << balance / (2 * kA) << " of d; F(touching)/k = "
                                         << first_order / (2 * kA) << " of d");
  CHECK(balance / (2 * kA) == rel(0.0503, 2e-3));
  CHECK(first_order / (2 * kA) == rel(0.076, 5e-3));

  // End to end with the library's contact law (Table 1) and Stokes drag; the detector at 4% of d.
  using Model = MutualDipoles<UniformField, LinearMagnetization, IsolatedSum<VolumeAveragedDipole>>;
  using Detector = RunawayOverlapDetector<VolumeAveragedDipole>;
  using Physics = Forces<contact::LinearSpringDashpot, fluid::StokesDrag<>, Model, Detector>;
  const double damping = 1e-6;
  const contact::LinearSpringDashpot spring({.normal_stiffness_N_m = kK,
                                             .normal_damping_N_s_m = damping,
                                             .tangential_stiffness_N_m = kK,
                                             .tangential_damping_N_s_m = damping,
                                             .friction_coefficient = 0.5});
  Particles p;
  add(p, Vec3(0, 0, -kA), kA, kMuR);
  add(p, Vec3(0, 0, kA), kA, kMuR);
  const Domain box{Vec3::Constant(-1e-4), Vec3::Constant(1e-4), {false, false, false}};
  RunawayOverlapParameters watch;
  watch.overlap_fraction_threshold = 0.04;
  watch.contact_damping_N_s_m = damping;
  std::vector<std::string> warnings;
  SimulationOptions options{.time_step_s = 1e-7};
  options.warnings = [&](const Warning& w) { warnings.push_back(w.message); };
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p, box,
      Physics{spring, fluid::StokesDrag<>(fluid::FluidProperties{828.5, 0.01}),
              Model{UniformField(Vec3(0, 0, h0))}, Detector{watch}},
      options};
  sim.run(4000);
  const double overlap =
      2 * kA - (sim.particles().position()[1] - sim.particles().position()[0]).norm();
  MESSAGE("simulated overlap " << overlap / (2 * kA) << " of d");
  CHECK(overlap == rel(balance, 1e-4));
  // The detector warned (five flags naming the pair) with the numbers of the pair at the time.
  REQUIRE(warnings.size() >= 5);
  CHECK(warnings[0].find("runaway overlap") != std::string::npos);
  CHECK(warnings[0].find("particles 0, 1") != std::string::npos);
  const OverlapEvent& e = sim.forces().get<Detector>().last_event();
  const double r = 2 * kA - e.overlap_m;
  const double t = balls.w2(r);
  CHECK(e.overlap_fraction > 0.04);
  CHECK(e.local_field_A_m == rel(h0 / (1 - al * t), 1e-6));
  CHECK(e.magnetic_force_N == rel(attraction(r), 1e-6));
  CHECK(e.stiffness_needed_N_m == rel(attraction(r) / (0.04 * 2 * kA), 1e-6));
  const double m_star = 0.5 * 7870 * 4.0 / 3.0 * kPi * std::pow(kA, 3);
  const double c = damping / m_star;
  CHECK(e.time_step_needed_s ==
        rel(2 / (std::sqrt(e.stiffness_needed_N_m / m_star + c * c) + c), 1e-9));
  // Settled above the threshold, the detector stays quiet (it warns again only on growth).
  const std::size_t count = warnings.size();
  sim.run(500);
  CHECK(warnings.size() == count);
}

TEST_CASE("runaway detector: with the contact stiffness known, a bond loaded beyond its own attraction") {
  // Two spheres pressed together by an outside load (a chain above and below, say) in a weak
  // field: the pair's own attraction is small, the spring carries k delta. The needed stiffness
  // scales the current one by overlap / threshold.
  using namespace mrfluid;
  Particles p;
  const double a = 5e-6, k = 3.0, delta = 0.2 * 2 * a;
  p.add({.position_m = Vec3(5e-5, 5e-5, 4e-5), .radius_m = a, .density_kg_m3 = 7870, .relative_permeability = 3000});
  p.add({.position_m = Vec3(5e-5, 5e-5, 4e-5 + 2 * a - delta), .radius_m = a, .density_kg_m3 = 7870,
         .relative_permeability = 3000});
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  magnetic::RunawayOverlapDetector<> detector{{.overlap_fraction_threshold = 0.1, .contact_stiffness_N_m = k}};
  FlagBuffer flags;
  const StepContext ctx{0.0, 1e-7, 1, &box, &flags};
  detector.end_step(p, ctx);  // no moments: the magnetic attraction is zero
  const auto& e = detector.last_event();
  CHECK(e.magnetic_force_N == 0.0);
  CHECK(e.stiffness_needed_N_m == doctest::Approx(k * 0.2 / 0.1).epsilon(1e-12));
  CHECK(flags.size() == 5);
}

TEST_CASE("runaway detector: its pair list finds the largest overlap that the all-pairs scan finds") {
  // The detector checks only the pairs of its own Verlet list. Against an all-pairs scan (written
  // here) over a random, overlapping, polydisperse packing in a box periodic in x and y, moved
  // by small random steps (the list reused) and now and then by large jumps (the list rebuilt).
  const Domain box{Vec3::Zero(), Vec3(60e-6, 60e-6, 40e-6), {true, true, false}};
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Particles p;
  for (int k = 0; k < 120; ++k) {  // radii 1.5-2.5 um: a dozen overlapping pairs at a time
    add(p, Vec3(60e-6 * unit(random), 60e-6 * unit(random), 40e-6 * unit(random)),
        kA * (0.3 + 0.2 * unit(random)));
  }
  auto brute_force = [&] {
    double worst = 0.0;
    for (Index i = 0; i < p.size(); ++i) {
      for (Index j = i + 1; j < p.size(); ++j) {
        const double contact = p.radius()[i] + p.radius()[j];
        const double r = box.minimum_image(p.position()[j] - p.position()[i]).norm();
        worst = std::max(worst, 1.0 - r / contact);
      }
    }
    return worst;
  };
  RunawayOverlapParameters watch;
  watch.overlap_fraction_threshold = 1.0;  // never reports: only the scan is compared
  RunawayOverlapDetector<VolumeAveragedDipole> detector(watch);
  StepContext ctx;
  ctx.domain = &box;
  int compared = 0;
  for (int step = 0; step < 400; ++step) {
    const double jump_m = step % 97 == 96 ? 5e-6 : 0.2e-6;
    for (Vec3& x : p.position()) {
      x += jump_m * Vec3(unit(random) - 0.5, unit(random) - 0.5, unit(random) - 0.5);
      x.z() = std::clamp(x.z(), 0.0, 40e-6);
      ImageCount image = ImageCount::Zero();
      box.wrap(x, image);
    }
    ctx.step = static_cast<std::uint64_t>(step);
    detector.end_step(p, ctx);
    const double expected = brute_force();
    REQUIRE(expected > 0.0);  // the packing overlaps somewhere
    CHECK(detector.largest_overlap_fraction() == doctest::Approx(expected).epsilon(1e-14));
    ++compared;
  }
  CHECK(compared == 400);
}
