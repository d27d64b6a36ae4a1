#pragma once
/// \file verlet_list.hpp
/// A Verlet list with a skin: the candidate pairs are built once for the enlarged range
/// gap_m + skin_m (by a Builder, linked cells by default) and reused until some particle has moved
/// more than half the skin since that build.
///
/// The skin rule: a pair outside the list was at |r_ij| >= R_i + R_j + gap_m + skin_m at the build.
/// While every particle has moved at most skin_m / 2 from its position at the build, the distance
/// of any pair has shrunk by at most skin_m, so it is still >= R_i + R_j + gap_m: every pair within
/// range is in the list, exactly once (the builder lists each pair once). Displacements are the
/// minimum image of (x - x_build) on periodic axes, so a wrap across the box is no displacement.
///
/// `update` rebuilds only when (a) the list was never built or was invalidated, (b) the particle
/// count, the gap or the domain changed, or (c) some particle moved more than skin_m / 2; it
/// returns true only when it rebuilt. The list, the reference positions and the counters are
/// saved and loaded (core/serialization.hpp), so a restarted run rebuilds at the same steps as an
/// uninterrupted one and gives bit-identical trajectories.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/neighbour/cell_list.hpp"
#include "mrfluid/neighbour/search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

namespace mrfluid::neighbour {

/// Why the last update rebuilt (diagnostics).
enum class RebuildReason : std::uint8_t {
  none,            ///< not rebuilt yet
  not_built,       ///< never built, or invalidated (particles reordered, added, restored)
  particle_count,  ///< the number of particles changed
  gap,             ///< the requested gap_m changed
  domain,          ///< the domain bounds or periodicity changed
  displacement,    ///< some particle moved more than skin_m / 2
};

template <class Builder = CellList>
  requires NeighbourSearch<Builder>
class VerletList {
 public:
  /// \param skin_m extra range [m] beyond the requested gap, > 0: the list is rebuilt once a
  /// particle has moved skin_m / 2. \param builder the search that builds the list.
  explicit VerletList(double skin_m, Builder builder = Builder{})
      : skin_m_(skin_m), builder_(std::move(builder)) {
    require_positive("VerletList skin_m", skin_m);
  }

  /// Brings the list up to date for range gap_m [m] >= 0; true when it was rebuilt.
  bool update(const Particles& p, const Domain& d, double gap_m) {
    require_non_negative("VerletList::update gap_m", gap_m);
    ++update_count_;
    const auto x = p.position();
    RebuildReason reason = RebuildReason::none;
    if (!built_) {
      reason = RebuildReason::not_built;
    } else if (p.size() != reference_.size()) {
      reason = RebuildReason::particle_count;
    } else if (std::not_equal_to<>{}(gap_m, gap_m_)) {  // exact: the list was built for gap_m_
      reason = RebuildReason::gap;
    } else if (d.lo() != lo_m_ || d.hi() != hi_m_ || d.periodicity() != periodic_) {
      reason = RebuildReason::domain;
    } else {
      const double largest_sq = largest_displacement_sq(x, d);
      max_displacement_m_ = std::sqrt(largest_sq);
      const double half_skin = 0.5 * skin_m_;
      if (largest_sq > half_skin * half_skin) reason = RebuildReason::displacement;
    }
    if (reason == RebuildReason::none) return false;

    search_traits<Builder>::update(builder_, p, d, gap_m + skin_m_);
    const auto built = search_traits<Builder>::pairs(std::as_const(builder_));
    pairs_.assign(built.begin(), built.end());
    reference_.assign(x.begin(), x.end());
    gap_m_ = gap_m;
    lo_m_ = d.lo();
    hi_m_ = d.hi();
    periodic_ = d.periodicity();
    built_ = true;
    max_displacement_m_ = 0.0;
    ++rebuild_count_;
    last_rebuild_update_ = update_count_;
    last_reason_ = reason;
    return true;
  }

  /// Every pair within R_i + R_j + gap_m exactly once, plus pairs within the skin.
  [[nodiscard]] std::span<const Pair> pairs() const noexcept { return pairs_; }
  /// Forces a rebuild at the next update.
  void invalidate() noexcept { built_ = false; }

