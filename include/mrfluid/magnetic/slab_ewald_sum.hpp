#pragma once
/// \file slab_ewald_sum.hpp
/// The converged long-range treatment of the paper's cell (periodic in x and y, bounded in z): a
/// DipoleSum (dipole_sum.hpp) whose interaction matrix holds every lateral periodic image,
///
///     G_ij = T_kernel(d_ij) + R(d_ij),   G_ii = R(0) = sum'_n T(n),   d_ij = minimum image,
///
/// T_kernel the pair's own dipole kernel at its minimum-image separation (point dipole, or the
/// overlap-regularised VolumeAveragedDipole, exact outside contact) and R = T_per - T the smooth
/// rest of the 2D Ewald lattice sum (slab_ewald.hpp): all other images, the slab's own
/// demagnetization (its k = 0 term) and the self images of each particle (G_ii != 0, so a
/// particle is polarized by its own images). Forces add the kernel's pair force and
/// mu0 D(x_i - x_j) : m_i m_j with D = grad R (tensor_gradient.hpp); the energy is
/// -(mu0/2) sum_i m_i . (G m)_i.
///
/// R is evaluated from a trilinear table (slab_ewald_table.hpp, built once per lattice in
/// `prepare`) or, with `table_cells_per_period = 0`, by the direct Ewald sum for every pair (the
/// slow reference). For N <= `dense_max_particles`, `prepare` assembles G once per evaluation
/// and `apply` is a dense symmetric product (72 N^2 bytes); above, `apply` recomputes every pair.
/// Measured error and cost: docs/long_range_report.md.
///
/// Parameters: tolerance eps of the Ewald sum [-] in [1e-15, 1e-3] (default 1e-12);
/// table_cells_per_period n (0, or >= 2; default 64: grid spacing L/64); dense_max_particles.
/// The domain must be periodic in x and y and bounded in z (else an error flag); the table
/// covers |z_i - z_j| <= the domain's height.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/slab_ewald.hpp"
#include "mrfluid/magnetic/slab_ewald_table.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"

#include <Eigen/Core>

#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

struct SlabEwaldParameters {
  double tolerance = 1e-12;            ///< relative truncation of the Ewald sums, [1e-15, 1e-3]
  Index table_cells_per_period = 64;   ///< 0: direct Ewald sum per pair; else >= 2
  Index dense_max_particles = 1000;    ///< largest N for which G is cached densely

  void validate() const {
    require_in_range("SlabEwaldParameters::tolerance", tolerance, 1e-15, 1e-3);
    if (table_cells_per_period == 1) {
      throw InvalidArgument("SlabEwaldParameters::table_cells_per_period", "1",
                            "0 (direct Ewald sums) or an integer >= 2");
    }
  }
};

template <DipoleKernel Kernel = VolumeAveragedDipole>
class SlabEwaldSum {
 public:
  using kernel_type = Kernel;
  using Parameters = SlabEwaldParameters;

