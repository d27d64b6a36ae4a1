#pragma once
// Floating-point comparisons for the tests, with the tolerance's meaning explicit.
//
// doctest::Approx(x).epsilon(e) accepts a value a when (doctest 2.4.9, operator==(double, Approx))
//     |a - x| < e * (scale + max(|a|, |x|)),   scale = 1.0 by default,
// so for SI quantities far below 1 (forces ~1e-9 N, moments ~1e-10 A m^2, lengths ~1e-5 m) the
// default check is in effect an ABSOLUTE one of size e: Approx(1e-9).epsilon(1e-6) accepts anything
// within 1e-6 of 1e-9. Use relative() for such quantities, within() where a value is legitimately
// compared to zero (or near it) with an absolute tolerance in the value's own units.
//
//   #include "approx.hpp"   (tests/ is on the include path of every test executable)
//   CHECK(force_N == mrfluid::test::relative(expected_N, 1e-12));
//   CHECK(torque_Nm == mrfluid::test::within(0.0, 1e-25));
#include <doctest/doctest.h>

#include <cmath>
#include <ios>
#include <limits>
#include <ostream>

namespace mrfluid::test {

/// Purely relative: accepts a when |a - expected| < tolerance * max(|a|, |expected|).
/// A relative tolerance about zero means "exactly zero": with expected == 0 only a == 0 (or a
/// value below tolerance * 2.2e-308) passes. Compare values that are near zero with within().
inline doctest::Approx relative(double expected, double tolerance) {
  // doctest's inequality is strict, so a zero scale would reject even an exact 0 against 0; the
  // smallest normal double keeps "exactly zero" passing without admitting anything measurable.
  const double scale = expected == 0.0 ? std::numeric_limits<double>::min() : 0.0;
  return doctest::Approx(expected).epsilon(tolerance).scale(scale);
}

/// An absolute tolerance, in the units of the compared quantity: accepts a when
/// |a - expected| <= absolute_tolerance (NaN never passes).
struct Within {
  double expected;
  double absolute_tolerance;
};

inline Within within(double expected, double absolute_tolerance) {
  return {expected, absolute_tolerance};
}

inline bool operator==(double actual, const Within& w) {
  return std::abs(actual - w.expected) <= w.absolute_tolerance;
}
inline bool operator==(const Within& w, double actual) { return actual == w; }
inline bool operator!=(double actual, const Within& w) { return !(actual == w); }
inline bool operator!=(const Within& w, double actual) { return !(actual == w); }

/// How doctest prints a failed check: "expected +- tolerance", at full precision.
inline std::ostream& operator<<(std::ostream& os, const Within& w) {
  const std::streamsize precision = os.precision(std::numeric_limits<double>::max_digits10);
  os << w.expected << " +- " << w.absolute_tolerance;
  os.precision(precision);
  return os;
}

}  // namespace mrfluid::test
