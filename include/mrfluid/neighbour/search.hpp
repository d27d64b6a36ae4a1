#pragma once
/// \file search.hpp
/// The neighbour-search concept, behind a traits class so that a host simulator can plug in its
/// own list (specialise `neighbour::search_traits<HostList>`).
///
/// | expression                                   | type                   | meaning |
/// |----------------------------------------------|------------------------|---------|
/// | `search_traits<S>::update(s, particles, domain, gap_m)` | bool | bring the candidate list up to date for surface gaps below gap_m; true when it was rebuilt (pair slots changed) |
/// | `search_traits<S>::pairs(s)`                 | std::span<const Pair>  | the candidates: every pair with \|r_ij\| < R_i + R_j + gap_m (minimum image) appears exactly once, with i != j; extra pairs beyond the range are allowed |
/// | `search_traits<S>::invalidate(s)`            | void                   | force a rebuild at the next update (particles were reordered or added) |
///
/// The default traits forward to members `update`, `pairs` and `invalidate`. Optionally a search
/// also takes the time: `search_traits<S>::update_at(s, particles, domain, gap_m, time_s)`,
/// forwarded to a member `update(particles, domain, gap_m, time_s)` where there is one
/// (VerletList measures displacements against a streaming flow with it). The Simulation calls
/// `update_search` below, which uses `update_at` where it exists and `update` otherwise.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/particles.hpp"

#include <concepts>
#include <cstdint>
#include <span>

namespace mrfluid::neighbour {

/// A candidate pair by storage index.
struct Pair {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  friend bool operator==(const Pair&, const Pair&) = default;
};

template <class S>
struct search_traits {
  // Constrained, so that a type without these members does not satisfy NeighbourSearch.
  static bool update(S& s, const Particles& p, const Domain& d, double gap_m)
    requires requires(S& t, const Particles& q, const Domain& e, double g) {
      { t.update(q, e, g) } -> std::same_as<bool>;
    }
  {
    return s.update(p, d, gap_m);
  }
  /// update at time time_s [s], for searches with a member that takes it.
  static bool update_at(S& s, const Particles& p, const Domain& d, double gap_m, double time_s)
    requires requires(S& t, const Particles& q, const Domain& e, double g) {
      { t.update(q, e, g, g) } -> std::same_as<bool>;
    }
  {
    return s.update(p, d, gap_m, time_s);
  }
  static std::span<const Pair> pairs(const S& s)
    requires requires(const S& t) {
      { t.pairs() } -> std::convertible_to<std::span<const Pair>>;
    }
  {
    return s.pairs();
  }
  static void invalidate(S& s)
    requires requires(S& t) { t.invalidate(); }
  {
    s.invalidate();
  }
};

template <class S>
concept NeighbourSearch = requires(S& s, const S& cs, const Particles& p, const Domain& d,
                                   double gap) {
  { search_traits<S>::update(s, p, d, gap) } -> std::same_as<bool>;
  { search_traits<S>::pairs(cs) } -> std::convertible_to<std::span<const Pair>>;
  search_traits<S>::invalidate(s);
};

/// Brings `s` up to date at time time_s [s]: search_traits<S>::update_at where S has it,
/// search_traits<S>::update otherwise.
template <NeighbourSearch S>
bool update_search(S& s, const Particles& p, const Domain& d, double gap_m, double time_s) {
  if constexpr (requires { { search_traits<S>::update_at(s, p, d, gap_m, time_s) } -> std::same_as<bool>; }) {
    return search_traits<S>::update_at(s, p, d, gap_m, time_s);
  } else {
    return search_traits<S>::update(s, p, d, gap_m);
  }
}

}  // namespace mrfluid::neighbour
