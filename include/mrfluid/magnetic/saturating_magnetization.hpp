#pragma once
/// \file saturating_magnetization.hpp
/// Saturating magnetization of a sphere: the Frohlich-Kennelly law on the internal field.
///
/// The material law (Frohlich-Kennelly; Jiles, "Introduction to Magnetism and Magnetic
/// Materials"; used for carbonyl iron by Ginder & Davis, Appl. Phys. Lett. 65, 3410 (1994)):
///
///     M = chi0 Ms H_in / (Ms + chi0 H_in),   H_in = H_loc - M / 3  (sphere's demagnetization)
///
/// with the intrinsic susceptibility chi0 = mu_r - 1 of each particle (Particles'
/// relative_permeability) and the saturation magnetization Ms [A/m] of the law (carbonyl iron
/// 1.36e6 to 1.7e6 A/m). Eliminating M gives a quadratic for u = H_in (h = |H_loc|):
///
///     chi0 u^2 + b u - h Ms = 0,   b = Ms (1 + chi0 / 3) - chi0 h,
///     u = 2 h Ms / (b + sqrt(b^2 + 4 chi0 h Ms))  (the positive root, stable for b > 0),
///
/// m = (4/3) pi a^3 M e, e = H_loc / h. At low field M -> 3 beta H_loc (the linear law); M < Ms
/// always. dM/dh = f' / (1 + f'/3), f' = chi0 Ms^2 / (Ms + chi0 u)^2. The magnetization work is
///
///     mu0 int_0^m H_loc dm' = mu0 V [ (Ms / chi0)(-M - Ms ln(1 - M/Ms)) + M^2 / 6 ].
///
/// Applying the law to H_loc with chi0 = mu_r - 1 (no demagnetization) repeats the factor-1000
/// error of docs/magnetics.md. This law makes the mutual solve nonlinear (Newton iterations,
/// mutual_solve.hpp).

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/magnetization.hpp"

#include <cmath>

namespace mrfluid::magnetic {

class FrohlichKennelly {
 public:
  struct Parameters {
    double saturation_magnetization_A_m =
        1.36e6;  ///< Ms [A/m], > 0 (carbonyl iron: 1.36e6 to 1.7e6)
  };
  static constexpr bool is_linear = false;

  FrohlichKennelly() : FrohlichKennelly(Parameters{}) {}
  explicit FrohlichKennelly(Parameters p) : p_(p) {
    require_positive("FrohlichKennelly saturation_magnetization_A_m",
                     p.saturation_magnetization_A_m);
  }
  [[nodiscard]] const Parameters& parameters() const noexcept { return p_; }

  /// Magnetization |M| [A/m] of the sphere in a local field of magnitude h [A/m].
  [[nodiscard]] double magnetization_A_m(double mu_r, double h) const noexcept {
    return magnetization_from_internal(mu_r - 1.0, internal_field(mu_r - 1.0, h));
  }

  [[nodiscard]] Vec3 moment(double radius_m, double mu_r,
                            const Vec3& local_field_A_m) const noexcept {
    const double h = local_field_A_m.norm();
    if (!(h > 0.0)) return Vec3::Zero();
    return (volume(radius_m) * magnetization_A_m(mu_r, h) / h) * local_field_A_m;
  }

  [[nodiscard]] MomentResponse response(double radius_m, double mu_r,
                                        const Vec3& local_field_A_m) const noexcept {
    const double chi0 = mu_r - 1.0;
    const double ms = p_.saturation_magnetization_A_m;
    const double v = volume(radius_m);
    const double h = local_field_A_m.norm();
    const double u = internal_field(chi0, h);
    const double m = magnetization_from_internal(chi0, u);
    const double slope_f = chi0 * ms * ms / ((ms + chi0 * u) * (ms + chi0 * u));
    MomentResponse r;
    r.parallel_m3 = v * slope_f / (1.0 + slope_f / 3.0);
    if (h > 0.0) {
      r.direction = local_field_A_m / h;
      r.moment_A_m2 = (v * m) * r.direction;
      r.perpendicular_m3 = v * m / h;
    } else {
      r.perpendicular_m3 = r.parallel_m3;  // the h -> 0 limit of M / h
    }
    return r;
  }

  [[nodiscard]] double magnetization_energy_J(double radius_m, double mu_r,
                                              const Vec3& moment_A_m2) const noexcept {
    const double chi0 = mu_r - 1.0;
    const double ms = p_.saturation_magnetization_A_m;
    const double v = volume(radius_m);
    const double m = moment_A_m2.norm() / v;
    if (!(chi0 > 0.0) || m == 0.0) return 0.0;
    const double x = m / ms;
    // -x - ln(1 - x), by its series where the two terms cancel.
    const double tail =
        x < 1e-3 ? x * x * (0.5 + x * (1.0 / 3.0 + x * (0.25 + x * 0.2))) : -x - std::log1p(-x);
    return constants::mu0 * v * (ms * ms / chi0 * tail + m * m / 6.0);
  }

 private:
  static double volume(double radius_m) noexcept {
    return 4.0 / 3.0 * constants::pi * radius_m * radius_m * radius_m;
  }
  /// H_in = u [A/m] for |H_loc| = h.
  double internal_field(double chi0, double h) const noexcept {
    const double ms = p_.saturation_magnetization_A_m;
    const double b = ms * (1.0 + chi0 / 3.0) - chi0 * h;
    const double disc = std::sqrt(b * b + 4.0 * chi0 * h * ms);
    return b > 0.0 ? 2.0 * h * ms / (b + disc) : (disc - b) / (2.0 * chi0);
  }
  double magnetization_from_internal(double chi0, double u) const noexcept {
    const double ms = p_.saturation_magnetization_A_m;
    return chi0 * ms * u / (ms + chi0 * u);
  }

  Parameters p_;
};

static_assert(MagnetizationLaw<FrohlichKennelly>);

}  // namespace mrfluid::magnetic
