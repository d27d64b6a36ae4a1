// The exact drag kick's factor phi(a) = (1 - e^{-a}) / a (integrate/relaxation.hpp) against an
// independent evaluation in long double, on both sides of the series/expm1 switch at a = 1/4.
#include <mrfluid/integrate/relaxation.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>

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
