// The exact drag kick's factor phi(a) = (1 - e^{-a}) / a (integrate/relaxation.hpp) against an
// independent evaluation in long double, on both sides of the series/expm1 switch at a = 1/4.
#include <mrfluid/integrate/relaxation.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <utility>
#include <vector>

namespace {

long double reference(long double a) { return a == 0.0L ? 1.0L : -std::expm1l(-a) / a; }

}  // namespace

TEST_CASE("relaxation factor matches (1 - exp(-a)) / a to a few ulp for a from 0 to 1e6") {
  const double eps = std::numeric_limits<double>::epsilon();
  CHECK(mrfluid::detail::relaxation_factor(0.0) == 1.0);
  double worst = 0.0;
  for (double a = 1e-300; a < 1e6; a *= 1.01) {
    const long double want = reference(a);
    const double got = mrfluid::detail::relaxation_factor(a);
    worst = std::max(worst, static_cast<double>(std::abs((got - want) / want)));
  }
  // Just below and above the switch, where the series' truncation is largest.
  for (const double a : {0.2499999999, 0.25, 0.2500000001, std::nextafter(0.25, 0.0)}) {
    const long double want = reference(a);
    worst = std::max(worst, static_cast<double>(std::abs((mrfluid::detail::relaxation_factor(a) - want) / want)));
  }
  CHECK(worst < 4.0 * eps);
}

TEST_CASE("relaxation factor decreases monotonically from 1 towards 1/a") {
  double previous = mrfluid::detail::relaxation_factor(0.0);
  for (double a = 1e-3; a < 1e3; a *= 1.001) {
    const double phi = mrfluid::detail::relaxation_factor(a);
    CHECK_MESSAGE(phi <= previous, "a = " << a);
    previous = phi;
  }
  CHECK(mrfluid::detail::relaxation_factor(1e8) == doctest::Approx(1e-8).epsilon(1e-15));
}

// ---- the kick of all particles (DragKick) against the closed form, particle by particle -----

namespace {

using mrfluid::Index;
using mrfluid::LinearDrag;
using mrfluid::Particles;
using mrfluid::Vec3;

// Spheres of radius 1..5 um in a line with velocities, spins, forces and torques that differ
// per particle; Stokes-like drag whose a = gamma h / m spans the series and the expm1 branch.
Particles kick_particles(Index n) {
  Particles p;
  for (Index i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    p.add({.position_m = Vec3(1e-5 * s, 0, 0), .velocity_m_s = Vec3(1e-3 * std::sin(s), -2e-3, 5e-4 * s),
           .angular_velocity_rad_s = Vec3(10.0 * std::cos(s), 3.0, -s), .radius_m = 1e-6 * (1.0 + static_cast<double>(i % 5)),
           .density_kg_m3 = 7870.0});
    p.force()[i] = Vec3(1e-9 * std::cos(s), 2e-10, -1e-9);
    p.torque()[i] = Vec3(0, 1e-15 * s, 3e-16);
  }
  return p;
}

std::vector<LinearDrag> kick_drag(const Particles& p, double scale) {
  std::vector<LinearDrag> d(p.size());
  for (Index i = 0; i < p.size(); ++i) {
    const double a = p.radius()[i];
    // mu = 0.01 Pa s times `scale`; every seventh particle 100x stiffer (a > 1/4 at h = 5e-8 s)
    const double mu = 0.01 * scale * (i % 7 == 3 ? 100.0 : 1.0);
    d[i] = LinearDrag{6 * 3.141592653589793 * mu * a, 8 * 3.141592653589793 * mu * a * a * a,
                      Vec3(0.01 * static_cast<double>(i % 3), 0, 0), Vec3(0, 0.5, 0)};
  }
  return d;
}

struct KickReference {
  std::vector<Vec3> v, w;
  double work_J = 0.0;
};

// v' = v + phi(a) (h / m) (F + gamma (u - v)) in long double, and the drag's work as the kinetic
// energy change less h F . v_mid (the definition in relaxation.hpp).
KickReference reference_kick(const Particles& p, const std::vector<LinearDrag>& d, const std::vector<double>& added,
                             double h) {
  KickReference r;
  long double work = 0.0L;
  for (Index i = 0; i < p.size(); ++i) {
    const long double m = p.mass()[i] + (added.empty() ? 0.0 : added[i]);
    const long double inertia = p.inertia()[i];
    const long double av = d[i].translational_kg_s * h / m;
    const long double aw = d[i].rotational_kg_m2_s * h / inertia;
    const long double gv = reference(av) * h / m;
    const long double gw = reference(aw) * h / inertia;
    Vec3 v, w;
    for (int k = 0; k < 3; ++k) {
      const long double v0 = p.velocity()[i][k], w0 = p.angular_velocity()[i][k];
      const long double f = p.force()[i][k], t = p.torque()[i][k];
      const long double v1 = v0 + gv * (f + d[i].translational_kg_s * (d[i].fluid_velocity_m_s[k] - v0));
      const long double w1 = w0 + gw * (t + d[i].rotational_kg_m2_s * (d[i].fluid_angular_velocity_rad_s[k] - w0));
      v[k] = static_cast<double>(v1);
      w[k] = static_cast<double>(w1);
      work += 0.5L * (m * (v1 * v1 - v0 * v0) - h * f * (v0 + v1)) + 0.5L * (inertia * (w1 * w1 - w0 * w0) - h * t * (w0 + w1));
    }
    r.v.push_back(v);
    r.w.push_back(w);
  }
  r.work_J = static_cast<double>(work);
  return r;
}

double worst_relative(const std::vector<Vec3>& got, const std::vector<Vec3>& want) {
  double worst = 0.0;
  for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, (got[i] - want[i]).norm() / want[i].norm());
  return worst;
}

}  // namespace

