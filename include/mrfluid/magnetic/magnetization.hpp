#pragma once
/// \file magnetization.hpp
/// The magnetization-law concept: how a sphere's moment follows from the local field.
///
/// The local field H_loc of particle i is the applied field plus the fields of all other dipoles
/// at its centre (its own field excluded; its self-demagnetization is part of the law). A law
/// gives the moment m(H_loc), its derivative dm/dH_loc (used by the Newton solve of the mutual
/// dipoles) and the work mu0 int_0^m H_loc . dm' done magnetizing the sphere (the energy ledger
/// and the force = -grad(energy) identity need it).
///
/// | expression                                 | type           | meaning                        |
/// |--------------------------------------------|----------------|--------------------------------|
/// | `L::is_linear`                             | bool           | m = alpha H_loc exactly          |
/// | `law.moment(radius_m, mu_r, H_loc)`        | Vec3 [A m^2]   | the moment                       |
/// | `law.response(radius_m, mu_r, H_loc)`      | MomentResponse | moment and dm/dH_loc             |
/// | `law.magnetization_energy_J(radius_m, mu_r, m)` | double [J] | mu0 int_0^m H_loc(m') . dm'    |
/// | `law.polarizability_m3(radius_m, mu_r)` (linear laws) | double [m^3] | alpha = m / H_loc   |
///
/// For an isotropic sphere dm/dH_loc = parallel e e^T + perpendicular (I - e e^T), e = H_loc/|H_loc|:
/// parallel = d|m|/d|H_loc|, perpendicular = |m| / |H_loc|. Both are > 0 for a magnetic particle,
/// so the linearised mutual system stays symmetric (its square root is taken per particle).

#include "mrfluid/core/types.hpp"

#include <cmath>
#include <concepts>

namespace mrfluid::magnetic {

/// A sphere's moment and its derivative with respect to the local field.
struct MomentResponse {
  Vec3 moment_A_m2 = Vec3::Zero();
  Vec3 direction = Vec3::UnitZ();  ///< unit vector along H_loc (any unit vector when H_loc = 0)
  double parallel_m3 = 0.0;        ///< d|m| / d|H_loc| [m^3]
  double perpendicular_m3 = 0.0;   ///< |m| / |H_loc| [m^3] (its limit at H_loc = 0)

  /// dm/dH_loc applied to v.
  [[nodiscard]] Vec3 derivative_times(const Vec3& v) const noexcept {
    return perpendicular_m3 * v + (parallel_m3 - perpendicular_m3) * direction.dot(v) * direction;
  }
  /// (dm/dH_loc)^(1/2) applied to v [m^(3/2)].
  [[nodiscard]] Vec3 sqrt_derivative_times(const Vec3& v) const noexcept {
    const double s_perp = std::sqrt(perpendicular_m3);
    const double s_par = std::sqrt(parallel_m3);
    return s_perp * v + (s_par - s_perp) * direction.dot(v) * direction;
  }
};

template <class L>
concept MagnetizationLaw = requires(const L& law, double radius_m, double mu_r, const Vec3& v) {
  { L::is_linear } -> std::convertible_to<bool>;
  { law.moment(radius_m, mu_r, v) } -> std::same_as<Vec3>;
  { law.response(radius_m, mu_r, v) } -> std::same_as<MomentResponse>;
  { law.magnetization_energy_J(radius_m, mu_r, v) } -> std::convertible_to<double>;
};

template <class L>
concept LinearMagnetizationLaw = MagnetizationLaw<L> && L::is_linear &&
    requires(const L& law, double radius_m, double mu_r) {
  { law.polarizability_m3(radius_m, mu_r) } -> std::convertible_to<double>;
};

}  // namespace mrfluid::magnetic
