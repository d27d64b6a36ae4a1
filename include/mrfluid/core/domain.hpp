#pragma once
/// \file domain.hpp
/// The simulation box: bounds [m] and, per axis, periodic or bounded.
///
/// The paper's cell (§3.1) is a 0.1 mm cube, periodic in x and y, bounded by walls in z:
///   Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
/// Periodic axes use the minimum-image convention; a bounded axis only states the extent in
/// which particles must stay (walls themselves are force policies, contact/plane_walls.hpp).

#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"

#include <array>
#include <cmath>
#include <string>

namespace mrfluid {

class Domain {
 public:
  /// \param lo_m lower corner [m]; \param hi_m upper corner [m], hi > lo on every axis;
  /// \param periodic per axis (x, y, z).
  Domain(const Vec3& lo_m, const Vec3& hi_m, std::array<bool, 3> periodic)
      : lo_(lo_m), hi_(hi_m), periodic_(periodic) {
    require_finite_vector("Domain lower corner lo_m", lo_m);
    require_finite_vector("Domain upper corner hi_m", hi_m);
    for (int k = 0; k < 3; ++k) {
      if (!(hi_m[k] > lo_m[k])) {
        throw InvalidArgument("Domain hi_m[" + std::to_string(k) + "]",
                              detail::format_value(hi_m[k]),
                              "a value > lo_m[" + std::to_string(k) + "] = " +
                                  detail::format_value(lo_m[k]) + " (an empty or inverted box)");
      }
    }
    length_ = hi_ - lo_;
    inverse_length_ = length_.cwiseInverse();
  }

  [[nodiscard]] const Vec3& lo() const noexcept { return lo_; }        ///< [m]
  [[nodiscard]] const Vec3& hi() const noexcept { return hi_; }        ///< [m]
  [[nodiscard]] const Vec3& length() const noexcept { return length_; }  ///< [m]
  [[nodiscard]] bool periodic(int axis) const noexcept { return periodic_[static_cast<std::size_t>(axis)]; }
  [[nodiscard]] std::array<bool, 3> periodicity() const noexcept { return periodic_; }
  [[nodiscard]] double volume() const noexcept { return length_.prod(); }  ///< [m^3]

  /// The shortest periodic image of a separation vector [m]: each periodic component is brought
  /// into [-L/2, L/2].
  [[nodiscard, gnu::always_inline]] Vec3 minimum_image(Vec3 separation) const noexcept {
    for (int k = 0; k < 3; ++k) {
      // Most separations (neighbour candidates, per-step displacements) lie within half a box,
      // where nearbyint would give 0: that test is a compare, while nearbyint is a library call
      // without SSE4.1. The result is the same bit for bit either way.
      // The rare far case is out of line, so that this function inlines into the pair loops
      // (always: the compiler's own budget dropped it from the pair loop once the pair store
      // grew, and a sheared contact step ran 7% slower).
      const double boxes = separation[k] * inverse_length_[k];
      if (periodic_[static_cast<std::size_t>(k)] && !(std::abs(boxes) < 0.5)) {
        separation[k] = nearest_image_component(separation[k], boxes, k);
      }
    }
    return separation;
  }

  /// Brings a position back into [lo, hi) on periodic axes, counting the boxes crossed in
  /// `image`, so that unwrapped = wrapped + image * L stays continuous.
  void wrap(Vec3& position, ImageCount& image) const noexcept {
    for (int k = 0; k < 3; ++k) {
      if (!periodic_[static_cast<std::size_t>(k)]) continue;
      // Almost every position is still inside the box: a compare, where floor would be a
      // library call without SSE4.1 (the same result: floor of a value in [0, 1) is 0).
      const double boxes = (position[k] - lo_[k]) * inverse_length_[k];
      if (boxes >= 0.0 && boxes < 1.0) continue;
      const double shift = std::floor(boxes);
      // A position that is not finite or absurdly far away (a diverging run) is left for the
      // caller's finiteness check rather than overflowing the image counter.
      if (!(std::abs(shift) < 1e9)) continue;
      if (shift != 0.0) {
        position[k] -= shift * length_[k];
        image[k] += static_cast<std::int32_t>(shift);
        if (position[k] >= hi_[k]) position[k] = lo_[k];  // round-off at the upper face
      }
    }
  }

  /// The continuous (unwrapped) position [m] of a wrapped position with its image counters.
  [[nodiscard]] Vec3 unwrap(const Vec3& position, const ImageCount& image) const noexcept {
    return position + image.cast<double>().cwiseProduct(length_);
  }

  /// True when `position` lies within [lo, hi] on every bounded (non-periodic) axis.
  [[nodiscard]] bool inside_bounded_extent(const Vec3& position) const noexcept {
    for (int k = 0; k < 3; ++k) {
      if (periodic_[static_cast<std::size_t>(k)]) continue;
      if (!(position[k] >= lo_[k] && position[k] <= hi_[k])) return false;
    }
    return true;
  }

 private:
  [[gnu::noinline]] double nearest_image_component(double separation, double boxes, int k) const noexcept {
    return separation - length_[k] * std::nearbyint(boxes);
  }

  Vec3 lo_;
  Vec3 hi_;
  std::array<bool, 3> periodic_;
  Vec3 length_;
  Vec3 inverse_length_;
};

}  // namespace mrfluid
