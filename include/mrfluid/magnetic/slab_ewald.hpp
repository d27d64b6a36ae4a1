#pragma once
/// \file slab_ewald.hpp
/// The 2D Ewald sum of the dipole tensor over a square or rectangular lattice (periodic in x and
/// y with periods L_x, L_y, finite in z): the exact arithmetic behind SlabEwaldSum
/// (slab_ewald_sum.hpp).
///
/// The field at x of a dipole m at the origin and all its lateral images x + n, n = (n_x L_x,
/// n_y L_y, 0), is T_per(d) m with T_per = (1/(4 pi)) grad grad phi(d), phi the Coulomb lattice
/// potential sum_n 1/|d + n|. Its 2D Ewald form (Parry, Surf. Sci. 49, 433 (1975); Grzybowski,
/// Gwozdz & Brodka, Phys. Rev. B 61, 6706 (2000)), with splitting alpha [1/m], A = L_x L_y,
/// rho = (d_x, d_y), z = d_z:
///
///     phi = sum_n erfc(alpha |d + n|)/|d + n|
///         + (pi / A) sum_{k != 0} cos(k . rho) g_k(z) / k
///         - (2 pi / A) [ z erf(alpha z) + exp(-alpha^2 z^2) / (alpha sqrt(pi)) ] (+ a constant),
///     g_k(z) = e^{k z} erfc(k/(2 alpha) + alpha z) + e^{-k z} erfc(k/(2 alpha) - alpha z),
///
/// k = 2 pi (m_x / L_x, m_y / L_y). Its derivatives: g' = k (E+ - E-), g'' = k^2 g - (4 alpha k /
/// sqrt(pi)) G, g''' = k^2 g' + (8 alpha^3 k z / sqrt(pi)) G with E+- the two terms of g and
/// G = exp(-k^2/(4 alpha^2) - alpha^2 z^2) (the Gaussian parts of g' cancel); the k = 0 term's
/// second z-derivative is -(4 sqrt(pi) alpha / A) exp(-alpha^2 z^2), its third
/// (8 sqrt(pi) alpha^3 z / A) exp(-alpha^2 z^2). The k = 0 term is the slab's own
/// demagnetization: integrated over z it is -1/A, i.e. a field -M in a uniformly magnetized layer.
///
/// `remainder(d)` returns R(d) = T_per(d) - T(d) (T the point-dipole tensor of d itself) and
/// its gradient: smooth wherever the other images are (in the minimum-image cell |d_x| <= L_x/2,
/// |d_y| <= L_y/2, for any z), because the real-space term of d itself is written as
/// erfc/r - 1/r = -erf(alpha r)/r, a smooth function (series for alpha r < 1). R(0) is the
/// lattice sum over a particle's own images, sum'_n T(n) (the G_ii of the mutual solve); for a
/// square lattice (S / (4 pi L^3)) diag(1/2, 1/2, -1), S = sum'|n|^-3 = 4 zeta(3/2) beta(3/2).
///
/// Truncation: tolerance eps gives alpha = sqrt(ln(1/eps)) / L, L = min(L_x, L_y) (real-space
/// images within 1.5 L of d) and reciprocal vectors |k| <= 2 alpha sqrt(ln(1/eps) + 5); the
/// neglected terms are of relative order eps (measured: 3e-14 at eps = 1e-12 for the square
/// lattice sum). Units: lengths [m], tensors [1/m^3], gradients
/// [1/m^4].

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace mrfluid::magnetic {

namespace detail {

/// exp(x^2) erfc(x) for x >= 4 (continued fraction, Abramowitz & Stegun 7.1.14).
inline double scaled_erfc_large(double x) noexcept {
  double f = x;
  for (int n = 60; n >= 1; --n) f = x + (0.5 * n) / f;
  return 1.0 / (std::sqrt(constants::pi) * f);
}

/// exp(s) erfc(u) with s + u^2 = -gauss_exponent (the product of e^{+-kz} and erfc in g_k),
/// without overflow: direct for u < 4, through the scaled erfc above.
inline double exp_times_erfc(double s, double u, double gauss) noexcept {
  return u < 4.0 ? std::exp(s) * std::erfc(u) : gauss * scaled_erfc_large(u);
}

}  // namespace detail

class SlabEwald {
 public:
  /// \param period_x_m L_x > 0, \param period_y_m L_y > 0 [m];
  /// \param tolerance relative truncation error eps in [1e-15, 1e-3].
  SlabEwald(double period_x_m, double period_y_m, double tolerance = 1e-12)
      : lx_(period_x_m), ly_(period_y_m), tolerance_(tolerance) {
    require_positive("SlabEwald period_x_m", period_x_m);
    require_positive("SlabEwald period_y_m", period_y_m);
    require_in_range("SlabEwald tolerance", tolerance, 1e-15, 1e-3);
    area_ = lx_ * ly_;
    const double log_eps = std::sqrt(std::log(1.0 / tolerance));
    alpha_ = log_eps / std::min(lx_, ly_);
    // Real-space images within 1.5 L: the Gaussian parts of the screened terms (times
    // alpha^2 r^2) are then below eps too, also for the lattice points at distance L.
    cutoff_ = 1.5 * std::min(lx_, ly_);
    images_x_ = static_cast<int>(std::ceil(cutoff_ / lx_)) + 1;
    images_y_ = static_cast<int>(std::ceil(cutoff_ / ly_)) + 1;
    // |k| <= 2 alpha sqrt(ln(1/eps) + 5): the margin covers the k^2 of the in-plane components.
    const double k_max = 2.0 * alpha_ * std::sqrt(log_eps * log_eps + 5.0);
    max_mx_ = static_cast<int>(std::floor(k_max * lx_ / (2.0 * constants::pi)));
    max_my_ = static_cast<int>(std::floor(k_max * ly_ / (2.0 * constants::pi)));
    // Half of the reciprocal plane: (m_x > 0, any m_y) and (m_x = 0, m_y > 0); k and -k add alike.
    for (int mx = 0; mx <= max_mx_; ++mx) {
      for (int my = -max_my_; my <= max_my_; ++my) {
        if (mx == 0 && my <= 0) continue;
        const double kx = 2.0 * constants::pi * mx / lx_, ky = 2.0 * constants::pi * my / ly_;
        const double k = std::hypot(kx, ky);
        if (k > k_max) continue;
        waves_.push_back(Wave{mx, my, kx, ky, k, std::exp(-k * k / (4.0 * alpha_ * alpha_))});
      }
    }
    if (max_mx_ > 63 || max_my_ > 63) {
      throw InvalidArgument("SlabEwald period ratio L_x / L_y",
                            mrfluid::detail::format_value(lx_ / ly_),
                            "a ratio for which 2 alpha sqrt(ln(1/tolerance)) L / (2 pi) <= 63 on "
                            "both axes (about 1/5 ... 5 at tolerance 1e-12)");
    }
  }

  [[nodiscard]] double period_x_m() const noexcept { return lx_; }
  [[nodiscard]] double period_y_m() const noexcept { return ly_; }
  [[nodiscard]] double splitting_per_m() const noexcept { return alpha_; }
  [[nodiscard]] std::size_t wave_count() const noexcept { return waves_.size(); }

  /// The z-dependent factors of the reciprocal sum at one height z, shared by every point of
  /// that height (SlabEwaldTable reuses them across a layer of nodes).
  struct HeightFactors {
    double z_m = 0.0;
    std::vector<std::array<double, 4>>
        g;  ///< per wave: g and its 1st to 3rd z-derivatives, times 1/(2 A k)
  };
  [[nodiscard]] HeightFactors height_factors(double z) const {
    HeightFactors f;
    f.z_m = z;
    f.g.resize(waves_.size());
    const double a = alpha_;
    const double gauss_z = std::exp(-a * a * z * z);
    const double rsqpi = 1.0 / std::sqrt(constants::pi);
    const double pre = 1.0 / (2.0 * area_);  // (1/(4 pi)) (pi / A) x 2 (half plane)
    for (std::size_t w = 0; w < waves_.size(); ++w) {
      const double k = waves_[w].k;
      const double gk = waves_[w].gauss * gauss_z;
      const double h = k / (2.0 * a);
      const double ep = detail::exp_times_erfc(k * z, h + a * z, gk);
      const double em = detail::exp_times_erfc(-k * z, h - a * z, gk);
      const double g0 = ep + em;
      const double g1 = k * (ep - em);
      const double g2 = k * k * g0 - 4.0 * a * k * rsqpi * gk;
      const double g3 = k * k * g1 + 8.0 * a * a * a * k * z * rsqpi * gk;
      const double inv_k = pre / k;
      f.g[w] = {g0 * inv_k, g1 * inv_k, g2 * inv_k, g3 * inv_k};
    }
    return f;
  }

  /// R(d) = T_per(d) - T(d) [1/m^3] into `tensor` (and its gradient [1/m^4] when `gradient` is
  /// not null), for d in or near the minimum-image cell; d = 0 gives sum'_n T(n).
  void remainder(const Vec3& d, Mat3& tensor, TensorGradient* gradient) const {
    remainder(d, height_factors(d.z()), tensor, gradient);
  }
  /// The same with the height factors of d.z() computed beforehand.
  void remainder(const Vec3& d, const HeightFactors& factors, Mat3& tensor,
                 TensorGradient* gradient) const noexcept {
    constexpr double inv_4pi = 1.0 / (4.0 * constants::pi);
    tensor.setZero();
    TensorGradient g;
    // Real space: the images n != 0 within the cutoff, erfc-screened.
    for (int ix = -images_x_; ix <= images_x_; ++ix) {
      for (int iy = -images_y_; iy <= images_y_; ++iy) {
        if (ix == 0 && iy == 0) continue;
        const Vec3 e(d.x() + ix * lx_, d.y() + iy * ly_, d.z());
        const double r_sq = e.squaredNorm();
        if (r_sq >= cutoff_ * cutoff_) continue;
        const Radial f = screened(std::sqrt(r_sq));
        add_radial_tensor(e, f.s, f.ss, inv_4pi, tensor);
        if (gradient != nullptr) add_radial_gradient(e, f.ss, f.sss, inv_4pi, g);
      }
    }
    // d itself: erfc/r - 1/r = -erf(alpha r)/r.
    {
      const Radial f = smooth(d.norm());
      add_radial_tensor(d, -f.s, -f.ss, inv_4pi, tensor);
      if (gradient != nullptr) add_radial_gradient(d, -f.ss, -f.sss, inv_4pi, g);
    }
    add_reciprocal(d, factors, tensor, gradient != nullptr ? &g : nullptr);
    // k = 0: the smeared layer (slab demagnetization).
    const double z = d.z();
    const double layer =
        std::exp(-alpha_ * alpha_ * z * z) * std::sqrt(constants::pi) * alpha_ / area_ * inv_4pi;
    tensor(2, 2) += -4.0 * layer;
    if (gradient != nullptr) {
      g.component[9] += 8.0 * alpha_ * alpha_ * z * layer;
      *gradient = g;
    }
  }

  /// T_per(d) [1/m^3] (and its gradient) for |d_z| > 0 from the purely spectral form of the
  /// lattice sum, phi = (2 pi / A) sum_{k != 0} cos(k . rho) e^{-k |z|} / k - 2 pi |z| / A: no
  /// real-space part, and the k = 0 term has no second derivative off the layer (a uniform sheet
  /// of dipoles has no field outside it). Converges like e^{-k |z|}: |k| <= (ln(1/eps) + 5)/|z|,
  /// so it is cheap for |z| >~ L/2 (wall images, distant layers). Any d_x, d_y.
  void far_tensor(const Vec3& d, Mat3& t, TensorGradient* gradient) const noexcept {
    t.setZero();
    if (gradient != nullptr) *gradient = TensorGradient{};
    const double z = std::abs(d.z());
    if (!(z > 0.0)) return;
    const double sign = d.z() < 0.0 ? -1.0 : 1.0;
    const double k_max = (std::log(1.0 / tolerance_) + 5.0) / z;
    const int mx_max = std::min(63, static_cast<int>(k_max * lx_ / (2.0 * constants::pi)));
    const int my_max = std::min(63, static_cast<int>(k_max * ly_ / (2.0 * constants::pi)));
    const double pre = 1.0 / area_;
    std::array<double, 10> gg{};
    for (int mx = 0; mx <= mx_max; ++mx) {
      for (int my = -my_max; my <= my_max; ++my) {
        if (mx == 0 && my <= 0) continue;
        const double kx = 2.0 * constants::pi * mx / lx_, ky = 2.0 * constants::pi * my / ly_;
        const double k = std::hypot(kx, ky);
        if (k > k_max) continue;
        const double q = kx * d.x() + ky * d.y();
        const double e = pre * std::exp(-k * z);
        const double c = std::cos(q) * e, s = std::sin(q) * e;
        t(0, 0) -= kx * kx * c / k;
        t(0, 1) -= kx * ky * c / k;
        t(1, 1) -= ky * ky * c / k;
        t(0, 2) += sign * kx * s;
        t(1, 2) += sign * ky * s;
        t(2, 2) += k * c;
        if (gradient != nullptr) {
          gg[0] += kx * kx * kx * s / k;
          gg[1] += kx * kx * ky * s / k;
          gg[2] += sign * kx * kx * c;
          gg[3] += kx * ky * ky * s / k;
          gg[4] += sign * kx * ky * c;
          gg[5] -= kx * k * s;
          gg[6] += ky * ky * ky * s / k;
          gg[7] += sign * ky * ky * c;
          gg[8] -= ky * k * s;
          gg[9] -= sign * k * k * c;
        }
      }
    }
    t(1, 0) = t(0, 1);
    t(2, 0) = t(0, 2);
    t(2, 1) = t(1, 2);
    if (gradient != nullptr) gradient->component = gg;
  }

  /// T_per(d) [1/m^3] for d not a lattice vector (point dipole plus remainder); d = 0 is the
  /// self sum sum'_n T(n). Any d: it is first reduced to the minimum image.
  [[nodiscard]] Mat3 lattice_tensor(Vec3 d) const {
    d.x() -= lx_ * std::nearbyint(d.x() / lx_);
    d.y() -= ly_ * std::nearbyint(d.y() / ly_);
    Mat3 t;
    remainder(d, t, nullptr);
    const double r_sq = d.squaredNorm();
    if (r_sq > 0.0)
      add_radial_tensor(d, -0.5 / (r_sq * std::sqrt(r_sq)), 0.75 / (r_sq * r_sq * std::sqrt(r_sq)),
                        1.0 / (4.0 * constants::pi), t);
    return t;
  }

 private:
  struct Wave {
    int mx, my;
    double kx, ky, k, gauss;  ///< gauss = exp(-k^2 / (4 alpha^2))
  };
  struct Radial {
    double s = 0.0, ss = 0.0, sss = 0.0;  ///< df/ds, d2f/ds2, d3f/ds3, s = r^2
  };

  /// f = erfc(alpha r)/r.
  [[nodiscard]] Radial screened(double r) const noexcept {
    const double a2 = alpha_ * alpha_;
    const double e = std::erfc(alpha_ * r);
    const double gs = 2.0 * alpha_ / std::sqrt(constants::pi) * std::exp(-a2 * r * r);
    const double inv_r = 1.0 / r, inv_r2 = inv_r * inv_r;
    const double b = e * inv_r2 * inv_r + gs * inv_r2;
    const double c = 3.0 * e * inv_r2 * inv_r2 * inv_r + (2.0 * a2 + 3.0 * inv_r2) * gs * inv_r2;
    const double dd =
        15.0 * e * inv_r2 * inv_r2 * inv_r2 * inv_r +
        (15.0 * inv_r2 * inv_r2 * inv_r2 + 10.0 * a2 * inv_r2 * inv_r2 + 4.0 * a2 * a2 * inv_r2) *
            gs;
    return Radial{-0.5 * b, 0.25 * c, -0.125 * dd};
  }

  /// f = erf(alpha r)/r (smooth; its Taylor series in s for alpha r < 1).
  [[nodiscard]] Radial smooth(double r) const noexcept {
    const double a2 = alpha_ * alpha_;
    const double x = a2 * r * r;
    if (x >= 1.0) {
      const Radial sc = screened(r);
      const double inv_r = 1.0 / r, inv_r2 = inv_r * inv_r;
      const double inv_r3 = inv_r2 * inv_r;
      return Radial{-0.5 * inv_r3 - sc.s, 0.75 * inv_r3 * inv_r2 - sc.ss,
                    -1.875 * inv_r3 * inv_r2 * inv_r2 - sc.sss};
    }
    // erf(alpha r)/r = (2 alpha / sqrt(pi)) sum_n (-1)^n x^n / (n! (2n + 1)).
    double s1 = 0.0, s2 = 0.0, s3 = 0.0;
    double term = 1.0;  // (-1)^n / n!
    std::array<double, 28> xp{};
    xp[0] = 1.0;
    for (std::size_t n = 1; n < xp.size(); ++n) xp[n] = xp[n - 1] * x;
    for (int n = 0; n < 26; ++n) {
      if (n > 0) term *= -1.0 / n;
      const double c = term / (2.0 * n + 1.0);
      const auto un = static_cast<std::size_t>(n);
      if (n >= 1) s1 += n * c * xp[un - 1];
      if (n >= 2) s2 += n * (n - 1.0) * c * xp[un - 2];
      if (n >= 3) s3 += n * (n - 1.0) * (n - 2.0) * c * xp[un - 3];
    }
    const double pre = 2.0 * alpha_ / std::sqrt(constants::pi);
    return Radial{pre * a2 * s1, pre * a2 * a2 * s2, pre * a2 * a2 * a2 * s3};
  }

  void add_reciprocal(const Vec3& d, const HeightFactors& factors, Mat3& t,
                      TensorGradient* g) const noexcept {
    if (waves_.empty()) return;
    // cos / sin of m theta by recurrence (theta = 2 pi d / L).
    const double tx = 2.0 * constants::pi * d.x() / lx_, ty = 2.0 * constants::pi * d.y() / ly_;
    std::array<double, 64> cx{}, sx{}, cy{}, sy{};
    const int nx = std::min(max_mx_, 63), ny = std::min(max_my_, 63);
    cx[0] = cy[0] = 1.0;
    const double c1x = std::cos(tx), s1x = std::sin(tx), c1y = std::cos(ty), s1y = std::sin(ty);
    for (int m = 1; m <= nx; ++m) {
      const auto u = static_cast<std::size_t>(m);
      cx[u] = cx[u - 1] * c1x - sx[u - 1] * s1x;
      sx[u] = sx[u - 1] * c1x + cx[u - 1] * s1x;
    }
    for (int m = 1; m <= ny; ++m) {
      const auto u = static_cast<std::size_t>(m);
      cy[u] = cy[u - 1] * c1y - sy[u - 1] * s1y;
      sy[u] = sy[u - 1] * c1y + cy[u - 1] * s1y;
    }
    double txx = 0, txy = 0, txz = 0, tyy = 0, tyz = 0, tzz = 0;
    std::array<double, 10> gg{};
    for (std::size_t wi = 0; wi < waves_.size(); ++wi) {
      const Wave& w = waves_[wi];
      const auto& gz = factors.g[wi];
      const auto ux = static_cast<std::size_t>(w.mx);
      const auto uy = static_cast<std::size_t>(std::abs(w.my));
      const double syv = w.my < 0 ? -sy[uy] : sy[uy];
      const double cq = cx[ux] * cy[uy] - sx[ux] * syv;
      const double sq = sx[ux] * cy[uy] + cx[ux] * syv;
      const double c0 = cq * gz[0], s1 = sq * gz[1], c2 = cq * gz[2];
      txx -= w.kx * w.kx * c0;
      txy -= w.kx * w.ky * c0;
      tyy -= w.ky * w.ky * c0;
      txz -= w.kx * s1;
      tyz -= w.ky * s1;
      tzz += c2;
      if (g != nullptr) {
        const double s0 = sq * gz[0], c1 = cq * gz[1], s2 = sq * gz[2], c3 = cq * gz[3];
        gg[0] += w.kx * w.kx * w.kx * s0;
        gg[1] += w.kx * w.kx * w.ky * s0;
        gg[2] -= w.kx * w.kx * c1;
        gg[3] += w.kx * w.ky * w.ky * s0;
        gg[4] -= w.kx * w.ky * c1;
        gg[5] -= w.kx * s2;
        gg[6] += w.ky * w.ky * w.ky * s0;
        gg[7] -= w.ky * w.ky * c1;
        gg[8] -= w.ky * s2;
        gg[9] += c3;
      }
    }
    t(0, 0) += txx;
    t(1, 1) += tyy;
    t(2, 2) += tzz;
    t(0, 1) += txy;
    t(1, 0) += txy;
    t(0, 2) += txz;
    t(2, 0) += txz;
    t(1, 2) += tyz;
    t(2, 1) += tyz;
    if (g != nullptr) {
      for (std::size_t c = 0; c < 10; ++c) g->component[c] += gg[c];
    }
  }

  double lx_, ly_, tolerance_, area_ = 0.0, alpha_ = 0.0, cutoff_ = 0.0;
  int images_x_ = 1, images_y_ = 1, max_mx_ = 0, max_my_ = 0;
  std::vector<Wave> waves_;
};

}  // namespace mrfluid::magnetic
