#pragma once
/// \file types.hpp
/// Scalar and vector types of mrfluid. Every quantity is SI; names or comments state the unit.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

/// Promises the compiler that a pointer is the only way to the memory it points at (hot loops
/// over flat arrays). g++, clang++ and MSVC all spell it __restrict.
#define MRFLUID_RESTRICT __restrict

namespace mrfluid {

using Scalar = double;
using Vec3 = Eigen::Matrix<double, 3, 1>;     ///< a 3-vector in SI units (position [m], force [N], ...)
using Mat3 = Eigen::Matrix<double, 3, 3>;     ///< a 3x3 tensor (field gradient [A/m^2], stress [Pa], ...)
using Index = std::size_t;                    ///< a storage slot; may change when particles are reordered
using ParticleId = std::int64_t;              ///< a permanent particle identity
using ImageCount = Eigen::Matrix<std::int32_t, 3, 1>;  ///< periodic boxes crossed, per axis

/// Axis names for readability: `x[axis::z]`.
namespace axis {
inline constexpr int x = 0;
inline constexpr int y = 1;
inline constexpr int z = 2;
}  // namespace axis

/// True when every component of v is finite. Inline bit tests, where Eigen's allFinite()
/// (v - v == v - v) goes through an unroller that the compiler leaves as a call per vector: the
/// per-step finiteness checks of every particle were 15% of a contact-only step with it.
[[nodiscard]] inline bool is_finite(const Vec3& v) noexcept {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

/// The doubles of a contiguous range of Vec3 (x, y, z of each in turn) for an Eigen::Map; null
/// for an empty range, where `data()->data()` would dereference a null pointer.
template <class ContiguousVec3Range>
[[nodiscard]] auto flat_data(ContiguousVec3Range& range) noexcept -> decltype(range.data()->data()) {
  return range.empty() ? nullptr : range.data()->data();
}

/// True when every component of every vector in `range` is finite. A screen for the per-step
/// checks: x - x is 0 for a finite x and NaN otherwise, so a sum of them is 0 exactly when all
/// are finite. Eight independent partial sums, so that the loop vectorizes and no addition waits
/// on the one before; a caller looks for the culprit only when the screen fails.
[[nodiscard]] inline bool all_finite(std::span<const Vec3> range) noexcept {
  const double* x = flat_data(range);
  const std::size_t count = 3 * range.size();
  double partial[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  std::size_t k = 0;
  for (; k + 8 <= count; k += 8) {
    for (std::size_t j = 0; j < 8; ++j) partial[j] += x[k + j] - x[k + j];
  }
  for (; k < count; ++k) partial[0] += x[k] - x[k];
  const double sum = ((partial[0] + partial[1]) + (partial[2] + partial[3])) +
                     ((partial[4] + partial[5]) + (partial[6] + partial[7]));
  return sum == 0.0;
}

}  // namespace mrfluid