  SlabEwaldSum() : SlabEwaldSum(Parameters{}) {}
  explicit SlabEwaldSum(const Parameters& parameters, Kernel kernel = Kernel{})
      : parameters_(parameters), kernel_(std::move(kernel)) {
    parameters_.validate();
  }
  [[nodiscard]] const Kernel& kernel() const noexcept { return kernel_; }
  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }

  void prepare(const Particles& particles, const Domain& domain, const StepContext& ctx) {
    valid_ = domain.periodic(axis::x) && domain.periodic(axis::y) && !domain.periodic(axis::z);
    dense_valid_ = false;
    if (!valid_) {
      ctx.flag(
          "SlabEwaldSum needs a domain periodic in x and y and bounded in z; periodic axes "
          "(digits x y z)",
          -1, -1,
          100.0 * domain.periodic(axis::x) + 10.0 * domain.periodic(axis::y) +
              1.0 * domain.periodic(axis::z),
          Severity::error);
      return;
    }
    ensure_lattice(domain);
    const Index n = particles.size();
    scratch_.resize(n);
    if (n <= parameters_.dense_max_particles) {
      build(particles, domain, dense_);
      dense_valid_ = true;
    }
  }

  void apply(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
             std::span<Vec3> field_A_m) const noexcept {
    const Index n = particles.size();
    if (!valid_ || !lattice_) {
      for (Index i = 0; i < n; ++i) field_A_m[i].setZero();
      return;
    }
    if (dense_valid_) {
      const auto size = static_cast<Eigen::Index>(3 * n);
      Eigen::Map<const Eigen::VectorXd> m(moment_A_m2.data()->data(), size);
      Eigen::Map<Eigen::VectorXd> h(field_A_m.data()->data(), size);
      h.noalias() = dense_.selfadjointView<Eigen::Lower>() * m;
      return;
    }
    const auto x = particles.position();
    const auto a = particles.radius();
    for (Index i = 0; i < n; ++i) field_A_m[i] = lattice_->self * moment_A_m2[i];
    for (Index i = 0; i < n; ++i) {
      Vec3 field_i = Vec3::Zero();
      for (Index j = i + 1; j < n; ++j) {
        const Mat3 t = pair_tensor(domain.minimum_image(x[j] - x[i]), a[i], a[j]);
        field_i += t * moment_A_m2[j];
        field_A_m[j] += t * moment_A_m2[i];
      }
      field_A_m[i] += field_i;
    }
  }

  void assemble(const Particles& particles, const Domain& domain, Eigen::MatrixXd& g) const {
    if (dense_valid_) {
      g = dense_;
      g.template triangularView<Eigen::StrictlyUpper>() = dense_.transpose();
      return;
    }
    if (!valid_ || !lattice_) {
      const auto size = static_cast<Eigen::Index>(3 * particles.size());
      g.setZero(size, size);
      return;
    }
    build(particles, domain, g);
    g.template triangularView<Eigen::StrictlyUpper>() = g.transpose();
  }

  double add_forces(const Particles& particles, const Domain& domain,
                    std::span<const Vec3> moment_A_m2, std::span<Vec3> force_N,
                    const StepContext& ctx) const noexcept {
    if (!valid_ || !lattice_) return 0.0;
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto id = particles.id();
    const Index n = particles.size();
    double energy_J = 0.0;
    for (Index i = 0; i < n; ++i) {
      Vec3 force_i = Vec3::Zero();
      const Vec3& mi = moment_A_m2[i];
      if (!dense_valid_) energy_J -= 0.5 * constants::mu0 * mi.dot(lattice_->self * mi);
      for (Index j = i + 1; j < n; ++j) {
        const Vec3& mj = moment_A_m2[j];
        const Vec3 d = domain.minimum_image(x[j] - x[i]);
        const double r = d.norm();
        if (r == 0.0) {
          if (mi.squaredNorm() > 0.0 || mj.squaredNorm() > 0.0) {
            ctx.flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j], 0.0,
                     Severity::error);
          }
          continue;
        }
        const Vec3 unit = d / r;
        const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
        Mat3 smooth_t;
        TensorGradient smooth_g;
        smooth(-d, smooth_t, &smooth_g);
        const Vec3 f = c.force_on_i(unit, r, mi, mj) + smooth_g.force_on_i(mi, mj);
        force_i += f;
        force_N[j] -= f;
        if (!dense_valid_) {
          energy_J += c.energy(unit, mi, mj) - constants::mu0 * mi.dot(smooth_t * mj);
        }
      }
      force_N[i] += force_i;
    }
    if (dense_valid_) {
      const auto size = static_cast<Eigen::Index>(3 * n);
      Eigen::Map<const Eigen::VectorXd> m(moment_A_m2.data()->data(), size);
      Eigen::Map<Eigen::VectorXd> h(scratch_.data()->data(), size);
      h.noalias() = dense_.selfadjointView<Eigen::Lower>() * m;
      energy_J = -0.5 * constants::mu0 * m.dot(h);
    }
    return energy_J;
  }

  /// The smooth part R(d) of the lattice tensor (and its gradient when `gradient` is not null)
  /// at a minimum-image separation d, as this sum evaluates it (table or direct). Valid after
  /// `prepare` on a slab domain.
  void smooth(const Vec3& d, Mat3& tensor, TensorGradient* gradient) const noexcept {
    if (lattice_->table) {
      tensor = lattice_->table->tensor(d);
      if (gradient != nullptr) *gradient = lattice_->table->gradient(d);
    } else {
      lattice_->ewald.remainder(d, tensor, gradient);
    }
  }
  /// G_ii = sum'_n T(n) [1/m^3] (valid after `prepare`).
  [[nodiscard]] Mat3 self_tensor() const noexcept { return lattice_ ? lattice_->self : Mat3::Zero(); }

 private:
  struct Lattice {
    SlabEwald ewald;
    std::optional<SlabEwaldTable> table;
    double height_m = 0.0;
    Mat3 self = Mat3::Zero();
  };

  void ensure_lattice(const Domain& domain) {
    const Vec3 l = domain.length();
    if (lattice_ && lattice_->ewald.period_x_m() == l.x() && lattice_->ewald.period_y_m() == l.y() &&
        lattice_->height_m >= l.z()) {
      return;
    }
    auto lattice = std::make_shared<Lattice>(Lattice{SlabEwald(l.x(), l.y(), parameters_.tolerance),
                                                     std::nullopt, l.z(), Mat3::Zero()});
    if (parameters_.table_cells_per_period > 0) {
      lattice->table.emplace(lattice->ewald, l.z(), parameters_.table_cells_per_period);
    }
    lattice->ewald.remainder(Vec3::Zero(), lattice->self, nullptr);
    lattice_ = std::move(lattice);
  }

  [[nodiscard]] Mat3 pair_tensor(const Vec3& d, double radius_i, double radius_j) const noexcept {
    Mat3 t;
    smooth(d, t, nullptr);
    const double r = d.norm();
    if (r > 0.0) t += kernel_.coupling(r, radius_i, radius_j).tensor(d / r);
    return t;
  }

  /// The lower triangle (and diagonal blocks) of G.
  void build(const Particles& particles, const Domain& domain, Eigen::MatrixXd& g) const {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const auto size = static_cast<Eigen::Index>(3 * n);
    g.resize(size, size);
    for (Index j = 0; j < n; ++j) {
      const auto bj = static_cast<Eigen::Index>(3 * j);
      g.template block<3, 3>(bj, bj) = lattice_->self;
      for (Index i = j + 1; i < n; ++i) {
        const auto bi = static_cast<Eigen::Index>(3 * i);
        g.template block<3, 3>(bi, bj) = pair_tensor(domain.minimum_image(x[j] - x[i]), a[i], a[j]);
      }
    }
  }

  Parameters parameters_;
  [[no_unique_address]] Kernel kernel_{};
  std::shared_ptr<const Lattice> lattice_;
  Eigen::MatrixXd dense_;
  mutable std::vector<Vec3> scratch_;
  bool valid_ = false;
  bool dense_valid_ = false;
};

static_assert(DipoleSum<SlabEwaldSum<PointDipole>>);
static_assert(DipoleSum<SlabEwaldSum<VolumeAveragedDipole>>);

}  // namespace mrfluid::magnetic
