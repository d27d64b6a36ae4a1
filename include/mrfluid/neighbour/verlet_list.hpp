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
/// Streaming reference (`set_streaming_velocity_gradient`). Under an imposed homogeneous flow
/// with velocity gradient G (a Couette flow: G_xz = the shear rate) the particles stream with
/// it, and the plain rule rebuilds whenever the fastest of them has streamed half the skin,
/// although pairs within the list's range move apart only at G r_ij. With G set, and the time
/// passed to update, displacements are measured against the streaming: with A = G t, t the time
/// since the build, and c the domain's centre,
///   e_i = x_i(t) - x_i(0) - A (x_i(0) - c)      (minimum image on periodic axes).
/// A pair's separation is then (I + A) r_ij(0) + e_j - e_i for every periodic image, because A
/// maps the periodic lattice to zero (G has no column along a periodic axis: the flow does not
/// vary along it; refused otherwise). With |(I + A) r| >= (1 - |A|_F) |r| and |e_j - e_i| <= 2 E,
/// E = max |e_i - b| for any common b (here the centre of the box around some of the e_i at
/// the check before, which discounts a motion common to all particles, such as the flow's at
/// c), a pair outside the list, |r_ij(0)| >= R_i + R_j + gap_m + skin_m, is still outside the
/// range while
///   2 E + |A|_F (2 R_max + gap_m + skin_m) <= skin_m,
/// which is the plain rule for A = 0 and no common motion. The rule holds for any G: particles
/// that do not follow it only make the list rebuild sooner. It needs the time: `update` without
/// it applies the plain rule. The list also rebuilds before the streaming has carried a particle
/// half a period (which keeps the minimum images of the e_i exact).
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
#include <string>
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

  /// Brings the list up to date for range gap_m [m] >= 0 with the plain skin rule; true when it
  /// was rebuilt.
  bool update(const Particles& p, const Domain& d, double gap_m) {
    return update(p, d, gap_m, std::numeric_limits<double>::quiet_NaN());
  }

  /// The same at time time_s [s]: with a streaming velocity gradient set, displacements are
  /// measured against the streaming since the build (the rule above); a NaN time applies the
  /// plain rule.
  bool update(const Particles& p, const Domain& d, double gap_m, double time_s) {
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
    } else if (streaming_ && !std::isnan(time_s) && !std::isnan(build_time_s_)) {
      const double elapsed_s = time_s - build_time_s_;
      const double range_m = 2.0 * p.max_radius() + gap_m + skin_m_;
      const double allowed_m = 0.5 * (skin_m_ - std::abs(elapsed_s) * streaming_norm_1_s_ * range_m);
      if (!(allowed_m > 0.0) || !streamed_less_than_half_period(elapsed_s, d)) {
        reason = RebuildReason::displacement;
      } else {
        const double largest_sq = largest_peculiar_displacement_sq(x, d, elapsed_s);
        max_displacement_m_ = std::sqrt(largest_sq);
        if (!(largest_sq <= allowed_m * allowed_m)) reason = RebuildReason::displacement;
      }
    } else {
      const double largest_sq = largest_displacement_sq(x, d);
      max_displacement_m_ = std::sqrt(largest_sq);
      const double half_skin = 0.5 * skin_m_;
      if (largest_sq > half_skin * half_skin) reason = RebuildReason::displacement;
    }
    if (reason == RebuildReason::none) return false;
    if (streaming_) check_streaming(d);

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
    build_time_s_ = time_s;
    common_motion_m_ = Vec3::Zero();
    if (streaming_) set_streaming_velocities();
    ++rebuild_count_;
    last_rebuild_update_ = update_count_;
    last_reason_ = reason;
    return true;
  }

  /// Measures displacements against the homogeneous flow u(x) = G x, G = `velocity_gradient_1_s`
  /// [1/s] (G(a, b) = du_a/dx_b; a Couette flow's `velocity_gradient`). Finite; zero in the
  /// columns of periodic axes (checked at the next build). Zero: the plain rule. The list is
  /// rebuilt at the next update.
  void set_streaming_velocity_gradient(const Mat3& velocity_gradient_1_s) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        require_finite("VerletList streaming velocity_gradient_1_s(" + std::to_string(a) + ", " + std::to_string(b) +
                           ") [1/s]",
                       velocity_gradient_1_s(a, b));
      }
    }
    streaming_gradient_1_s_ = velocity_gradient_1_s;
    streaming_norm_1_s_ = velocity_gradient_1_s.norm();  // Frobenius: >= the spectral norm
    streaming_ = streaming_norm_1_s_ > 0.0;
    built_ = false;
  }
  [[nodiscard]] const Mat3& streaming_velocity_gradient_1_s() const noexcept { return streaming_gradient_1_s_; }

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
    out.write(streaming_gradient_1_s_);
    out.write(build_time_s_);
    out.write(common_motion_m_);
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
    Mat3 saved_gradient_1_s = Mat3::Zero();
    in.read(saved_gradient_1_s);
    in.read(build_time_s_);
    in.read(common_motion_m_);
    if (std::not_equal_to<>{}(saved_skin_m, skin_m_)) built_ = false;  // exact: a list for another skin
    if (saved_gradient_1_s != streaming_gradient_1_s_) built_ = false;  // measured against another flow
    if (built_ && streaming_) set_streaming_velocities();
  }

 private:
  /// The largest squared displacement [m^2] since the build. Both positions lie in the box, so
  /// on a periodic axis a component's shortest image has magnitude min(|dx|, L - |dx|), the
  /// minimum image without its division or branch (for positions outside the box it can only
  /// overestimate, i.e. rebuild early); four partial maxima (selects), so that no maximum waits
  /// on the one before. g++ 12 keeps the loop scalar (a floating-point maximum vectorizes only
  /// under -ffinite-math-only -fno-signed-zeros; benchmarks/vectorization_report.py); an `omp
  /// simd` max reduction that it does vectorize measured no faster (docs/performance.md,
  /// "Vectorization").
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

  /// G (x_build - c) per particle, flat [m/s], and the largest of each component's magnitude.
  void set_streaming_velocities() {
    const Vec3 centre = 0.5 * (lo_m_ + hi_m_);
    streaming_velocity_.resize(3 * reference_.size());
    streaming_speed_max_m_s_ = Vec3::Zero();
    for (std::size_t i = 0; i < reference_.size(); ++i) {
      const Vec3 u = streaming_gradient_1_s_ * (reference_[i] - centre);
      for (int k = 0; k < 3; ++k) {
        streaming_velocity_[3 * i + static_cast<std::size_t>(k)] = u[k];
        streaming_speed_max_m_s_[k] = std::max(streaming_speed_max_m_s_[k], std::abs(u[k]));
      }
    }
  }

  /// Whether the streaming has carried every particle less than half a period along each
  /// periodic axis, so that a component of e lies within 1.5 periods and one select gives its
  /// minimum image.
  bool streamed_less_than_half_period(double elapsed_s, const Domain& d) const noexcept {
    for (int k = 0; k < 3; ++k) {
      if (d.periodic(k) && !(std::abs(elapsed_s) * streaming_speed_max_m_s_[k] < 0.5 * d.length()[k])) return false;
    }
    return true;
  }

  /// E^2 [m^2] of the rule above, max |e_i - b|^2 with e_i = x - x_build - t G (x_build - c) and
  /// b the centre of the box around every fourth e_i at the check before (zero after a build);
  /// sets b for the next check.
  double largest_peculiar_displacement_sq(std::span<const Vec3> x, const Domain& d, double elapsed_s) noexcept {
    const double* now = flat_data(x);
    const double* then = flat_data(reference_);
    const double* streamed = streaming_velocity_.data();
    double period[3], half_period[3];
    const double b[3] = {common_motion_m_[0], common_motion_m_[1], common_motion_m_[2]};
    for (int k = 0; k < 3; ++k) {
      period[k] = d.periodic(k) ? d.length()[k] : 0.0;
      half_period[k] = d.periodic(k) ? 0.5 * d.length()[k] : std::numeric_limits<double>::infinity();
    }
    auto peculiar = [&](std::size_t i, std::size_t k) {
      const double e = now[3 * i + k] - then[3 * i + k] - elapsed_s * streamed[3 * i + k];
      const double wrapped = e > half_period[k] ? e - period[k] : e;
      return wrapped < -half_period[k] ? wrapped + period[k] : wrapped;
    };
    const std::size_t n = x.size();
    double largest = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e0 = peculiar(i, 0) - b[0], e1 = peculiar(i, 1) - b[1], e2 = peculiar(i, 2) - b[2];
      const double sq = e0 * e0 + e1 * e1 + e2 * e2;
      largest = sq > largest ? sq : largest;
    }
    // b for the next check: only needs to be close to the common motion, not exact.
    double low[3] = {b[0], b[1], b[2]}, high[3] = {b[0], b[1], b[2]};
    for (std::size_t i = 0; i < n; i += 4) {
      for (std::size_t k = 0; k < 3; ++k) {
        const double e = peculiar(i, k);
        low[k] = e < low[k] ? e : low[k];
        high[k] = e > high[k] ? e : high[k];
      }
    }
    for (int k = 0; k < 3; ++k) common_motion_m_[k] = 0.5 * (low[k] + high[k]);
    return largest;  // a NaN position compares false; it is the finiteness check's to report
  }

  /// The streaming must not vary along a periodic axis, or its images would not stream alike.
  void check_streaming(const Domain& d) const {
    for (int b = 0; b < 3; ++b) {
      if (!d.periodic(b)) continue;
      for (int a = 0; a < 3; ++a) {
        if (streaming_gradient_1_s_(a, b) != 0.0) {
          throw InvalidArgument("VerletList streaming velocity_gradient_1_s(" + std::to_string(a) + ", " +
                                    std::to_string(b) + ") [1/s]",
                                detail::format_value(streaming_gradient_1_s_(a, b)),
                                "0: axis " + std::to_string(b) +
                                    " is periodic, and the streaming may not vary along a periodic axis");
        }
      }
    }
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
  Mat3 streaming_gradient_1_s_ = Mat3::Zero();  ///< G of the streaming reference [1/s]
  double streaming_norm_1_s_ = 0.0;             ///< |G|_F [1/s]
  bool streaming_ = false;                      ///< G != 0
  std::vector<double> streaming_velocity_;      ///< G (x_build - c), flat [m/s] (derived)
  Vec3 streaming_speed_max_m_s_ = Vec3::Zero(); ///< its largest magnitude per axis [m/s] (derived)
  Vec3 common_motion_m_ = Vec3::Zero();         ///< b of the rule [m]
  double build_time_s_ = std::numeric_limits<double>::quiet_NaN();  ///< time of the last build [s]; NaN: unknown
};

static_assert(NeighbourSearch<VerletList<>>);
static_assert(Serializable<VerletList<>>);

}  // namespace mrfluid::neighbour
