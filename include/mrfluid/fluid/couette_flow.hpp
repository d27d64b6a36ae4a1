#pragma once
/// \file couette_flow.hpp
/// Simple shear between two walls normal to z: the lower wall (z = z_lo) at rest, the upper wall
/// (z = z_hi) moving in +x at U (the paper's §3.3: U = 0.1 m/s across the 0.1 mm cell).
///
/// Fully developed (default), from t = 0:
///   u = (U (z - z_lo) / h, 0, 0),  h = z_hi - z_lo,  G_xz = du_x/dz = U / h,
///   Omega = (1/2) curl u = (0, U / (2 h), 0),  Du/Dt = 0 (steady, u . grad u = 0).
/// Below z_lo the fluid is at rest and above z_hi it moves with the upper wall (gradient 0).
///
/// Start-up from rest (`develops_from_rest = true`): the upper wall starts at t = start_time_s and
/// momentum diffuses, du_x/dt = nu d^2u_x/dz^2 (Stokes' second problem in a channel), with
/// eta = (z - z_lo) / h and s = nu (t - t_0) / h^2 (dimensionless time):
///   eigenfunctions (for s >= 0.05):
///     u_x / U = eta - (2/pi) sum_n (-1)^(n+1) / n sin(n pi eta) exp(-n^2 pi^2 s)
///   images (for s < 0.05), zeta = 1 - eta, sigma = 2 sqrt(s):
///     u_x / U = sum_k [erfc((2k + zeta) / sigma) - erfc((2k + 2 - zeta) / sigma)]
/// (Carslaw & Jaeger, Conduction of Heat in Solids, 2nd ed., §3.4; Batchelor, An Introduction to
/// Fluid Dynamics, §4.3). Both are truncated at terms below 1e-17 of U. Du/Dt = du_x/dt e_x.
/// The profile is within exp(-pi^2 s) of linear: h^2 / nu = 0.83 ms in the paper's oil and cell,
/// 8% of a 10 ms run, which the fully developed default ignores.
///
/// Parameters: wall_speed_m_s U [m/s] (any finite sign), z_lower_m < z_upper_m [m];
/// for start-up: kinematic_viscosity_m2_s nu [m^2/s] > 0 and start_time_s [s].

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/fluid/flow.hpp"

#include <cmath>

namespace mrfluid::fluid {

class CouetteFlow {
 public:
  struct Parameters {
    double wall_speed_m_s = 0.0;  ///< U, velocity of the upper wall along +x [m/s]
    double z_lower_m = 0.0;       ///< z of the resting lower wall [m]
    double z_upper_m = 0.0;       ///< z of the moving upper wall [m], > z_lower_m
    bool develops_from_rest = false;        ///< false: fully developed from t = -infinity
    double kinematic_viscosity_m2_s = 0.0;  ///< nu [m^2/s], > 0 when develops_from_rest
    double start_time_s = 0.0;              ///< when the upper wall starts moving [s]
  };

  explicit CouetteFlow(const Parameters& p) : p_(p) {
    require_finite("CouetteFlow::wall_speed_m_s", p.wall_speed_m_s);
    require_finite("CouetteFlow::z_lower_m", p.z_lower_m);
    require_finite("CouetteFlow::z_upper_m", p.z_upper_m);
    if (!(p.z_upper_m > p.z_lower_m)) {
      throw InvalidArgument("CouetteFlow::z_upper_m", mrfluid::detail::format_value(p.z_upper_m),
                            "a value > z_lower_m = " + mrfluid::detail::format_value(p.z_lower_m));
    }
    if (p.develops_from_rest) {
      require_positive("CouetteFlow::kinematic_viscosity_m2_s", p.kinematic_viscosity_m2_s);
      require_finite("CouetteFlow::start_time_s", p.start_time_s);
    }
    gap_ = p.z_upper_m - p.z_lower_m;
  }

