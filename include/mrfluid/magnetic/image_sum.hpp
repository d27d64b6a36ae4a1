#pragma once
/// \file image_sum.hpp
/// Explicit periodic images within a radius plus the continuum tail (PHYSICS.md, "Long range
/// in a slab"): a DipoleSum (dipole_sum.hpp) for a domain periodic in x and y (period L_x, L_y,
/// area A), bounded in z.
///
///     G_ij = sum_{n : |rho_ij + n| < R_c} T(d_ij + n) + D_tail / A,   G_ii likewise (n != 0),
///     D_tail = diag(1/(4 R_c), 1/(4 R_c), -1/(2 R_c)),
///
/// n = (n_x L_x, n_y L_y, 0), rho the in-plane part, d_ij the minimum-image separation of x_j - x_i
/// (its own term through the pair's dipole kernel, the other images as point dipoles). The tail
/// is the field of the images beyond R_c smeared into a sheet of dipole density
/// sigma = (sum_j m_j) / A in the plane of the particle: int_{R_c}^inf 2 pi rho d rho <T> =
/// (1/(4 R_c), 1/(4 R_c), -1/(2 R_c)), the angular average of T over the in-plane directions.
/// It is position-independent, so it adds no force. The truncation error is of order
/// (h / R_c)^2 for a layer of thickness h with the tail, 1/R_c without it; measured against
/// SlabEwaldSum in docs/long_range_report.md. Matrix-free, O(N^2 (R_c / L)^2) per apply.
///
/// Parameters: image_radius_m R_c [m] > 0; continuum_tail (default true).

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"

#include <Eigen/Core>

#include <cmath>
#include <span>
#include <utility>

namespace mrfluid::magnetic {

template <DipoleKernel Kernel = VolumeAveragedDipole>
class ImageSum {
 public:
  using kernel_type = Kernel;
  struct Parameters {
    double image_radius_m = 0.0;  ///< R_c [m] > 0: images whose in-plane distance is below it
    bool continuum_tail = true;   ///< add the smeared images beyond R_c
  };

  explicit ImageSum(const Parameters& parameters, Kernel kernel = Kernel{})
      : parameters_(parameters), kernel_(std::move(kernel)) {
    require_positive("ImageSum::Parameters::image_radius_m", parameters.image_radius_m);
  }
  [[nodiscard]] const Kernel& kernel() const noexcept { return kernel_; }
  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }

  void prepare(const Particles& /*particles*/, const Domain& domain, const StepContext& ctx) {
    valid_ = domain.periodic(axis::x) && domain.periodic(axis::y) && !domain.periodic(axis::z);
    if (!valid_) {
      ctx.flag(
          "ImageSum needs a domain periodic in x and y and bounded in z; periodic axes "
          "(digits x y z)",
          -1, -1,
          100.0 * domain.periodic(axis::x) + 10.0 * domain.periodic(axis::y) +
              1.0 * domain.periodic(axis::z),
          Severity::error);
      return;
    }
    lx_ = domain.length().x();
    ly_ = domain.length().y();
    const double rc = parameters_.image_radius_m;
    images_x_ = static_cast<int>(std::ceil(rc / lx_)) + 1;
    images_y_ = static_cast<int>(std::ceil(rc / ly_)) + 1;
    tail_ = Mat3::Zero();
    if (parameters_.continuum_tail) {
      tail_.diagonal() << 0.25 / rc, 0.25 / rc, -0.5 / rc;
      tail_ /= lx_ * ly_;
    }
    self_ = tail_;
    for_each_image(Vec3::Zero(), [&](const Vec3& e, bool own) {
      if (!own) self_ += dipole_field_tensor(e);
    });
  }

  void apply(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
             std::span<Vec3> field_A_m) const noexcept {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    Vec3 total = Vec3::Zero();
    for (Index i = 0; i < n; ++i) total += moment_A_m2[i];
    for (Index i = 0; i < n; ++i) {
      field_A_m[i] =
          valid_ ? Vec3(self_ * moment_A_m2[i] + tail_ * (total - moment_A_m2[i])) : Vec3::Zero();
    }
    if (!valid_) return;
    for (Index i = 0; i < n; ++i) {
      Vec3 field_i = Vec3::Zero();
      for (Index j = i + 1; j < n; ++j) {
        const Mat3 t = images_tensor(domain.minimum_image(x[j] - x[i]), a[i], a[j]);
        field_i += t * moment_A_m2[j];
        field_A_m[j] += t * moment_A_m2[i];
      }
      field_A_m[i] += field_i;
    }
  }

