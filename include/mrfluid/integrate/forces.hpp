#pragma once
/// \file forces.hpp
/// The compile-time force set: `Forces<ContactLaw, Walls, Drag, ...>` holds one object of each
/// policy by value; the Simulation visits them with fold expressions, so there is no virtual call
/// and a policy that a scene leaves out is not compiled at all.

#include "mrfluid/core/concepts.hpp"

#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

namespace mrfluid {

namespace detail {

/// Compile-time checks with messages that name what a policy lacks.
template <class P>
constexpr bool check_policy() {
  if constexpr (requires { &P::pair_force; }) {
    static_assert(requires(const P& p, const Particles& ps) { p.interaction_gap(ps); },
                  "mrfluid: a pair policy must declare `double interaction_gap(const Particles&) "
                  "const`, the surface gap [m] beyond which its force is zero (0 for contact); "
                  "see docs/concepts.md, 'Pair force'");
    static_assert(PairForce<P>,
                  "mrfluid: pair_force has the wrong signature; expected `PairResult "
                  "pair_force(const PairKinematics&, const StepContext&) const`, or with a "
                  "`pair_state_type`, `PairResult pair_force(const PairKinematics&, "
                  "pair_state_type&, const StepContext&) const`; see docs/concepts.md");
  }
  if constexpr (requires { &P::body_force; }) {
    static_assert(BodyForce<P>,
                  "mrfluid: body_force has the wrong signature; expected `BodyResult "
                  "body_force(const Particles&, Index, const StepContext&) const`, or with a "
                  "`particle_state_type`, `BodyResult body_force(const Particles&, Index, "
                  "particle_state_type&, const StepContext&) const`; see docs/concepts.md");
  }
  if constexpr (depends_on_radius_only_v<P>) {
    static_assert(ProvidesCoefficientInputs<P>,
                  "mrfluid: a policy that declares depends_on_radius_only must provide "
                  "`coefficient_inputs() const`, an equality-comparable value of every parameter "
                  "its linear_drag and added_mass read besides the radius (the Simulation "
                  "recomputes them when it changes); see docs/concepts.md, 'Other hooks'");
  }
  static_assert(ForcePolicy<P>,
                "mrfluid: this type is not a force policy: it provides none of pair_force, "
                "body_force, compute_field, linear_drag or added_mass with the signatures of "
                "docs/concepts.md");
  return true;
}

}  // namespace detail

template <class... Policies>
class Forces {
  static_assert((detail::check_policy<Policies>() && ...));

 public:
  static constexpr std::size_t size = sizeof...(Policies);

  Forces()
    requires(std::is_default_constructible_v<Policies> && ...)
  = default;
  explicit Forces(Policies... policies) : policies_(std::move(policies)...) {}

  template <std::size_t I>
  [[nodiscard]] auto& get() noexcept { return std::get<I>(policies_); }
  template <std::size_t I>
  [[nodiscard]] const auto& get() const noexcept { return std::get<I>(policies_); }
  template <class P>
  [[nodiscard]] P& get() noexcept { return std::get<P>(policies_); }
  template <class P>
  [[nodiscard]] const P& get() const noexcept { return std::get<P>(policies_); }

  /// Calls f(policy, index_constant) for every policy, in order.
  template <class F>
  void for_each(F&& f) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (f(std::get<I>(policies_), std::integral_constant<std::size_t, I>{}), ...);
    }(std::index_sequence_for<Policies...>{});
  }
  template <class F>
  void for_each(F&& f) const {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (f(std::get<I>(policies_), std::integral_constant<std::size_t, I>{}), ...);
    }(std::index_sequence_for<Policies...>{});
  }

  static constexpr bool any_pair = (PairForce<Policies> || ...);
  static constexpr bool any_body = (BodyForce<Policies> || ...);
  static constexpr bool any_field = (FieldForce<Policies> || ...);
  static constexpr bool any_linear_drag = (ProvidesLinearDrag<Policies> || ...);
  static constexpr std::size_t linear_drag_count = (std::size_t{ProvidesLinearDrag<Policies>} + ... + 0);
  static constexpr bool any_added_mass = (ProvidesAddedMass<Policies> || ...);
  /// Every linear drag (every added mass) of the set depends on the radius only
  /// (depends_on_radius_only_v): the Simulation computes it once, not at every evaluation.
  static constexpr bool linear_drag_depends_on_radius_only =
      ((!ProvidesLinearDrag<Policies> || depends_on_radius_only_v<Policies>) && ...);
  static constexpr bool added_mass_depends_on_radius_only =
      ((!ProvidesAddedMass<Policies> || depends_on_radius_only_v<Policies>) && ...);

  using tuple_type = std::tuple<Policies...>;

 private:
  std::tuple<Policies...> policies_;
};

/// Deduction: `Forces{LinearSpringDashpot{...}, PlaneWalls{...}}`.
template <class... Policies>
Forces(Policies...) -> Forces<Policies...>;

}  // namespace mrfluid