  [[nodiscard]] const Parameters& parameters() const noexcept { return p_; }
  /// Shear rate of the developed profile U / h [1/s].
  [[nodiscard]] double shear_rate_1_s() const noexcept { return p_.wall_speed_m_s / gap_; }
  /// h^2 / nu [s], the diffusion time of the start-up (0 when fully developed).
  [[nodiscard]] double development_time_s() const noexcept {
    return p_.develops_from_rest ? gap_ * gap_ / p_.kinematic_viscosity_m2_s : 0.0;
  }

  [[nodiscard]] Vec3 velocity(const Vec3& x, double t) const noexcept {
    return Vec3(p_.wall_speed_m_s * profile(x[axis::z], t).value, 0.0, 0.0);
  }
  [[nodiscard]] Mat3 velocity_gradient(const Vec3& x, double t) const noexcept {
    Mat3 g = Mat3::Zero();
    g(0, 2) = p_.wall_speed_m_s / gap_ * profile(x[axis::z], t).slope;
    return g;
  }
  [[nodiscard]] Vec3 material_derivative(const Vec3& x, double t) const noexcept {
    if (!p_.develops_from_rest) return Vec3::Zero();
    return Vec3(p_.wall_speed_m_s * profile(x[axis::z], t).rate_1_s, 0.0, 0.0);
  }

 private:
  /// u_x / U, its derivative in eta, and its time derivative [1/s], at height z and time t.
  struct Profile {
    double value = 0.0;
    double slope = 0.0;
    double rate_1_s = 0.0;
  };

  [[nodiscard]] Profile profile(double z, double t) const noexcept {
    const double eta = (z - p_.z_lower_m) / gap_;
    if (!p_.develops_from_rest) {
      if (eta <= 0.0) return {0.0, 0.0, 0.0};
      if (eta >= 1.0) return {1.0, 0.0, 0.0};
      return {eta, 1.0, 0.0};
    }
    const double elapsed = t - p_.start_time_s;
    if (elapsed <= 0.0 || eta <= 0.0) return {0.0, 0.0, 0.0};
    if (eta >= 1.0) return {1.0, 0.0, 0.0};
    const double s = p_.kinematic_viscosity_m2_s * elapsed / (gap_ * gap_);
    return s < switch_time ? images(eta, s, elapsed) : eigenfunctions(eta, s, elapsed);
  }

  [[nodiscard]] static Profile eigenfunctions(double eta, double s, double elapsed) noexcept {
    Profile p{eta, 1.0, 0.0};
    double sign = 1.0;  // (-1)^(n+1)
    for (int n = 1; n <= max_terms; ++n, sign = -sign) {
      const double k = n * constants::pi;
      const double decay = std::exp(-k * k * s);
      if (decay < 1e-17) break;
      p.value -= 2.0 / k * sign * std::sin(k * eta) * decay;
      p.slope -= 2.0 * sign * std::cos(k * eta) * decay;
      p.rate_1_s += 2.0 / k * sign * std::sin(k * eta) * k * k * decay * (s / elapsed);
    }
    return p;
  }

  [[nodiscard]] static Profile images(double eta, double s, double elapsed) noexcept {
    const double zeta = 1.0 - eta;
    const double sigma = 2.0 * std::sqrt(s);
    const double inv_sqrt_pi = 0.56418958354775628695;
    Profile p;
    for (int k = 0; k <= 3; ++k) {
      const double near = (2.0 * k + zeta) / sigma;       // image on the moving wall's side
      const double far = (2.0 * k + 2.0 - zeta) / sigma;  // its reflection in the resting wall
      const double g_near = std::exp(-near * near);
      const double g_far = std::exp(-far * far);
      p.value += std::erfc(near) - std::erfc(far);
      p.slope += 2.0 * inv_sqrt_pi / sigma * (g_near + g_far);
      p.rate_1_s += inv_sqrt_pi / elapsed * (near * g_near - far * g_far);
    }
    return p;
  }

  static constexpr double switch_time = 0.05;  ///< s below which the image series is used
  static constexpr int max_terms = 64;

  Parameters p_;
  double gap_ = 1.0;
};

static_assert(BackgroundFlow<CouetteFlow>);

}  // namespace mrfluid::fluid
