#pragma once
/// \file wall_image_sum.hpp
/// Magnetic walls as image dipoles (Magnetics II, part 4): a DipoleSum (dipole_sum.hpp) for two
/// plane walls z = z_lo, z_hi (gap h) of relative permeability mu_w, on top of the direct
/// interactions (SlabEwaldSum in a domain periodic in x and y, IsolatedSum otherwise).
///
/// A dipole m at height z above a half-space of permeability mu_w has, in the fluid, the field of
/// an image at the mirrored height with moment K P m, P = diag(-1, -1, 1),
/// K = (mu_w - 1)/(mu_w + 1) (Jackson §4.4, magnetostatic form; PHYSICS.md). Between two walls
/// the reflections repeat (PHYSICS.md): images of x_j at
///
///     z_j + 2 n h            moment K^{2|n|} m_j       (n != 0),
///     2 z_lo - z_j + 2 n h   moment K^{|2n - 1|} P m_j (all n),
///
/// truncated at order p where K^p < tolerance and, laterally isolated, where K^p / p^3 <
/// tolerance; in a periodic domain each image is a whole 2D lattice (table or, for
/// |dz| > height, the spectral lattice sum of slab_ewald.hpp, exponentially small beyond a few
/// L, where the images are cut). The images make G_ij = G_direct + sum_img T(x_i - x_img(j)) M_img
/// symmetric (the walls respond linearly), G_ii != 0 (a particle sees its own images), and add
/// the force of the image field, F_i = mu0 sum_j sum_img D(x_i - x_img(j)) : (m_i, M_img m_j)
/// (the walls take the momentum: these forces do not cancel). A sphere near a mu_w -> infinity
/// wall is attracted by its coaxial image, F = 3 mu0 m^2 / (2 pi (2 z)^4) (tested).
///
/// Slab demagnetization. Images of a laterally periodic layer carry no laterally uniform field
/// (a uniform sheet of dipoles has no field outside it), so in a periodic domain the images do
/// not change the layer's own field -M: for any K < 1 the infinite stack of image layers leaves
/// exactly H = -M (flux fixed by the semi-infinite walls). Iron pole pieces in a magnetic circuit
/// (mu_w -> infinity, K = 1) instead hold the magnetic potential difference across the gap: then
/// the layer's mean field over the gap vanishes, H = -M(z) + <M>_gap, which
/// `fixed_gap_potential = true` adds as the uniform coupling G_ij += e_z e_z^T / (A h) (A the
/// cell area). That removes the slab demagnetization (tested: the mean moment of a random layer
/// rises from about 1/(1 + 2 phi beta) to about 1/(1 - phi beta), the Lorentz value of an
/// unbounded medium). Laterally isolated, the images form a column and do this themselves.
///
/// Parameters: wall_relative_permeability mu_w >= 1 (+infinity allowed: K = 1); lower_wall_z_m,
/// upper_wall_z_m [m] (NaN: the domain's z bounds); tolerance in [1e-15, 0.1] (default 1e-8);
/// fixed_gap_potential (default false; periodic domains only); direct: the SlabEwaldSum
/// parameters; dense_max_particles (G cached densely up to this N, default 1000).

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/isolated_sum.hpp"
#include "mrfluid/magnetic/slab_ewald.hpp"
#include "mrfluid/magnetic/slab_ewald_sum.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

struct WallImageParameters {
  double wall_relative_permeability = std::numeric_limits<double>::infinity();  ///< mu_w >= 1
  double lower_wall_z_m = std::numeric_limits<double>::quiet_NaN();  ///< NaN: domain lo z
  double upper_wall_z_m = std::numeric_limits<double>::quiet_NaN();  ///< NaN: domain hi z
  double tolerance = 1e-8;           ///< image truncation, [1e-15, 0.1]
  bool fixed_gap_potential = false;  ///< iron circuit: no slab demagnetization (periodic only)
  SlabEwaldParameters direct{};      ///< the direct (periodic) part
  Index dense_max_particles = 1000;  ///< largest N for which G is cached densely

  void validate() const {
    if (!(wall_relative_permeability >= 1.0)) {
      throw InvalidArgument("WallImageParameters::wall_relative_permeability",
                            mrfluid::detail::format_value(wall_relative_permeability),
                            "a value >= 1 (infinity allowed)");
    }
    require_in_range("WallImageParameters::tolerance", tolerance, 1e-15, 0.1);
    direct.validate();
  }
  /// K = (mu_w - 1)/(mu_w + 1).
  [[nodiscard]] double image_strength() const noexcept {
    return std::isinf(wall_relative_permeability)
               ? 1.0
               : (wall_relative_permeability - 1.0) / (wall_relative_permeability + 1.0);
  }
};

template <DipoleKernel Kernel = VolumeAveragedDipole>
class WallImageSum {
 public:
  using kernel_type = Kernel;
  using Parameters = WallImageParameters;

