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
/// The default traits forward to members `update`, `pairs` and `invalidate`.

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

}  // namespace mrfluid::neighbour
