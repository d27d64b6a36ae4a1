#pragma once
/// \file observer.hpp
/// What observers see, and `every(n, f)` to call one every n steps.
///
/// An observer is any callable taking `const Snapshot&`. It receives the particle state and the
/// current candidate pairs with their pair forces, so analysis code needs no neighbour or contact
/// header. Simulation::run calls plain callables after every step and `every(n, f)` after every
/// n-th step; both are also called once on the initial state when a run starts at step 0.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/energy.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/integrate/pair_store.hpp"

#include <cstdint>
#include <span>
#include <utility>

namespace mrfluid {

struct Snapshot {
  const Particles& particles;
  const Domain& domain;
  std::span<const PairRecord> pairs;  ///< candidate pairs; filter by distance as needed
  std::uint64_t step;
  double time_s;
  const EnergyLedger& energy;
};

template <class F>
struct Every {
  std::uint64_t interval;
  F observer;
};

/// Wraps an observer so that it is called every `interval` steps (interval >= 1).
template <class F>
Every<std::decay_t<F>> every(std::uint64_t interval, F&& observer) {
  if (interval == 0) {
    throw InvalidArgument("every(interval)", "0", "an integer >= 1 (steps between calls)");
  }
  return {interval, std::forward<F>(observer)};
}

namespace detail {
template <class T>
struct is_every : std::false_type {};
template <class F>
struct is_every<Every<F>> : std::true_type {};

template <class O>
void notify(O& observer, const Snapshot& s) {
  if constexpr (is_every<std::decay_t<O>>::value) {
    if (s.step % observer.interval == 0) observer.observer(s);
  } else {
    observer(s);
  }
}
}  // namespace detail

}  // namespace mrfluid
