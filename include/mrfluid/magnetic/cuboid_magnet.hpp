#pragma once
/// \file cuboid_magnet.hpp
/// A uniformly polarized cuboid permanent magnet: closed-form H, B and grad H, inside and outside.
///
/// Surface-charge model (Yang, Supercond. Sci. Technol. 3, 591 (1990); Engel-Herbert & Hesjedal,
/// J. Appl. Phys. 97, 074504 (2005); Furlani, "Permanent Magnet and Electromechanical Devices",
/// 2001). For magnetization M = J / mu0 along z, half-sides (h_x, h_y, h_z) about the centre and,
/// per corner (s_x, s_y, s_z = +-1), X = x - s_x h_x, Y = y - s_y h_y, Z = z - s_z h_z,
/// R = sqrt(X^2 + Y^2 + Z^2):
///
///     H_x = (M / 4 pi) sum_corners s_x s_y s_z ( -ln(Y + R) )
///     H_y = (M / 4 pi) sum_corners s_x s_y s_z ( -ln(X + R) )
///     H_z = (M / 4 pi) sum_corners s_x s_y s_z arctan( X Y / (Z R) )
///     B   = mu0 H + J inside the (closed) cuboid, mu0 H outside.
///
/// A polarization with several components superposes the three axis cases (axes permuted).
/// The gradient is the analytic derivative of each corner term, e.g. d(-ln(Y + R))/dX =
/// -X / (R (Y + R)), d/dY = -1 / R; d arctan(XY/(ZR))/dX = Y Z / (R (X^2 + Z^2)).
///
/// Robustness (no NaN anywhere): the two corners that differ only in s_y are combined into one
/// logarithm of a ratio, and Y + R is evaluated as (X^2 + Z^2) / (R - Y) for Y < 0, so on the
/// extension of an edge (X = Z = 0) the vanishing factors cancel exactly; arctan at Z = 0 takes its
/// limit from the interior side of the face (a point on a face counts as inside, so B_z is
/// continuous across the charged faces and H_z jumps by M). On the edges of the charged faces
/// themselves the exact H is logarithmically infinite: there the distance to the edge is floored
/// at 1e-12 of the magnet's largest side, which returns a large finite value.
///
/// Units: centre and side lengths [m], polarization J [T], H [A/m], B [T], grad H [A/m^2].

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/field_source.hpp"

#include <algorithm>
#include <cmath>