  void assemble(const Particles& particles, const Domain& domain, Eigen::MatrixXd& g) const {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const auto size = static_cast<Eigen::Index>(3 * n);
    g.setZero(size, size);
    if (!valid_) return;
    for (Index i = 0; i < n; ++i) {
      const auto bi = static_cast<Eigen::Index>(3 * i);
      g.template block<3, 3>(bi, bi) = self_;
      for (Index j = i + 1; j < n; ++j) {
        const Mat3 t = images_tensor(domain.minimum_image(x[j] - x[i]), a[i], a[j]) + tail_;
        const auto bj = static_cast<Eigen::Index>(3 * j);
        g.template block<3, 3>(bi, bj) = t;
        g.template block<3, 3>(bj, bi) = t;
      }
    }
  }

  double add_forces(const Particles& particles, const Domain& domain,
                    std::span<const Vec3> moment_A_m2, std::span<Vec3> force_N,
                    const StepContext& ctx) const noexcept {
    if (!valid_) return 0.0;
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto id = particles.id();
    const Index n = particles.size();
    Vec3 total = Vec3::Zero();
    for (Index i = 0; i < n; ++i) total += moment_A_m2[i];
    double energy_J = 0.0;
    for (Index i = 0; i < n; ++i) {
      const Vec3& mi = moment_A_m2[i];
      energy_J -= 0.5 * constants::mu0 * mi.dot(self_ * mi + tail_ * (total - mi));
      Vec3 force_i = Vec3::Zero();
      for (Index j = i + 1; j < n; ++j) {
        const Vec3& mj = moment_A_m2[j];
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        if (d.squaredNorm() == 0.0 && (mi.squaredNorm() > 0.0 || mj.squaredNorm() > 0.0)) {
          ctx.flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j], 0.0,
                   Severity::error);
        }
        for_each_image(d, [&](const Vec3& e, bool own) {
          const double r = e.norm();
          if (r == 0.0) return;
          const Vec3 unit = e / r;
          const DipoleCoupling c =
              own ? kernel_.coupling(r, a[i], a[j]) : PointDipole{}.coupling(r, a[i], a[j]);
          const Vec3 f = c.force_on_i(unit, r, mi, mj);
          force_i += f;
          force_N[j] -= f;
          energy_J += c.energy(unit, mi, mj);
        });
      }
      force_N[i] += force_i;
    }
    return energy_J;
  }

 private:
  /// Calls f(e, own) for every image separation e = d + n with in-plane |e| < R_c; own marks
  /// n = 0.
  template <class F>
  void for_each_image(const Vec3& d, F&& f) const {
    const double rc_sq = parameters_.image_radius_m * parameters_.image_radius_m;
    for (int ix = -images_x_; ix <= images_x_; ++ix) {
      const double ex = d.x() + ix * lx_;
      for (int iy = -images_y_; iy <= images_y_; ++iy) {
        const double ey = d.y() + iy * ly_;
        if (ex * ex + ey * ey >= rc_sq) continue;
        f(Vec3(ex, ey, d.z()), ix == 0 && iy == 0);
      }
    }
  }

  [[nodiscard]] Mat3 images_tensor(const Vec3& d, double radius_i, double radius_j) const noexcept {
    Mat3 t = Mat3::Zero();
    for_each_image(d, [&](const Vec3& e, bool own) {
      const double r = e.norm();
      if (r == 0.0) return;
      const DipoleCoupling c =
          own ? kernel_.coupling(r, radius_i, radius_j) : PointDipole{}.coupling(r, 0.0, 0.0);
      t += c.tensor(e / r);
    });
    return t;
  }

  Parameters parameters_;
  [[no_unique_address]] Kernel kernel_{};
  double lx_ = 1.0, ly_ = 1.0;
  int images_x_ = 1, images_y_ = 1;
  Mat3 tail_ = Mat3::Zero(), self_ = Mat3::Zero();
  bool valid_ = false;
};

static_assert(DipoleSum<ImageSum<PointDipole>>);

}  // namespace mrfluid::magnetic