  WallImageSum() : WallImageSum(Parameters{}) {}
  explicit WallImageSum(const Parameters& parameters, Kernel kernel = Kernel{})
      : parameters_(parameters), slab_(parameters.direct, kernel), isolated_(kernel) {
    parameters_.validate();
  }
  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }

  void prepare(const Particles& particles, const Domain& domain, const StepContext& ctx) {
    periodic_ = domain.periodic(axis::x) && domain.periodic(axis::y);
    lo_ = std::isnan(parameters_.lower_wall_z_m) ? domain.lo().z() : parameters_.lower_wall_z_m;
    hi_ = std::isnan(parameters_.upper_wall_z_m) ? domain.hi().z() : parameters_.upper_wall_z_m;
    valid_ = hi_ > lo_ && !domain.periodic(axis::z);
    if (!valid_) {
      ctx.flag(
          "WallImageSum needs a domain bounded in z and upper_wall_z_m > lower_wall_z_m; "
          "gap [m]",
          -1, -1, hi_ - lo_, Severity::error);
      return;
    }
    if (periodic_) {
      slab_.prepare(particles, domain, ctx);
      const Vec3 l = domain.length();
      // exact comparison: the lattice is a cache keyed by the periods
      if (!ewald_ || std::not_equal_to<>{}(ewald_->period_x_m(), l.x()) ||
          std::not_equal_to<>{}(ewald_->period_y_m(), l.y())) {
        ewald_.emplace(l.x(), l.y(), std::max(1e-15, parameters_.tolerance));
      }
      table_height_ = l.z();
      area_ = l.x() * l.y();
    } else {
      isolated_.prepare(particles, domain, ctx);
    }
    build_images(domain);
    const Index n = particles.size();
    dense_valid_ = false;
    if (n <= parameters_.dense_max_particles) {
      assemble_uncached(particles, domain, dense_);
      dense_valid_ = true;
    }
  }

  void apply(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
             std::span<Vec3> field_A_m) const noexcept {
    const Index n = particles.size();
    if (!valid_) {
      for (Index i = 0; i < n; ++i) field_A_m[i].setZero();
      return;
    }
    if (dense_valid_) {
      const auto size = static_cast<Eigen::Index>(3 * n);
      Eigen::Map<const Eigen::VectorXd> m(flat_data(moment_A_m2), size);
      Eigen::Map<Eigen::VectorXd> h(flat_data(field_A_m), size);
      h.noalias() = dense_ * m;
      return;
    }
    if (periodic_) {
      slab_.apply(particles, domain, moment_A_m2, field_A_m);
    } else {
      isolated_.apply(particles, domain, moment_A_m2, field_A_m);
    }
    const auto x = particles.position();
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j < n; ++j) {
        for (const Image& img : images_) {
          field_A_m[i] += image_tensor(domain, x[i], x[j], img) * img.map(moment_A_m2[j]);
        }
      }
    }
    add_uniform(moment_A_m2, field_A_m);
  }

  void assemble(const Particles& particles, const Domain& domain, Eigen::MatrixXd& g) const {
    if (dense_valid_) {
      g = dense_;
      return;
    }
    assemble_uncached(particles, domain, g);
  }

  double add_forces(const Particles& particles, const Domain& domain,
                    std::span<const Vec3> moment_A_m2, std::span<Vec3> force_N,
                    const StepContext& ctx) const noexcept {
    if (!valid_) return 0.0;
    double energy_J = periodic_
                          ? slab_.add_forces(particles, domain, moment_A_m2, force_N, ctx)
                          : isolated_.add_forces(particles, domain, moment_A_m2, force_N, ctx);
    const auto x = particles.position();
    const Index n = particles.size();
    for (Index i = 0; i < n; ++i) {
      Vec3 field_i = Vec3::Zero();
      for (Index j = 0; j < n; ++j) {
        for (const Image& img : images_) {
          Mat3 t;
          TensorGradient d;
          image_tensor(domain, x[i], x[j], img, t, &d);
          const Vec3 mj = img.map(moment_A_m2[j]);
          field_i += t * mj;
          force_N[i] += d.force_on_i(moment_A_m2[i], mj);
        }
      }
      energy_J -= 0.5 * constants::mu0 * moment_A_m2[i].dot(field_i);
    }
    if (uniform_coupling_ > 0.0) {
      double mz = 0.0;
      for (Index i = 0; i < n; ++i) mz += moment_A_m2[i].z();
      energy_J -= 0.5 * constants::mu0 * uniform_coupling_ * mz * mz;
    }
    return energy_J;
  }

  /// The number of image layers per particle in use (after `prepare`).
  [[nodiscard]] std::size_t image_count() const noexcept { return images_.size(); }

 private:
  struct Image {
    bool reflected = false;  ///< P applied (odd number of reflections)
    double offset_m = 0.0;   ///< z_img = offset + (reflected ? -z_j : z_j)
    double strength = 0.0;   ///< K^p
    [[nodiscard]] Vec3 map(const Vec3& m) const noexcept {
      return reflected ? Vec3(-strength * m.x(), -strength * m.y(), strength * m.z())
                       : Vec3(strength * m);
    }
    [[nodiscard]] double height(double z_j) const noexcept {
      return reflected ? offset_m - z_j : offset_m + z_j;
    }
  };

  void build_images(const Domain& domain) {
    images_.clear();
    const double k = parameters_.image_strength();
    const double h = hi_ - lo_;
    const double tol = parameters_.tolerance;
    uniform_coupling_ = parameters_.fixed_gap_potential && periodic_ ? 1.0 / (area_ * h) : 0.0;
    if (!(k > 0.0)) return;
    // Highest order: K^p < tol; laterally isolated also K^p / p^3 < tol; periodic: layers
    // farther than L ln(1/tol) / (2 pi) (+ the gap) carry an exponentially small field.
    int p_max = 2000;
    if (k < 1.0) p_max = std::min(p_max, static_cast<int>(std::ceil(std::log(tol) / std::log(k))));
    if (periodic_) {
      const double l = std::min(domain.length().x(), domain.length().y());
      p_max = std::min(
          p_max,
          static_cast<int>(std::ceil(l * std::log(1.0 / tol) / (2.0 * constants::pi * h))) + 2);
    } else {
      p_max = std::min(p_max, static_cast<int>(std::ceil(std::cbrt(1.0 / tol))) + 1);
    }
    for (int p = 1; p <= p_max; ++p) {
      const double strength = std::pow(k, p);
      if (p % 2 == 0) {  // translates z_j + 2 n h, |n| = p / 2
        const int n = p / 2;
        images_.push_back(Image{false, 2.0 * n * h, strength});
        images_.push_back(Image{false, -2.0 * n * h, strength});
      } else {  // reflections 2 z_lo - z_j + 2 n h with |2n - 1| = p: n = (1 +- p)/2
        images_.push_back(Image{true, 2.0 * lo_ + (1 + p) * h, strength});
        images_.push_back(Image{true, 2.0 * lo_ + (1 - p) * h, strength});
      }
    }
  }

  /// The tensor (and gradient) of one image layer of j seen at x_i: point dipole, laterally
  /// periodic when the domain is.
  void image_tensor(const Domain& domain, const Vec3& xi, const Vec3& xj, const Image& img, Mat3& t,
                    TensorGradient* g) const noexcept {
    Vec3 d = xi - Vec3(xj.x(), xj.y(), img.height(xj.z()));
    if (d.squaredNorm() == 0.0) {  // a centre on a wall: no image interaction
      t.setZero();
      if (g != nullptr) *g = TensorGradient{};
      return;
    }
    if (!periodic_) {
      t = dipole_field_tensor(d);
      if (g != nullptr) *g = point_dipole_gradient(d);
      return;
    }
    d = domain.minimum_image(d);
    if (std::abs(d.z()) <= table_height_) {
      slab_.smooth(d, t, g);
      t += dipole_field_tensor(d);
      if (g != nullptr) *g += point_dipole_gradient(d);
    } else {
      ewald_->far_tensor(d, t, g);
    }
  }
  [[nodiscard]] Mat3 image_tensor(const Domain& domain, const Vec3& xi, const Vec3& xj,
                                  const Image& img) const noexcept {
    Mat3 t;
    image_tensor(domain, xi, xj, img, t, nullptr);
    return t;
  }

  void add_uniform(std::span<const Vec3> m, std::span<Vec3> field) const noexcept {
    if (!(uniform_coupling_ > 0.0)) return;
    double mz = 0.0;
    for (const Vec3& v : m) mz += v.z();
    for (Vec3& f : field) f.z() += uniform_coupling_ * mz;
  }

  void assemble_uncached(const Particles& particles, const Domain& domain,
                         Eigen::MatrixXd& g) const {
    if (periodic_) {
      slab_.assemble(particles, domain, g);
    } else {
      isolated_.assemble(particles, domain, g);
    }
    const auto x = particles.position();
    const Index n = particles.size();
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j < n; ++j) {
        Mat3 block = Mat3::Zero();
        for (const Image& img : images_) {
          const Vec3 map(img.reflected ? -img.strength : img.strength,
                         img.reflected ? -img.strength : img.strength, img.strength);
          block += image_tensor(domain, x[i], x[j], img) * map.asDiagonal();
        }
        block(2, 2) += uniform_coupling_;
        g.template block<3, 3>(static_cast<Eigen::Index>(3 * i),
                               static_cast<Eigen::Index>(3 * j)) += block;
      }
    }
  }

  Parameters parameters_;
  SlabEwaldSum<Kernel> slab_;
  IsolatedSum<Kernel> isolated_;
  std::optional<SlabEwald> ewald_;
  std::vector<Image> images_;
  Eigen::MatrixXd dense_;
  double lo_ = 0.0, hi_ = 0.0, table_height_ = 0.0, area_ = 1.0, uniform_coupling_ = 0.0;
  bool periodic_ = false, valid_ = false, dense_valid_ = false;
};

static_assert(DipoleSum<WallImageSum<PointDipole>>);

}  // namespace mrfluid::magnetic
