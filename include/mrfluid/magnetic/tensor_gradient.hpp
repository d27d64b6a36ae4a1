#pragma once
/// \file tensor_gradient.hpp
/// The gradient of a dipole coupling tensor, D_abc = d T_ab / d d_c [1/m^4] (symmetric in all
/// three indices, 10 components), and the radial forms shared by the periodic sums.
///
/// For a radial potential f(r) written as a function of s = r^2 (f_s = df/ds, ...),
///
///     grad grad f       = 2 f_s I + 4 f_ss d d^T,
///     d_c (grad grad f)_ab = 4 f_ss (delta_ab d_c + delta_ac d_b + delta_bc d_a) + 8 f_sss d_a d_b d_c,
///
/// and every coupling tensor of this library is (1/(4 pi)) grad grad of a sum of such potentials
/// (1/r for a point dipole: f_s = -1/(2 r^3), f_ss = 3/(4 r^5), f_sss = -15/(8 r^7)).
/// With d = x_i - x_j, the pair energy -mu0 m_i . T(d) m_j gives the force on i
///
///     F_i,c = mu0 sum_ab D_abc(d) m_i,a m_j,b        (`force_on_i`),
///
/// and F_j = -F_i for a pair term (d is odd in x_i - x_j).

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

namespace mrfluid::magnetic {

/// A symmetric third-order tensor, components xxx xxy xxz xyy xyz xzz yyy yyz yzz zzz.
struct TensorGradient {
  std::array<double, 10> component{};

  /// The storage slot of D_abc (any order of a, b, c).
  [[nodiscard]] static constexpr int slot(int a, int b, int c) noexcept {
    // sort a <= b <= c
    if (a > b) std::swap(a, b);
    if (b > c) std::swap(b, c);
    if (a > b) std::swap(a, b);
    constexpr std::array<int, 27> table{0, 1, 2, 1, 3, 4, 2, 4, 5, 1, 3, 4, 3, 6,
                                        7, 4, 7, 8, 2, 4, 5, 4, 7, 8, 5, 8, 9};
    return table[static_cast<std::size_t>(9 * a + 3 * b + c)];
  }
  [[nodiscard]] double operator()(int a, int b, int c) const noexcept {
    return component[static_cast<std::size_t>(slot(a, b, c))];
  }

  /// sum_ab D_abc u_a v_b [1/m^4 times the units of u v].
  [[nodiscard]] Vec3 contract(const Vec3& u, const Vec3& v) const noexcept {
    const auto& d = component;
    const double sxx = u.x() * v.x(), syy = u.y() * v.y(), szz = u.z() * v.z();
    const double sxy = u.x() * v.y() + u.y() * v.x();
    const double sxz = u.x() * v.z() + u.z() * v.x();
    const double syz = u.y() * v.z() + u.z() * v.y();
    return Vec3(d[0] * sxx + d[1] * sxy + d[2] * sxz + d[3] * syy + d[4] * syz + d[5] * szz,
                d[1] * sxx + d[3] * sxy + d[4] * sxz + d[6] * syy + d[7] * syz + d[8] * szz,
                d[2] * sxx + d[4] * sxy + d[5] * sxz + d[7] * syy + d[8] * syz + d[9] * szz);
  }
  /// Force [N] on i from j at fixed moments: mu0 sum_ab D_abc m_i,a m_j,b.
  [[nodiscard]] Vec3 force_on_i(const Vec3& m_i, const Vec3& m_j) const noexcept {
    return constants::mu0 * contract(m_i, m_j);
  }

  TensorGradient& operator+=(const TensorGradient& o) noexcept {
    for (std::size_t k = 0; k < 10; ++k) component[k] += o.component[k];
    return *this;
  }
  TensorGradient& operator*=(double s) noexcept {
    for (double& c : component) c *= s;
    return *this;
  }
};

/// 2 f_s I + 4 f_ss d d^T, scaled by `scale`, added to t.
inline void add_radial_tensor(const Vec3& d, double f_s, double f_ss, double scale,
                              Mat3& t) noexcept {
  t.noalias() += (4.0 * f_ss * scale) * (d * d.transpose());
  t.diagonal().array() += 2.0 * f_s * scale;
}

/// d_c of (2 f_s I + 4 f_ss d d^T), scaled by `scale`, added to g.
inline void add_radial_gradient(const Vec3& d, double f_ss, double f_sss, double scale,
                                TensorGradient& g) noexcept {
  const double p = 4.0 * f_ss * scale, q = 8.0 * f_sss * scale;
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      for (int c = b; c < 3; ++c) {
        double v = q * d[a] * d[b] * d[c];
        if (a == b) v += p * d[c];
        if (a == c) v += p * d[b];
        if (b == c) v += p * d[a];
        g.component[static_cast<std::size_t>(TensorGradient::slot(a, b, c))] += v;
      }
    }
  }
}

/// The point-dipole tensor gradient (1/(4 pi)) d_c grad grad (1/r) at d != 0.
[[nodiscard]] inline TensorGradient point_dipole_gradient(const Vec3& d) noexcept {
  const double inv_r2 = 1.0 / d.squaredNorm();
  const double inv_r = std::sqrt(inv_r2);
  const double inv_r5 = inv_r2 * inv_r2 * inv_r;
  TensorGradient g;
  add_radial_gradient(d, 0.75 * inv_r5, -1.875 * inv_r5 * inv_r2, 1.0 / (4.0 * constants::pi), g);
  return g;
}

/// The kernel's pair force as a symmetric gradient: D with c.force_on_i(n, r, m_i, m_j) =
/// mu0 sum_ab D_abc m_i,a m_j,b,
///
///     D_abc = -[A' (delta_ab n_c + delta_ac n_b + delta_bc n_a) + (B' - 2 B / r) n_a n_b n_c],
///
/// which holds when A' = B / r (a curl-free pair field, as for point dipoles and spheres out of
/// contact; within 1e-9). Returns false, leaving `out` alone, where it does not.
[[nodiscard]] inline bool kernel_force_gradient(const DipoleCoupling& c, const Vec3& n, double r,
                                                TensorGradient& out) noexcept {
  const double slope = c.isotropic_slope_per_m4;
  const double b_over_r = c.axial_per_m3 / r;
  if (!(std::abs(slope - b_over_r) <= 1e-9 * std::max(std::abs(slope), std::abs(b_over_r)))) return false;
  const double cubic = c.axial_slope_per_m4 - 2.0 * b_over_r;
  int k = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      for (int q = b; q < 3; ++q) {
        double v = cubic * n[a] * n[b] * n[q];
        if (a == b) v += slope * n[q];
        if (a == q) v += slope * n[b];
        if (b == q) v += slope * n[a];
        out.component[static_cast<std::size_t>(k++)] = -v;
      }
    }
  }
  return true;
}

}  // namespace mrfluid::magnetic
