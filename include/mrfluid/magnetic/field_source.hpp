#pragma once
/// \file field_source.hpp
/// Applied-field sources: the concept, a uniform field, and sums of sources.
///
/// A source is anything that gives the applied field H [A/m] and its gradient at a point. The
/// dipole models (fixed_induced_dipoles.hpp, mutual_dipoles.hpp) evaluate it at each particle's
/// wrapped position, once per force evaluation.
///
/// | expression             | type             | meaning                                          |
/// |------------------------|------------------|--------------------------------------------------|
/// | `s.H(x)`               | Vec3             | applied field H(x) [A/m]                          |
/// | `s.grad_H(x)`          | Mat3             | G(i, j) = dH_i / dx_j [A/m^2] (symmetric where curl H = 0) |
/// | `s.B(x)` (optional)    | Vec3             | flux density [T]; mu0 H where absent (outside matter) |
/// | `s.field_and_gradient(x)` (optional) | FieldAndGradient | both at once, sharing work   |
///
/// Superposition: `SourceSum<A, B, ...>` (fixed set, held by value) and `SourceList<S>` (a run-time
/// number of sources of one type, e.g. `CuboidMagnets`) add fields, gradients and B.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"

#include <concepts>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

/// The applied field and its gradient at one point.
struct FieldAndGradient {
  Vec3 H_A_m = Vec3::Zero();        ///< H [A/m]
  Mat3 grad_H_A_m2 = Mat3::Zero();  ///< G(i, j) = dH_i / dx_j [A/m^2]
};

template <class S>
concept FieldSource = requires(const S& s, const Vec3& x) {
  { s.H(x) } -> std::convertible_to<Vec3>;
  { s.grad_H(x) } -> std::convertible_to<Mat3>;
};

/// H and grad H of any source, through its combined evaluation where it has one.
template <FieldSource S>
[[nodiscard]] FieldAndGradient field_and_gradient(const S& source, const Vec3& x) {
  if constexpr (requires {
                  { source.field_and_gradient(x) } -> std::same_as<FieldAndGradient>;
                }) {
    return source.field_and_gradient(x);
  } else {
    return FieldAndGradient{source.H(x), source.grad_H(x)};
  }
}

/// B [T] of any source: its own B where it has one (magnets add J inside), mu0 H otherwise.
template <FieldSource S>
[[nodiscard]] Vec3 flux_density(const S& source, const Vec3& x) {
  if constexpr (requires {
                  { source.B(x) } -> std::convertible_to<Vec3>;
                }) {
    return source.B(x);
  } else {
    return constants::mu0 * source.H(x);
  }
}

/// A uniform applied field H0 [A/m] (e.g. the gap of an electromagnet, or the periodic stand-in
/// for the magnets' centre field). Gradient zero, so it exerts no force on an isolated sphere.
class UniformField {
 public:
  UniformField() = default;
  /// \param field_A_m H0 [A/m], finite.
  explicit UniformField(const Vec3& field_A_m) : field_A_m_(field_A_m) {
    require_finite_vector("UniformField field_A_m", field_A_m);
  }
  /// The uniform field of flux density B0 [T] in vacuum: H0 = B0 / mu0.
  [[nodiscard]] static UniformField from_flux_density(const Vec3& flux_density_T) {
    require_finite_vector("UniformField flux_density_T", flux_density_T);
    return UniformField(flux_density_T / constants::mu0);
  }

  [[nodiscard]] Vec3 H(const Vec3& /*x*/) const noexcept { return field_A_m_; }
  [[nodiscard]] Vec3 B(const Vec3& /*x*/) const noexcept { return constants::mu0 * field_A_m_; }
  [[nodiscard]] Mat3 grad_H(const Vec3& /*x*/) const noexcept { return Mat3::Zero(); }
  [[nodiscard]] FieldAndGradient field_and_gradient(const Vec3& /*x*/) const noexcept {
    return FieldAndGradient{field_A_m_, Mat3::Zero()};
  }
  [[nodiscard]] const Vec3& field_A_m() const noexcept { return field_A_m_; }

 private:
  Vec3 field_A_m_ = Vec3::Zero();
};

/// A fixed set of sources of possibly different types, held by value; fields superpose.
template <FieldSource... Sources>
class SourceSum {
 public:
  SourceSum() requires(std::is_default_constructible_v<Sources>&&...) = default;
  explicit SourceSum(Sources... sources) : sources_(std::move(sources)...) {}

  [[nodiscard]] Vec3 H(const Vec3& x) const {
    Vec3 h = Vec3::Zero();
    std::apply([&](const auto&... s) { ((h += s.H(x)), ...); }, sources_);
    return h;
  }
  [[nodiscard]] Mat3 grad_H(const Vec3& x) const {
    Mat3 g = Mat3::Zero();
    std::apply([&](const auto&... s) { ((g += s.grad_H(x)), ...); }, sources_);
    return g;
  }
  [[nodiscard]] Vec3 B(const Vec3& x) const {
    Vec3 b = Vec3::Zero();
    std::apply([&](const auto&... s) { ((b += flux_density(s, x)), ...); }, sources_);
    return b;
  }
  [[nodiscard]] FieldAndGradient field_and_gradient(const Vec3& x) const {
    FieldAndGradient total;
    std::apply(
        [&](const auto&... s) {
          (
              [&] {
                const FieldAndGradient one = magnetic::field_and_gradient(s, x);
                total.H_A_m += one.H_A_m;
                total.grad_H_A_m2 += one.grad_H_A_m2;
              }(),
              ...);
        },
        sources_);
    return total;
  }

  template <std::size_t I>
  [[nodiscard]] const auto& get() const noexcept {
    return std::get<I>(sources_);
  }

 private:
  std::tuple<Sources...> sources_;
};

template <class... Sources>
SourceSum(Sources...) -> SourceSum<Sources...>;

/// A run-time number of sources of one type (e.g. several magnets); fields superpose. Empty: no field.
template <FieldSource Source>
class SourceList {
 public:
  SourceList() = default;
  explicit SourceList(std::vector<Source> sources) : sources_(std::move(sources)) {}

  void add(Source source) { sources_.push_back(std::move(source)); }
  [[nodiscard]] std::size_t size() const noexcept { return sources_.size(); }
  [[nodiscard]] const Source& operator[](std::size_t k) const noexcept { return sources_[k]; }

  [[nodiscard]] Vec3 H(const Vec3& x) const {
    Vec3 h = Vec3::Zero();
    for (const Source& s : sources_) h += s.H(x);
    return h;
  }
  [[nodiscard]] Mat3 grad_H(const Vec3& x) const {
    Mat3 g = Mat3::Zero();
    for (const Source& s : sources_) g += s.grad_H(x);
    return g;
  }
  [[nodiscard]] Vec3 B(const Vec3& x) const {
    Vec3 b = Vec3::Zero();
    for (const Source& s : sources_) b += flux_density(s, x);
    return b;
  }
  [[nodiscard]] FieldAndGradient field_and_gradient(const Vec3& x) const {
    FieldAndGradient total;
    for (const Source& s : sources_) {
      const FieldAndGradient one = magnetic::field_and_gradient(s, x);
      total.H_A_m += one.H_A_m;
      total.grad_H_A_m2 += one.grad_H_A_m2;
    }
    return total;
  }

 private:
  std::vector<Source> sources_;
};

static_assert(FieldSource<UniformField>);
static_assert(FieldSource<SourceSum<UniformField, UniformField>>);
static_assert(FieldSource<SourceList<UniformField>>);

}  // namespace mrfluid::magnetic
