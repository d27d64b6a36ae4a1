#pragma once
/// \file diagnostics.hpp
/// How kernels report problems without throwing, allocating or printing.
///
/// A kernel that meets a problem (an overlap beyond a threshold, a non-finite value, a particle
/// behind a wall) calls `FlagBuffer::raise` with a static description, the ids involved and a
/// value. After the pass, the loop (integrate/simulation.hpp) turns error flags into a
/// SimulationError and hands warning flags to the user's WarningSink, if one is set. Nothing in
/// the library prints.

#include "mrfluid/core/types.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <sstream>
#include <string>

namespace mrfluid {

enum class Severity : std::uint8_t { warning, error };

/// One problem found by a kernel. `cause` must point to a string literal.
struct Flag {
  const char* cause = "";
  ParticleId id_i = -1;  ///< first particle involved, -1 if none
  ParticleId id_j = -1;  ///< second particle involved, -1 if none
  double value = 0.0;    ///< the offending value, in the unit `cause` states
  Severity severity = Severity::warning;
};

/// A fixed-capacity buffer of flags, written by kernels during a pass. Raising never allocates;
/// flags past the capacity are counted but not kept. The most severe flag is always kept.
class FlagBuffer {
 public:
  static constexpr std::size_t capacity = 16;

  void raise(const Flag& flag) noexcept {
    if (flag.severity == Severity::error) ++errors_;
    if (count_ < capacity) {
      flags_[count_++] = flag;
    } else {
      ++dropped_;
      if (flag.severity == Severity::error) flags_[capacity - 1] = flag;  // never lose an error
    }
  }
  void clear() noexcept { count_ = dropped_ = errors_ = 0; }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] std::size_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] bool has_error() const noexcept { return errors_ > 0; }
  [[nodiscard]] const Flag& operator[](std::size_t k) const noexcept { return flags_[k]; }

 private:
  std::array<Flag, capacity> flags_{};
  std::size_t count_ = 0;
  std::size_t dropped_ = 0;
  std::size_t errors_ = 0;
};

/// A warning handed to the user's sink: the step it happened at and a readable message.
struct Warning {
  std::uint64_t step = 0;
  double time_s = 0.0;
  std::string message;
};

/// Where warnings go. Called after a pass, never inside a kernel. Empty: warnings are dropped.
using WarningSink = std::function<void(const Warning&)>;

/// A readable sentence for a flag: "step 12 (t = 1.2e-06 s): <cause> = <value> (particles 3, 7)".
inline std::string describe(const Flag& flag, std::uint64_t step, double time_s) {
  std::ostringstream s;
  s.precision(6);
  s << "step " << step << " (t = " << time_s << " s): " << flag.cause << " = " << flag.value;
  if (flag.id_i >= 0 && flag.id_j >= 0) {
    s << " (particles " << flag.id_i << ", " << flag.id_j << ")";
  } else if (flag.id_i >= 0) {
    s << " (particle " << flag.id_i << ")";
  }
  return s.str();
}

}  // namespace mrfluid