TEST_CASE("the kick of all particles matches the closed form, with and without added mass") {
  const double h = 5e-8;  // [s]
  for (const bool with_added_mass : {false, true}) {
    Particles p = kick_particles(50);
    const auto drag = kick_drag(p, 1.0);
    std::vector<double> added;
    if (with_added_mass) {
      for (Index i = 0; i < p.size(); ++i) added.push_back(0.1 * p.mass()[i]);
    }
    const KickReference want = reference_kick(p, drag, added, h);
    mrfluid::detail::DragKick kick;
    const double work = kick.kick<true>(p, drag, added, h, 1 << 30);
    const std::vector<Vec3> v(p.velocity().begin(), p.velocity().end());
    const std::vector<Vec3> w(p.angular_velocity().begin(), p.angular_velocity().end());
    CHECK(worst_relative(v, want.v) < 1e-13);
    CHECK(worst_relative(w, want.w) < 1e-13);
    // The work is a difference of kinetic energies: its rounding is that of m v^2, not of the work.
    double kinetic = 0.0;
    for (Index i = 0; i < p.size(); ++i) kinetic += p.mass()[i] * v[i].squaredNorm() + p.inertia()[i] * w[i].squaredNorm();
    CHECK(std::abs(work - want.work_J) < 1e-13 * kinetic);
    CHECK(work < 0.0);
  }
}

TEST_CASE("the kick's cached gains follow changed drag, masses and half steps bit for bit") {
  const double h = 5e-8;  // [s]
  Particles start = kick_particles(40);
  auto drag = kick_drag(start, 1.0);
  mrfluid::detail::DragKick cached;
  Particles a = start;
  (void)cached.kick<true>(a, drag, {}, h, 1 << 30);  // fills the cache for this drag and h
  auto same = [](const Particles& x, const Particles& y) {
    for (Index i = 0; i < x.size(); ++i) {
      if (x.velocity()[i] != y.velocity()[i] || x.angular_velocity()[i] != y.angular_velocity()[i]) return false;
    }
    return true;
  };
  // The cached kick from `start` (after an invalidation, as the Simulation does after every
  // evaluation, unless told not to) against a fresh DragKick's: velocities and work bit for bit.
  auto agrees_with_fresh = [&](const std::vector<LinearDrag>& d, const std::vector<double>& added, double step,
                               bool invalidate) {
    if (invalidate) cached.invalidate();
    Particles b = start;
    const double work = cached.kick<true>(b, d, added, step, 1 << 30);
    Particles want = start;
    mrfluid::detail::DragKick fresh;
    const double want_work = fresh.kick<true>(want, d, added, step, 1 << 30);
    return same(b, want) && work == want_work;
  };
  SUBCASE("one particle's drag changes") {
    drag[17].translational_kg_s *= 1.5;
    CHECK(agrees_with_fresh(drag, {}, h, true));
  }
  SUBCASE("one particle's rotational drag changes (the translation's gains stay)") {
    drag[23].rotational_kg_m2_s *= 0.25;
    CHECK(agrees_with_fresh(drag, {}, h, true));
  }
  SUBCASE("the fluid velocity changes (the gains stay, the drive follows)") {
    drag[5].fluid_velocity_m_s = Vec3(0.3, -0.1, 0.2);
    drag[6].fluid_angular_velocity_rad_s = Vec3(4, 0, 0);
    CHECK(agrees_with_fresh(drag, {}, h, true));
  }
  SUBCASE("an added mass appears") {
    std::vector<double> added(start.size(), 0.0);
    added[30] = 0.5 * start.mass()[30];
    CHECK(agrees_with_fresh(drag, added, h, true));
  }
  SUBCASE("the half step changes without an invalidation") {
    CHECK(agrees_with_fresh(drag, {}, 0.5 * h, false));
  }
  SUBCASE("nothing changes: the cached kick repeats the first") {
    cached.invalidate();
    Particles b = start;
    (void)cached.kick<true>(b, drag, {}, h, 1 << 30);
    CHECK(same(b, a));
  }
}

TEST_CASE("the kick is the same on one thread and in blocks over several") {
  const double h = 5e-8;  // [s]
  Particles one = kick_particles(1000);
  Particles many = one;
  const auto drag = kick_drag(one, 3.0);
  mrfluid::detail::DragKick serial, blocked;
  (void)serial.kick<true>(one, drag, {}, h, 1 << 30);
  (void)blocked.kick<true>(many, drag, {}, h, 1);
  for (Index i = 0; i < one.size(); ++i) {
    CHECK(one.velocity()[i] == many.velocity()[i]);
    CHECK(one.angular_velocity()[i] == many.angular_velocity()[i]);
  }
}