namespace mrfluid::magnetic {

namespace detail {

/// ln(q(upper) / q(lower)) with q(Y) = Y + sqrt(Y^2 + rho_sq), upper >= lower, rho_sq > 0.
inline double log_ratio(double upper, double lower, double rho_sq) noexcept {
  const double r_upper = std::sqrt(upper * upper + rho_sq);
  const double r_lower = std::sqrt(lower * lower + rho_sq);
  if (lower >= 0.0) return std::log((upper + r_upper) / (lower + r_lower));
  if (upper <= 0.0) return std::log((r_lower - lower) / (r_upper - upper));
  return std::log((upper + r_upper) * (r_lower - lower) / rho_sq);
}

/// 1 / (Y + R) with R = sqrt(Y^2 + rho_sq), without cancellation for Y < 0.
inline double inverse_y_plus_r(double y, double r, double rho_sq) noexcept {
  return y >= 0.0 ? 1.0 / (y + r) : (r - y) / rho_sq;
}

/// arctan(X Y / (Z R)), its Z -> 0 limit taken from the side of sign `interior_sign`.
inline double face_angle(double x, double y, double z, double r, double interior_sign) noexcept {
  const double xy = x * y;
  if (z != 0.0) return std::atan(xy / (z * r));
  if (xy == 0.0) return 0.0;
  return std::copysign(0.5 * constants::pi, xy) * interior_sign;
}

/// H [A/m per A/m of M] of a cuboid with half-sides `half`, magnetized along the local z axis,
/// at the local point p (relative to the centre); with the gradient when G is not null.
inline void unit_cuboid_field(const Vec3& p, const Vec3& half, double floor_sq, Vec3& H,
                              Mat3* G) noexcept {
  double hx = 0.0, hy = 0.0, hz = 0.0;
  double gxx = 0.0, gyy = 0.0, gzz = 0.0, gxy = 0.0, gxz = 0.0, gyz = 0.0;
  for (int iz = 0; iz < 2; ++iz) {
    const double sz = iz == 0 ? 1.0 : -1.0;
    const double Z = p.z() - sz * half.z();
    const double z_sq = Z * Z;
    for (int ia = 0; ia < 2; ++ia) {
      const double s = ia == 0 ? 1.0 : -1.0;
      // H_x: corners paired over s_y; H_y: corners paired over s_x.
      const double X = p.x() - s * half.x();
      const double Y = p.y() - s * half.y();
      hx +=
          s * sz * log_ratio(p.y() + half.y(), p.y() - half.y(), std::max(X * X + z_sq, floor_sq));
      hy +=
          s * sz * log_ratio(p.x() + half.x(), p.x() - half.x(), std::max(Y * Y + z_sq, floor_sq));
    }
    for (int ix = 0; ix < 2; ++ix) {
      const double sx = ix == 0 ? 1.0 : -1.0;
      const double X = p.x() - sx * half.x();
      for (int iy = 0; iy < 2; ++iy) {
        const double sy = iy == 0 ? 1.0 : -1.0;
        const double Y = p.y() - sy * half.y();
        const double sign = sx * sy * sz;
        const double r = std::sqrt(std::max(X * X + Y * Y + z_sq, floor_sq));
        hz += sign * face_angle(X, Y, Z, r, -sz);
        if (G != nullptr) {
          const double rho_xz_sq = std::max(X * X + z_sq, floor_sq);
          const double rho_yz_sq = std::max(Y * Y + z_sq, floor_sq);
          const double r_y = std::sqrt(Y * Y + rho_xz_sq);
          const double r_x = std::sqrt(X * X + rho_yz_sq);
          const double inv_qy = inverse_y_plus_r(Y, r_y, rho_xz_sq);
          const double inv_qx = inverse_y_plus_r(X, r_x, rho_yz_sq);
          gxx += sign * (-X * inv_qy / r_y);
          gxy += sign * (-1.0 / r);
          gxz += sign * (-Z * inv_qy / r_y);
          gyy += sign * (-Y * inv_qx / r_x);
          gyz += sign * (-Z * inv_qx / r_x);
          gzz += sign * (-X * Y * (r * r + z_sq) / (r * rho_xz_sq * rho_yz_sq));
        }
      }
    }
  }
  const double scale = 1.0 / (4.0 * constants::pi);
  H = Vec3(hx, hy, hz) * scale;
  if (G != nullptr) {
    *G << gxx, gxy, gxz, gxy, gyy, gyz, gxz, gyz, gzz;
    *G *= scale;
  }
}

}  // namespace detail

/// A cuboid magnet, faces normal to the coordinate axes, uniformly polarized.
class CuboidMagnet {
 public:
  /// \param centre_m centre [m]; \param side_lengths_m full side lengths along x, y, z [m], > 0;
  /// \param polarization_T J = mu0 M [T] (the paper's "magnetization 0.3 T" is J = (0, 0, 0.3)).
  CuboidMagnet(const Vec3& centre_m, const Vec3& side_lengths_m, const Vec3& polarization_T)
      : centre_m_(centre_m), side_lengths_m_(side_lengths_m), polarization_T_(polarization_T) {
    require_finite_vector("CuboidMagnet centre_m", centre_m);
    require_finite_vector("CuboidMagnet polarization_T", polarization_T);
    require_positive("CuboidMagnet side_lengths_m[0]", side_lengths_m[0]);
    require_positive("CuboidMagnet side_lengths_m[1]", side_lengths_m[1]);
    require_positive("CuboidMagnet side_lengths_m[2]", side_lengths_m[2]);
    const double floor = 1e-12 * side_lengths_m.maxCoeff();
    floor_sq_ = floor * floor;
  }

  [[nodiscard]] const Vec3& centre_m() const noexcept { return centre_m_; }
  [[nodiscard]] const Vec3& side_lengths_m() const noexcept { return side_lengths_m_; }
  [[nodiscard]] const Vec3& polarization_T() const noexcept { return polarization_T_; }

