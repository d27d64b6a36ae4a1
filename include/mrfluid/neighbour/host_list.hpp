#pragma once
/// \file host_list.hpp
/// Using a host simulator's own neighbour list.
///
/// Two roads. (1) Specialise `neighbour::search_traits<HostList>` (search.hpp) for the host's own
/// type; the Simulation then holds a HostList and calls only these three functions:
///
/// | expression                                   | type                   | the host must |
/// |----------------------------------------------|------------------------|---------------|
/// | `search_traits<H>::update(h, particles, domain, gap_m)` | bool | make its list cover every pair with \|r_ij\| < R_i + R_j + gap_m (minimum image), and return true when the list changed since the last call (false lets the Simulation keep its pair slots) |
/// | `search_traits<H>::pairs(h)`                 | std::span<const Pair>  | give those pairs as storage indices, each unordered pair once, i != j; extra pairs beyond the range are allowed; the span stays valid until the next update |
/// | `search_traits<H>::invalidate(h)`            | void                   | rebuild (or report a change) at the next update: particles were reordered, added or restored from a checkpoint |
///
///   namespace mrfluid::neighbour {
///   template <>
///   struct search_traits<host::NeighbourTable> {
///     static bool update(host::NeighbourTable& t, const Particles& p, const Domain& d, double gap_m) {
///       const bool changed = t.refresh(p.position(), p.radius(), gap_m);  // the host's own build
///       if (changed) {                                  // copy into mrfluid's pair type
///         t.mrfluid_pairs.clear();
///         for (const auto& c : t.contacts) t.mrfluid_pairs.push_back({c.first, c.second});
///       }
///       return changed;
///     }
///     static std::span<const Pair> pairs(const host::NeighbourTable& t) { return t.mrfluid_pairs; }
///     static void invalidate(host::NeighbourTable& t) { t.force_rebuild = true; }
///   };
///   }  // namespace mrfluid::neighbour
///   static_assert(mrfluid::neighbour::NeighbourSearch<host::NeighbourTable>);
///
/// tests/neighbour/test_host_list.cpp runs such a type through a Simulation.
///
/// (2) Without writing traits: keep an `ExternalPairs` (a span of the host's pairs, already in
/// mrfluid's Pair type, and a `changed` flag) and hand the Simulation an `ExternalList` that
/// points at it. Before each step the host sets `pairs` and, when the list changed, `changed =
/// true`; ExternalList reports the change once and clears the flag. `covered_gap_m` states the
/// range the host's list covers; an update that needs more throws InvalidArgument instead of
/// silently missing pairs. The host owns the pair storage: it must outlive the ExternalList's
/// use, and must not move while the Simulation runs a step.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/neighbour/search.hpp"

#include <limits>
#include <span>
#include <string>

namespace mrfluid::neighbour {

/// What a host simulator hands mrfluid each step.
struct ExternalPairs {
  std::span<const Pair> pairs;  ///< candidate pairs by storage index, each once, i != j
  bool changed = true;          ///< set by the host when `pairs` changed; cleared by ExternalList
  /// The surface gap [m] the host's list covers (pairs within R_i + R_j + covered_gap_m).
  double covered_gap_m = std::numeric_limits<double>::infinity();
};

class ExternalList {
 public:
  /// Reads `source` at every update; `source` must outlive this object's use.
  explicit ExternalList(ExternalPairs& source) noexcept : source_(&source) {}

  /// True when the host's list changed since the last update (or after invalidate). Checks the
  /// range and, on a change, that every index is a distinct particle slot.
  bool update(const Particles& p, const Domain& /*d*/, double gap_m) {
    required_gap_m_ = gap_m;
    if (gap_m > source_->covered_gap_m) {
      throw InvalidArgument("ExternalPairs::covered_gap_m",
                            detail::format_value(source_->covered_gap_m),
                            ">= the gap the force set needs, " + detail::format_value(gap_m) +
                                " m (the host's list is too short)");
    }
    const bool changed = source_->changed || stale_;
    if (changed) {
      for (const Pair& pair : source_->pairs) {
        if (pair.i >= p.size() || pair.j >= p.size() || pair.i == pair.j) {
          throw InvalidArgument("ExternalPairs::pairs entry",
                                "(" + std::to_string(pair.i) + ", " + std::to_string(pair.j) + ")",
                                "two distinct storage indices below the particle count " +
                                    std::to_string(p.size()));
        }
      }
      source_->changed = false;
      stale_ = false;
    }
    return changed;
  }
  [[nodiscard]] std::span<const Pair> pairs() const noexcept { return source_->pairs; }
  /// The next update reports a change even if the host did not flag one.
  void invalidate() noexcept { stale_ = true; }

  /// The gap [m] the last update asked for: the host's list must cover it.
  [[nodiscard]] double required_gap_m() const noexcept { return required_gap_m_; }

 private:
  ExternalPairs* source_;
  bool stale_ = true;
  double required_gap_m_ = 0.0;
};

static_assert(NeighbourSearch<ExternalList>);

}  // namespace mrfluid::neighbour
