#pragma once
/// \file concepts.hpp
/// The force-policy concepts. docs/concepts.md gives them as tables of valid expressions.
///
/// A policy is a small class; it provides one or more of these capabilities, and the integrator
/// calls exactly the ones it provides (a missing capability costs nothing):
///
/// | capability        | expression (p: const P&, q: P&)                  | returns        |
/// |-------------------|--------------------------------------------------|----------------|
/// | pair force        | `p.interaction_gap(particles)` and               | double [m]     |
/// |                   | `p.pair_force(kinematics, ctx)` or, with a       | PairResult     |
/// |                   | `P::pair_state_type`, `p.pair_force(k, state, ctx)` |             |
/// | body force        | `p.body_force(particles, i, ctx)` or, with a     | BodyResult     |
/// |                   | `P::particle_state_type`, `p.body_force(particles, i, state, ctx)` | |
/// | field force       | `q.compute_field(particles, domain, ctx, out)`   | void           |
/// | linear drag       | `p.linear_drag(particles, i, ctx)`               | LinearDrag     |
/// | added mass        | `p.added_mass(particles, i)`                     | double [kg]    |
/// | stability limit   | `p.max_time_step(particles)`                     | double [s]     |
/// | end of step       | `q.end_step(particles, ctx)`, after the last kick | void          |
/// | time scale        | `P::time_scale`                                  | TimeScale      |
/// | checkpoint        | `p.save(out)`, `q.load(in)`                      | void           |
/// | reorder           | `q.reorder(order)`, after the particles were     | void           |
/// |                   | reordered (Simulation::reorder): new slot k holds the particle of |  |
/// |                   | slot order[k]; for caches indexed by slot         |                |

#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"

#include <concepts>
#include <span>
#include <type_traits>

namespace mrfluid {

template <class P>
concept HasPairState = requires { typename P::pair_state_type; };

template <class P>
concept HasParticleState = requires { typename P::particle_state_type; };

/// Short-range pair law. Per-pair state (contact history) is default-constructed when a pair
/// first enters the neighbour list, kept by the pair of ids across rebuilds, and reset to its
/// default when the pair leaves the policy's range.
template <class P>
concept PairForce =
    requires(const P& p, const Particles& particles) {
      { p.interaction_gap(particles) } -> std::convertible_to<double>;
    } &&
    ((HasPairState<P> && std::default_initializable<typename P::pair_state_type> &&
      requires(const P& p, const PairKinematics& k, typename P::pair_state_type& s,
               const StepContext& c) {
        { p.pair_force(k, s, c) } -> std::same_as<PairResult>;
      }) ||
     (!HasPairState<P> && requires(const P& p, const PairKinematics& k, const StepContext& c) {
       { p.pair_force(k, c) } -> std::same_as<PairResult>;
     }));

/// A pair policy with state may tell the pair pass when it can leave a pair alone without
/// reading its state (most candidate pairs of a contact scene are not touching):
/// `p.acts_on(k)`, whether the pair acts at this geometry (a contact: overlap > 0), and
/// `P::remembers(s)`, whether its state holds anything (a contact: touching). acts_on sees the
/// pair's geometry only (slots, ids, separation, distance, normal, overlap, radii, effective
/// radius): the velocities and the effective mass are filled in for the calls. The contract:
/// a state that does not remember is the default one, and for a default state and a pair it
/// does not act on, pair_force returns a zero PairResult, flags nothing and leaves the state
/// default. The pass keeps remembers(s) in the pair's record, so it then skips the call and
/// the state's bytes (docs/concepts.md, "Other hooks").
template <class P>
concept SkipsIdlePairs = HasPairState<P> && requires(const P& p, const PairKinematics& k,
                                                     const typename P::pair_state_type& s) {
  { p.acts_on(k) } -> std::same_as<bool>;
  { P::remembers(s) } -> std::same_as<bool>;
};

/// Per-particle law (drag, gravity, walls). Per-particle state is default-constructed per slot.
template <class P>
concept BodyForce =
    (HasParticleState<P> && std::default_initializable<typename P::particle_state_type> &&
     requires(const P& p, const Particles& ps, Index i, typename P::particle_state_type& s,
              const StepContext& c) {
       { p.body_force(ps, i, s, c) } -> std::same_as<BodyResult>;
     }) ||
    (!HasParticleState<P> && requires(const P& p, const Particles& ps, Index i, const StepContext& c) {
      { p.body_force(ps, i, c) } -> std::same_as<BodyResult>;
    });

/// Global law (magnetic): computes a collective quantity from all particles, then forces.
template <class P>
concept FieldForce = requires(P& p, const Particles& ps, const Domain& d, const StepContext& c,
                              FieldOutput& out) { p.compute_field(ps, d, c, out); };

template <class P>
concept ProvidesLinearDrag = requires(const P& p, const Particles& ps, Index i, const StepContext& c) {
  { p.linear_drag(ps, i, c) } -> std::same_as<LinearDrag>;
};

template <class P>
concept ProvidesAddedMass = requires(const P& p, const Particles& ps, Index i) {
  { p.added_mass(ps, i) } -> std::convertible_to<double>;
};

/// A policy that provides linear_drag or added_mass may declare
/// `static constexpr bool depends_on_radius_only = true`: what those hooks return for particle i
/// depends on i's radius and on `p.coefficient_inputs()` only, never on position, velocity,
/// time or step (Stokes drag in a still fluid, a sphere's added mass). coefficient_inputs()
/// returns, as an equality-comparable value, every parameter the hooks read besides the radius
/// (the FluidProperties, for the library's fluid policies). The Simulation then computes the
/// hooks once and again only when those inputs compare unequal to the ones it computed them
/// from (a policy replaced through forces()), after a reorder and after a restart; its kick
/// keeps its coefficients in between. Without the declaration they are recomputed at every
/// evaluation.
template <class P>
inline constexpr bool depends_on_radius_only_v = [] {
  if constexpr (requires { P::depends_on_radius_only; }) {
    return static_cast<bool>(P::depends_on_radius_only);
  } else {
    return false;
  }
}();

/// What a policy that depends on the radius only must also provide (see above).
template <class P>
concept ProvidesCoefficientInputs = requires(const P& p) {
  { p.coefficient_inputs() } -> std::equality_comparable;
};

template <class P>
concept LimitsTimeStep = requires(const P& p, const Particles& ps) {
  { p.max_time_step(ps) } -> std::convertible_to<double>;
};

template <class P>
concept HasEndStep = requires(P& p, const Particles& ps, const StepContext& c) { p.end_step(ps, c); };

/// A policy that keeps per-slot caches between evaluations and moves them with the particles
/// when a Simulation reorders them. A policy without the hook must not rely on slot order
/// between evaluations (or key its caches by particle id, as the magnetic policies do).
template <class P>
concept ReordersWithParticles = requires(P& p, std::span<const Index> order) { p.reorder(order); };

template <class P>
concept DeclaresTimeScale = requires {
  { P::time_scale } -> std::convertible_to<TimeScale>;
};

/// The time scale of a policy: what it declares, fast otherwise.
template <class P>
constexpr TimeScale time_scale_of() {
  if constexpr (DeclaresTimeScale<P>) {
    return P::time_scale;
  } else {
    return TimeScale::fast;
  }
}

/// Anything the integrator can use.
template <class P>
concept ForcePolicy = PairForce<P> || BodyForce<P> || FieldForce<P> || ProvidesLinearDrag<P> ||
                      ProvidesAddedMass<P>;

}  // namespace mrfluid