  /// True for points of the closed cuboid (faces included).
  [[nodiscard]] bool contains(const Vec3& x) const noexcept {
    const Vec3 p = x - centre_m_;
    for (int k = 0; k < 3; ++k) {
      if (!(std::abs(p[k]) <= 0.5 * side_lengths_m_[k])) return false;
    }
    return true;
  }

  /// H(x) [A/m].
  [[nodiscard]] Vec3 H(const Vec3& x) const noexcept {
    Vec3 h;
    evaluate(x, h, nullptr);
    return h;
  }
  /// B(x) [T]: mu0 H, plus J inside the magnet.
  [[nodiscard]] Vec3 B(const Vec3& x) const noexcept {
    const Vec3 b = constants::mu0 * H(x);
    return contains(x) ? Vec3(b + polarization_T_) : b;
  }
  /// G(i, j) = dH_i / dx_j [A/m^2], analytic; symmetric (curl H = 0 for a permanent magnet).
  [[nodiscard]] Mat3 grad_H(const Vec3& x) const noexcept {
    return field_and_gradient(x).grad_H_A_m2;
  }
  [[nodiscard]] FieldAndGradient field_and_gradient(const Vec3& x) const noexcept {
    FieldAndGradient out;
    evaluate(x, out.H_A_m, &out.grad_H_A_m2);
    return out;
  }

 private:
  void evaluate(const Vec3& x, Vec3& h, Mat3* g) const noexcept {
    h.setZero();
    if (g != nullptr) g->setZero();
    const Vec3 p = x - centre_m_;
    const Vec3 half = 0.5 * side_lengths_m_;
    for (int k = 0; k < 3; ++k) {
      if (polarization_T_[k] == 0.0) continue;
      // Local frame (a, b, k), a cyclic permutation, with the magnetization along local z.
      const int axes[3] = {(k + 1) % 3, (k + 2) % 3, k};
      const Vec3 p_local(p[axes[0]], p[axes[1]], p[axes[2]]);
      const Vec3 half_local(half[axes[0]], half[axes[1]], half[axes[2]]);
      Vec3 h_local;
      Mat3 g_local;
      detail::unit_cuboid_field(p_local, half_local, floor_sq_, h_local,
                                g != nullptr ? &g_local : nullptr);
      const double magnetization_A_m = polarization_T_[k] / constants::mu0;
      for (int i = 0; i < 3; ++i) {
        h[axes[i]] += magnetization_A_m * h_local[i];
        if (g != nullptr) {
          for (int j = 0; j < 3; ++j) (*g)(axes[i], axes[j]) += magnetization_A_m * g_local(i, j);
        }
      }
    }
  }

  Vec3 centre_m_;
  Vec3 side_lengths_m_;
  Vec3 polarization_T_;
  double floor_sq_ = 0.0;
};

/// Several magnets; their fields superpose.
using CuboidMagnets = SourceList<CuboidMagnet>;

/// The paper's magnets (Tsujimoto et al. 2025, §3.1, Fig. 2): 0.2 x 0.2 x 0.1 mm, centred over
/// the 0.1 mm cell [0, 0.1 mm]^2 in x and y, one below (z in [-0.1, 0] mm) and one above
/// (z in [0.1, 0.2] mm), both polarized along +z with J = polarization_T (0.1, 0.3 or 0.5 T).
[[nodiscard]] inline CuboidMagnets paper_magnets(double polarization_T) {
  require_finite("paper_magnets polarization_T", polarization_T);
  const Vec3 sides(2e-4, 2e-4, 1e-4);
  const Vec3 j(0.0, 0.0, polarization_T);
  CuboidMagnets magnets;
  magnets.add(CuboidMagnet(Vec3(5e-5, 5e-5, -5e-5), sides, j));
  magnets.add(CuboidMagnet(Vec3(5e-5, 5e-5, 1.5e-4), sides, j));
  return magnets;
}

static_assert(FieldSource<CuboidMagnet>);
static_assert(FieldSource<CuboidMagnets>);

}  // namespace mrfluid::magnetic
