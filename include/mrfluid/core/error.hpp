#pragma once
/// \file error.hpp
/// The exceptions mrfluid throws, and the validation helpers that build their messages.
///
/// Two kinds of failure: bad input (InvalidArgument, thrown when an object is constructed, naming
/// the parameter, its value and the valid range) and a run that cannot go on (SimulationError,
/// naming the step, the particles involved and the cause). Kernels never throw: they raise flags
/// (diagnostics.hpp) which the loop turns into these exceptions after the pass.

#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mrfluid {

/// Base of every exception mrfluid throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parameter outside its valid range.
class InvalidArgument : public Error {
 public:
  InvalidArgument(std::string_view parameter, std::string_view value, std::string_view valid_range)
      : Error(std::string(parameter) + " = " + std::string(value) + " is invalid: expected " +
              std::string(valid_range)),
        parameter_(parameter) {}
  /// The name of the offending parameter, as written in the message.
  [[nodiscard]] const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// A run that cannot continue: divergence, tunnelling, a solver that did not converge.
class SimulationError : public Error {
 public:
  SimulationError(std::uint64_t step, const std::string& what) : Error(what), step_(step) {}
  [[nodiscard]] std::uint64_t step() const noexcept { return step_; }

 private:
  std::uint64_t step_;
};

namespace detail {
inline std::string format_value(double value) {
  std::ostringstream s;
  s.precision(9);
  s << value;
  return s.str();
}
}  // namespace detail

/// Throws InvalidArgument unless `value` is finite.
inline void require_finite(std::string_view parameter, double value) {
  if (!std::isfinite(value)) {
    throw InvalidArgument(parameter, detail::format_value(value), "a finite number");
  }
}

/// Throws InvalidArgument unless `value` is finite and > 0.
inline void require_positive(std::string_view parameter, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InvalidArgument(parameter, detail::format_value(value), "a finite number > 0");
  }
}

/// Throws InvalidArgument unless `value` is finite and >= 0.
inline void require_non_negative(std::string_view parameter, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw InvalidArgument(parameter, detail::format_value(value), "a finite number >= 0");
  }
}

/// Throws InvalidArgument unless lo <= value <= hi.
inline void require_in_range(std::string_view parameter, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    throw InvalidArgument(parameter, detail::format_value(value),
                          "a number in [" + detail::format_value(lo) + ", " +
                              detail::format_value(hi) + "]");
  }
}

/// Throws InvalidArgument unless every component of a vector-like `v` is finite.
template <class Vector>
void require_finite_vector(std::string_view parameter, const Vector& v) {
  for (int k = 0; k < static_cast<int>(v.size()); ++k) {
    if (!std::isfinite(v[k])) {
      std::ostringstream s;
      s.precision(9);
      s << '(';
      for (int m = 0; m < static_cast<int>(v.size()); ++m) s << (m ? ", " : "") << v[m];
      s << ')';
      throw InvalidArgument(parameter, s.str(), "finite components");
    }
  }
}

}  // namespace mrfluid
