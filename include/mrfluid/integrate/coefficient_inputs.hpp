#pragma once
/// \file coefficient_inputs.hpp
/// What the Simulation remembers of the drag and added-mass policies that depend on the radius
/// only (core/concepts.hpp, depends_on_radius_only_v): the coefficient_inputs() each of them had
/// when the drag and added mass were last computed. While every one still compares equal, the
/// Simulation skips those passes and its kick keeps its coefficients; a policy replaced through
/// forces(), even through a reference kept from long before, compares unequal and they are
/// recomputed at the next evaluation.

#include "mrfluid/core/concepts.hpp"

#include <cstddef>
#include <optional>
#include <tuple>
#include <type_traits>
#include <utility>

namespace mrfluid::detail {

/// One policy's remembered inputs; nothing for a policy that does not depend on the radius only.
template <class P, bool = depends_on_radius_only_v<P>>
struct RememberedInputs {
  [[nodiscard]] bool unchanged(const P&) const noexcept { return true; }
  void remember(const P&) noexcept {}
};

template <class P>
struct RememberedInputs<P, true> {
  using Inputs = std::decay_t<decltype(std::declval<const P&>().coefficient_inputs())>;
  std::optional<Inputs> inputs;
  [[nodiscard]] bool unchanged(const P& p) const { return inputs.has_value() && *inputs == p.coefficient_inputs(); }
  void remember(const P& p) { inputs = p.coefficient_inputs(); }
};

/// The remembered inputs of a whole force set, by position.
template <class... Policies>
class CoefficientInputs {
 public:
  /// Whether every policy's inputs are those of the last remember() (false before the first).
  template <class ForceSet>
  [[nodiscard]] bool unchanged(const ForceSet& forces) const {
    bool same = true;
    forces.for_each([&](const auto& p, auto index) { same = same && std::get<decltype(index)::value>(slots_).unchanged(p); });
    return same;
  }
  template <class ForceSet>
  void remember(const ForceSet& forces) {
    forces.for_each([&](const auto& p, auto index) { std::get<decltype(index)::value>(slots_).remember(p); });
  }

 private:
  std::tuple<RememberedInputs<Policies>...> slots_;
};

}  // namespace mrfluid::detail
