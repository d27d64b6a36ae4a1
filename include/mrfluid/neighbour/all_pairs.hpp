#pragma once
/// \file all_pairs.hpp
/// The O(N^2) reference search: tests every pair, every step. Exact by construction; the other
/// searches are tested against it.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/neighbour/search.hpp"

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace mrfluid::neighbour {

class AllPairs {
 public:
  /// Rebuilds the list of pairs within R_i + R_j + gap_m (gap_m [m] >= 0). Always returns true.
  bool update(const Particles& p, const Domain& d, double gap_m) {
    require_non_negative("AllPairs::update gap_m", gap_m);
    if (p.size() >= std::numeric_limits<std::uint32_t>::max()) {
      throw InvalidArgument("AllPairs particle count", std::to_string(p.size()),
                            "fewer than 2^32 - 1 particles (pairs are stored as 32-bit indices)");
    }
    pairs_.clear();
    const auto x = p.position();
    const auto r = p.radius();
    for (Index i = 0; i < p.size(); ++i) {
      for (Index j = i + 1; j < p.size(); ++j) {
        const double reach = r[i] + r[j] + gap_m;
        if (d.minimum_image(x[j] - x[i]).squaredNorm() < reach * reach) {
          pairs_.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
        }
      }
    }
    return true;
  }
  [[nodiscard]] std::span<const Pair> pairs() const noexcept { return pairs_; }
  void invalidate() noexcept {}

 private:
  std::vector<Pair> pairs_;
};

static_assert(NeighbourSearch<AllPairs>);

}  // namespace mrfluid::neighbour