  [[nodiscard]] double skin_m() const noexcept { return skin_m_; }
  [[nodiscard]] const Builder& builder() const noexcept { return builder_; }
  /// Rebuilds so far (checkpoints carry it).
  [[nodiscard]] std::uint64_t rebuild_count() const noexcept { return rebuild_count_; }
  /// Calls of update so far (checkpoints carry it); once per force evaluation in a Simulation.
  [[nodiscard]] std::uint64_t update_count() const noexcept { return update_count_; }
  /// The update call (1-based, as counted by update_count) that last rebuilt; 0 if none.
  [[nodiscard]] std::uint64_t last_rebuild_update() const noexcept { return last_rebuild_update_; }
  /// Why the last rebuild happened (none before the first).
  [[nodiscard]] RebuildReason last_rebuild_reason() const noexcept { return last_reason_; }
  /// The largest displacement since the last build [m], as measured at the last update that
  /// checked displacements (0 right after a rebuild).
  [[nodiscard]] double max_displacement_m() const noexcept { return max_displacement_m_; }

  /// Checkpoint hook: the list, the reference positions, the build's gap and domain, counters.
  void save(OutArchive& out) const {
    out.write(skin_m_);
    out.write(built_);
    out.write(gap_m_);
    out.write(lo_m_);
    out.write(hi_m_);
    out.write(periodic_);
    out.write(reference_);
    out.write(pairs_);
    out.write(rebuild_count_);
    out.write(update_count_);
    out.write(last_rebuild_update_);
    out.write(last_reason_);
    out.write(max_displacement_m_);
  }
  /// Restores what save wrote. A checkpoint written with another skin is read but not trusted:
  /// the list is rebuilt at the next update with this object's skin.
  void load(InArchive& in) {
    double saved_skin_m = 0.0;
    in.read(saved_skin_m);
    in.read(built_);
    in.read(gap_m_);
    in.read(lo_m_);
    in.read(hi_m_);
    in.read(periodic_);
    in.read(reference_);
    in.read(pairs_);
    in.read(rebuild_count_);
    in.read(update_count_);
    in.read(last_rebuild_update_);
    in.read(last_reason_);
    in.read(max_displacement_m_);
    if (std::not_equal_to<>{}(saved_skin_m, skin_m_)) built_ = false;  // exact: a list for another skin
  }

 private:
  /// The largest squared displacement [m^2] since the build. Both positions lie in the box, so
  /// on a periodic axis a component's shortest image has magnitude min(|dx|, L - |dx|), the
  /// minimum image without its division or branch (for positions outside the box it can only
  /// overestimate, i.e. rebuild early); four partial maxima (selects), so that the loop
  /// vectorizes.
  double largest_displacement_sq(std::span<const Vec3> x, const Domain& d) const noexcept {
    const double* now = flat_data(x);
    const double* then = flat_data(reference_);
    double period[3];
    for (int k = 0; k < 3; ++k) {
      period[k] = d.periodic(k) ? d.length()[k] : std::numeric_limits<double>::infinity();
    }
    auto displacement_sq = [&](std::size_t i) {
      double sq = 0.0;
      for (std::size_t k = 0; k < 3; ++k) {
        double a = std::abs(now[3 * i + k] - then[3 * i + k]);
        const double other = period[k] - a;
        a = other < a ? other : a;
        sq += a * a;
      }
      return sq;
    };
    double largest[4] = {0.0, 0.0, 0.0, 0.0};
    std::size_t i = 0;
    for (; i + 4 <= x.size(); i += 4) {
      for (std::size_t j = 0; j < 4; ++j) {
        const double sq = displacement_sq(i + j);
        largest[j] = sq > largest[j] ? sq : largest[j];
      }
    }
    for (; i < x.size(); ++i) {
      const double sq = displacement_sq(i);
      largest[0] = sq > largest[0] ? sq : largest[0];
    }
    // A NaN position compares false everywhere above; it is the finiteness check's to report.
    return std::max(std::max(largest[0], largest[1]), std::max(largest[2], largest[3]));
  }

  double skin_m_;
  Builder builder_;
  bool built_ = false;
  double gap_m_ = 0.0;                 ///< gap of the last build [m]
  Vec3 lo_m_ = Vec3::Zero();           ///< domain of the last build [m]
  Vec3 hi_m_ = Vec3::Zero();
  std::array<bool, 3> periodic_{};
  std::vector<Vec3> reference_;        ///< positions at the last build [m]
  std::vector<Pair> pairs_;
  std::uint64_t rebuild_count_ = 0;
  std::uint64_t update_count_ = 0;
  std::uint64_t last_rebuild_update_ = 0;
  RebuildReason last_reason_ = RebuildReason::none;
  double max_displacement_m_ = 0.0;
};

static_assert(NeighbourSearch<VerletList<>>);
static_assert(Serializable<VerletList<>>);

}  // namespace mrfluid::neighbour
