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
/// (72 N^2 bytes) together with every pair's force gradient (the kernel's less grad R, 40 N^2
/// bytes), `apply` is a dense symmetric product and the force pass contracts the stored gradients
/// (the kernel is evaluated again only for a pair whose kernel gradient is not fully symmetric,
/// e.g. overlapping spheres); above, every call recomputes every pair. Particles are taken in order of height (table locality), and G is stored in that order
/// (its columns are written contiguously; dense_interaction_matrix.hpp holds it and does the
/// product). N = 362: 8.6 ms per whole field evaluation against
/// 6.2 ms for IsolatedSum (before the float table and threads; docs/parallel.md).
/// Threads (core/parallel.hpp): `prepare` splits the columns of G, `apply` panels of columns and
/// the force pass rows of pairs over the threads, with per-thread buffers added in thread order
/// (a fixed thread count repeats bit for bit). The non-dense path (N > dense_max_particles)
/// runs on one thread.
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
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dense_interaction_matrix.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/slab_ewald.hpp"
#include "mrfluid/magnetic/slab_ewald_table.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

struct SlabEwaldParameters {
  double tolerance = 1e-12;           ///< relative truncation of the Ewald sums, [1e-15, 1e-3]
  Index table_cells_per_period = 64;  ///< 0: direct Ewald sum per pair; else >= 2
  Index dense_max_particles = 1000;   ///< largest N for which G is cached densely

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
    try {
      ensure_lattice(domain);
    } catch (const InvalidArgument&) {  // a period ratio the Ewald sum does not cover
      valid_ = false;
      ctx.flag("SlabEwaldSum: the cell's period ratio L_x / L_y is outside about 1/5 ... 5", -1, -1,
               domain.length().x() / domain.length().y(), Severity::error);
      return;
    }
    const Index n = particles.size();
    scratch_.resize(n);
    period_x_ = domain.length().x();
    period_y_ = domain.length().y();
    inverse_period_x_ = 1.0 / period_x_;
    inverse_period_y_ = 1.0 / period_y_;
    order_.resize(n);
    for (Index i = 0; i < n; ++i) order_[i] = i;
    const auto z = particles.position();
    std::sort(order_.begin(), order_.end(), [&](Index u, Index v) { return z[u].z() < z[v].z(); });
    if (n <= parameters_.dense_max_particles) {
      build(particles, dense_.write(order_), &pair_gradient_, &generic_pair_);
      dense_valid_ = true;
    }
  }

  void apply(const Particles& particles, const Domain& /*domain*/,
             std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m) const noexcept {
    const Index n = particles.size();
    if (!valid_ || !lattice_) {
      for (Index i = 0; i < n; ++i) field_A_m[i].setZero();
      return;
    }
    if (dense_valid_) {
      dense_.multiply(moment_A_m2, field_A_m, parallel_min_particles);
      return;
    }
    const auto x = particles.position();
    const auto a = particles.radius();
    for (Index i = 0; i < n; ++i) field_A_m[i] = lattice_->self * moment_A_m2[i];
    for (Index i = 0; i < n; ++i) {
      Vec3 field_i = Vec3::Zero();
      for (Index j = i + 1; j < n; ++j) {
        const Mat3 t = pair_tensor(separation(x[i], x[j]), a[i], a[j]);
        field_i += t * moment_A_m2[j];
        field_A_m[j] += t * moment_A_m2[i];
      }
      field_A_m[i] += field_i;
    }
  }

  void assemble(const Particles& particles, const Domain& /*domain*/, Eigen::MatrixXd& g) const {
    const Index n = particles.size();
    const auto size = static_cast<Eigen::Index>(3 * n);
    if (!valid_ || !lattice_) {
      g.setZero(size, size);
      return;
    }
    const Eigen::MatrixXd* sorted = &dense_.stored();
    Eigen::MatrixXd built;
    if (!dense_valid_) {
      build(particles, built);
      sorted = &built;
    }
    // Back from the order of height to the particles' order, both triangles.
    g.resize(size, size);
    for (Index oj = 0; oj < n; ++oj) {
      const auto cj = static_cast<Eigen::Index>(3 * order_[oj]);
      for (Index oi = oj; oi < n; ++oi) {
        const auto ci = static_cast<Eigen::Index>(3 * order_[oi]);
        const Mat3 block = sorted->template block<3, 3>(static_cast<Eigen::Index>(3 * oi),
                                                        static_cast<Eigen::Index>(3 * oj));
        g.template block<3, 3>(ci, cj) = block;
        g.template block<3, 3>(cj, ci) = block.transpose();
      }
    }
  }

  double add_forces(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
                    std::span<Vec3> force_N, const StepContext& ctx) const noexcept {
    return force_pass(particles, domain, moment_A_m2, force_N, ctx, true);
  }
  /// add_forces without the energy, whose dense product (-(mu0/2) m . G m) costs as much as a
  /// field `apply` (NearFieldUpdate's far forces use it).
  void add_forces_without_energy(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
                                 std::span<Vec3> force_N, const StepContext& ctx) const noexcept {
    static_cast<void>(force_pass(particles, domain, moment_A_m2, force_N, ctx, false));
  }

  /// field[i] += the first-order change of sum_j G_ij m_j [A/m] when the particles move from the
  /// prepared positions by `displacement_m` [m] (G's derivative at `prepare`, the moments as
  /// given; the self blocks do not change): per pair, dG_ij / dd . (dx_j - dx_i). The dense mode
  /// contracts the stored pair gradients; a pair without one (coincident centres, a kernel
  /// gradient not symmetric) and the direct mode take grad R and the kernel's
  /// DipoleCoupling::field_change. NearFieldUpdate's far_motion uses it (an optional DipoleSum
  /// member, dipole_sum.hpp).
  void add_motion_field(const Particles& particles, const Domain& /*domain*/, std::span<const Vec3> displacement_m,
                        std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m) const {
    if (!valid_ || !lattice_) return;
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const int threads = parallel::threads_for(n, parallel_min_particles);
    force_buffers_.reset(threads, n, Vec3::Zero());
    MRFLUID_OMP(parallel num_threads(threads))
    {
      const int thread = parallel::thread_id();
      const int thread_total = parallel::thread_count();
      Vec3* field = force_buffers_.of(thread);
      for (Index oi = static_cast<Index>(thread); oi < n; oi += static_cast<Index>(thread_total)) {
        const Index i = order_[oi];
        Vec3 field_i = Vec3::Zero();
        const Vec3& mi = moment_A_m2[i];
        std::size_t pair = row_offset(oi, n);
        for (Index oj = oi + 1; oj < n; ++oj) {
          const Index j = order_[oj];
          const Vec3& mj = moment_A_m2[j];
          const Vec3 delta = displacement_m[j] - displacement_m[i];
          const std::size_t this_pair = pair++;
          if (dense_valid_ && !generic_pair_[this_pair]) {  // stored: -dG/dd
            const TensorGradient& g = pair_gradient_[this_pair];
            field_i -= g.contract(mj, delta);
            field[j] -= g.contract(mi, delta);
            continue;
          }
          Vec3 to_i, to_j;
          generic_motion(x[i], x[j], a[i], a[j], mi, mj, delta, dense_valid_ ? &pair_gradient_[this_pair] : nullptr, to_i,
                         to_j);
          field_i += to_i;
          field[j] += to_j;
        }
        field[i] += field_i;
      }
      MRFLUID_OMP(barrier)
      const parallel::Range rows = parallel::block_of(n, thread, thread_total);
      force_buffers_.reduce_into(field_A_m, rows.begin, rows.end);
    }
  }

  /// add_forces_without_energy and add_motion_field for the same moments in one pass: the dense
  /// mode reads each stored pair gradient once (NearFieldUpdate's far forces and far motion at
  /// its products); otherwise the two passes.
  void add_forces_and_motion_field(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
                                   std::span<const Vec3> displacement_m, std::span<Vec3> force_N,
                                   std::span<Vec3> field_A_m, const StepContext& ctx) const {
    if (!valid_ || !lattice_) return;
    if (!dense_valid_) {
      add_forces_without_energy(particles, domain, moment_A_m2, force_N, ctx);
      add_motion_field(particles, domain, displacement_m, moment_A_m2, field_A_m);
      return;
    }
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto id = particles.id();
    const Index n = particles.size();
    const int threads = parallel::threads_for(n, parallel_min_particles);
    force_buffers_.reset(threads, n, Vec3::Zero());
    field_buffers_.reset(threads, n, Vec3::Zero());
    thread_flags_.reset(threads);
    MRFLUID_OMP(parallel num_threads(threads))
    {
      const int thread = parallel::thread_id();
      const int thread_total = parallel::thread_count();
      const StepContext local_ctx = thread_flags_.context(ctx, thread);
      Vec3* force = force_buffers_.of(thread);
      Vec3* field = field_buffers_.of(thread);
      for (Index oi = static_cast<Index>(thread); oi < n; oi += static_cast<Index>(thread_total)) {
        const Index i = order_[oi];
        Vec3 force_i = Vec3::Zero(), field_i = Vec3::Zero();
        const Vec3& mi = moment_A_m2[i];
        std::size_t pair = row_offset(oi, n);
        for (Index oj = oi + 1; oj < n; ++oj) {
          const Index j = order_[oj];
          const Vec3& mj = moment_A_m2[j];
          const Vec3 delta = displacement_m[j] - displacement_m[i];
          const std::size_t this_pair = pair++;
          const TensorGradient& g = pair_gradient_[this_pair];
          if (!generic_pair_[this_pair]) {  // the pair's whole gradient, -dG/dd
            const Vec3 f = g.force_on_i(mi, mj);
            force_i += f;
            force[j] -= f;
            field_i -= g.contract(mj, delta);
            field[j] -= g.contract(mi, delta);
            continue;
          }
          Vec3 to_i, to_j;
          generic_motion(x[i], x[j], a[i], a[j], mi, mj, delta, &g, to_i, to_j);
          field_i += to_i;
          field[j] += to_j;
          const Vec3 d = separation(x[i], x[j]);
          const double r = d.norm();
          if (r == 0.0) {
            if (mi.squaredNorm() > 0.0 || mj.squaredNorm() > 0.0) {
              local_ctx.flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j], 0.0, Severity::error);
            }
            continue;
          }
          const Vec3 f = kernel_.coupling(r, a[i], a[j]).force_on_i(d / r, r, mi, mj) - g.force_on_i(mi, mj);
          force_i += f;
          force[j] -= f;
        }
        force[i] += force_i;
        field[i] += field_i;
      }
      MRFLUID_OMP(barrier)
      const parallel::Range rows = parallel::block_of(n, thread, thread_total);
      force_buffers_.reduce_into(force_N, rows.begin, rows.end);
      field_buffers_.reduce_into(field_A_m, rows.begin, rows.end);
    }
    thread_flags_.merge_into(ctx);
  }

  /// The smooth part R(d) of the lattice tensor (and its gradient when `gradient` is not null)
  /// at a minimum-image separation d, as this sum evaluates it (table or direct). Valid after
  /// `prepare` on a slab domain.
  void smooth(const Vec3& d, Mat3& tensor, TensorGradient* gradient) const noexcept {
    if (lattice_->table) {
      if (gradient != nullptr) {
        lattice_->table->tensor_and_gradient(d, tensor, *gradient);
      } else {
        tensor = lattice_->table->tensor(d);
      }
    } else {
      lattice_->ewald.remainder(d, tensor, gradient);
    }
  }
  /// grad R(d) [1/m^4] at a minimum-image separation d (valid after `prepare`).
  [[nodiscard]] TensorGradient smooth_gradient(const Vec3& d) const noexcept {
    if (lattice_->table) return lattice_->table->gradient(d);
    Mat3 t;
    TensorGradient g;
    lattice_->ewald.remainder(d, t, &g);
    return g;
  }
  /// G_ii = sum'_n T(n) [1/m^3] (valid after `prepare`).
  [[nodiscard]] Mat3 self_tensor() const noexcept {
    return lattice_ ? lattice_->self : Mat3::Zero();
  }

 private:
  /// The force pass (add_forces), with the dense mode's energy product only when `with_energy`.
  double force_pass(const Particles& particles, const Domain& /*domain*/, std::span<const Vec3> moment_A_m2,
                    std::span<Vec3> force_N, const StepContext& ctx, bool with_energy) const noexcept {
    if (!valid_ || !lattice_) return 0.0;
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto id = particles.id();
    const Index n = particles.size();
    // Rows (in order of height, as `build` stored the gradients) split over the threads; each
    // thread sums its forces into its own buffer, reduced in thread order.
    const int threads = parallel::threads_for(n, parallel_min_particles);
    force_buffers_.reset(threads, n, Vec3::Zero());
    thread_flags_.reset(threads);
    partial_energy_.assign(static_cast<std::size_t>(threads), 0.0);
    MRFLUID_OMP(parallel num_threads(threads))
    {
      const int thread = parallel::thread_id();
      const int thread_total = parallel::thread_count();
      const StepContext local_ctx = thread_flags_.context(ctx, thread);
      Vec3* force = force_buffers_.of(thread);
      double energy_J = 0.0;
      for (Index oi = static_cast<Index>(thread); oi < n; oi += static_cast<Index>(thread_total)) {
        const Index i = order_[oi];
        Vec3 force_i = Vec3::Zero();
        const Vec3& mi = moment_A_m2[i];
        if (!dense_valid_) energy_J -= 0.5 * constants::mu0 * mi.dot(lattice_->self * mi);
        std::size_t pair = row_offset(oi, n);
        for (Index oj = oi + 1; oj < n; ++oj) {
          const Index j = order_[oj];
          const Vec3& mj = moment_A_m2[j];
          const std::size_t this_pair = pair++;
          if (dense_valid_ && !generic_pair_[this_pair]) {  // the pair's whole gradient, stored
            const Vec3 f = pair_gradient_[this_pair].force_on_i(mi, mj);
            force_i += f;
            force[j] -= f;
            continue;
          }
          const Vec3 d = separation(x[i], x[j]);
          const double r = d.norm();
          if (r == 0.0) {
            if (mi.squaredNorm() > 0.0 || mj.squaredNorm() > 0.0) {
              local_ctx.flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j],
                             0.0, Severity::error);
            }
            continue;
          }
          const Vec3 unit = d / r;
          const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
          // D is odd: the gradient at x_i - x_j = -d is -D(d).
          const TensorGradient smooth_g =
              dense_valid_ ? pair_gradient_[this_pair] : smooth_gradient(d);
          const Vec3 f = c.force_on_i(unit, r, mi, mj) - smooth_g.force_on_i(mi, mj);
          force_i += f;
          force[j] -= f;
          if (!dense_valid_) {
            Mat3 smooth_t;
            smooth(d, smooth_t, nullptr);
            energy_J += c.energy(unit, mi, mj) - constants::mu0 * mi.dot(smooth_t * mj);
          }
        }
        force[i] += force_i;
      }
      partial_energy_[static_cast<std::size_t>(thread)] = energy_J;
      MRFLUID_OMP(barrier)
      const parallel::Range rows = parallel::block_of(n, thread, thread_total);
      force_buffers_.reduce_into(force_N, rows.begin, rows.end);
    }
    thread_flags_.merge_into(ctx);
    double energy_J = 0.0;
    for (const double e : partial_energy_) energy_J += e;
    if (dense_valid_ && with_energy) {
      const auto size = static_cast<Eigen::Index>(3 * n);
      dense_.multiply(moment_A_m2, scratch_, parallel_min_particles);
      Eigen::Map<const Eigen::VectorXd> m(flat_data(moment_A_m2), size);
      Eigen::Map<const Eigen::VectorXd> h(flat_data(scratch_), size);
      energy_J = -0.5 * constants::mu0 * m.dot(h);
    }
    return energy_J;
  }


  /// A pair's motion field without a whole stored gradient (coincident centres, a kernel
  /// gradient not symmetric, or the direct mode): grad R (`stored_smooth`, or evaluated at d)
  /// and the kernel's DipoleCoupling::field_change, to i (from m_j) and to j (from m_i).
  void generic_motion(const Vec3& xi, const Vec3& xj, double ai, double aj, const Vec3& mi, const Vec3& mj,
                      const Vec3& delta, const TensorGradient* stored_smooth, Vec3& to_i, Vec3& to_j) const noexcept {
    const Vec3 d = separation(xi, xj);
    const TensorGradient smooth_g = stored_smooth != nullptr ? *stored_smooth : smooth_gradient(d);
    to_i = smooth_g.contract(mj, delta);
    to_j = smooth_g.contract(mi, delta);
    const double r = d.norm();
    if (r > 0.0) {
      const DipoleCoupling c = kernel_.coupling(r, ai, aj);
      to_i += c.field_change(d / r, r, mj, delta);
      to_j += c.field_change(d / r, r, mi, delta);
    }
  }

  struct Lattice {
    SlabEwald ewald;
    std::optional<SlabEwaldTable> table;
    double height_m = 0.0;
    Mat3 self = Mat3::Zero();
  };

  void ensure_lattice(const Domain& domain) {
    const Vec3 l = domain.length();
    // The same periods exactly (a lattice is reused only for the cell it was built for).
    if (lattice_ && std::equal_to<>{}(lattice_->ewald.period_x_m(), l.x()) &&
        std::equal_to<>{}(lattice_->ewald.period_y_m(), l.y()) && lattice_->height_m >= l.z()) {
      return;
    }
    auto lattice = std::make_shared<Lattice>(
        Lattice{SlabEwald(l.x(), l.y(), parameters_.tolerance), std::nullopt, l.z(), Mat3::Zero()});
    if (parameters_.table_cells_per_period > 0) {
      lattice->table.emplace(lattice->ewald, l.z(), parameters_.table_cells_per_period);
    }
    lattice->ewald.remainder(Vec3::Zero(), lattice->self, nullptr);
    lattice_ = std::move(lattice);
  }

  /// The minimum image of x_j - x_i on the two periodic axes.
  [[nodiscard]] Vec3 separation(const Vec3& xi, const Vec3& xj) const noexcept {
    Vec3 d = xj - xi;
    d.x() -= period_x_ * std::nearbyint(d.x() * inverse_period_x_);
    d.y() -= period_y_ * std::nearbyint(d.y() * inverse_period_y_);
    return d;
  }

  [[nodiscard]] Mat3 pair_tensor(const Vec3& d, double radius_i, double radius_j) const noexcept {
    Mat3 t;
    smooth(d, t, nullptr);
    const double r = d.norm();
    if (r > 0.0) t += kernel_.coupling(r, radius_i, radius_j).tensor(d / r);
    return t;
  }

  /// Pairs (oi, oj > oi) in order of height before row oi: sum_{k < oi} (n - 1 - k).
  [[nodiscard]] static std::size_t row_offset(Index oi, Index n) noexcept {
    return oi * (n - 1) - oi * (oi - 1) / 2;
  }

  /// G in the order of height (block (oi, oj) couples particles order_[oi] and order_[oj]): its
  /// lower triangle and diagonal blocks, column after column; with `gradients` (and `generic`),
  /// also every pair's force gradient in the order the force pass visits them (the pair
  /// flagged in `generic` where it is grad R alone). Columns split over the threads; every
  /// entry is written by one iteration, so the result does not depend on the thread count.
  void build(const Particles& particles, Eigen::MatrixXd& g,
             std::vector<TensorGradient>* gradients = nullptr,
             std::vector<unsigned char>* generic = nullptr) const {
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const auto size = static_cast<Eigen::Index>(3 * n);
    g.resize(size, size);
    if (gradients != nullptr) {
      gradients->resize(n * (n - 1) / 2 + 1);
      generic->assign(n * (n - 1) / 2 + 1, 0);
    }
    const int threads = parallel::threads_for(n, parallel_min_particles);
    static_cast<void>(threads);  // used only by the pragma
    MRFLUID_OMP(parallel for num_threads(threads) schedule(static, 1))
    for (Index oi = 0; oi < n; ++oi) {
      const Index i = order_[oi];
      const auto column = static_cast<Eigen::Index>(3 * oi);
      g.template block<3, 3>(column, column) = lattice_->self;
      std::size_t pair = row_offset(oi, n);
      for (Index oj = oi + 1; oj < n; ++oj) {
        const Index j = order_[oj];
        const Vec3 d = separation(x[i], x[j]);
        Mat3 t;
        const std::size_t this_pair = pair++;
        TensorGradient* gradient = gradients != nullptr ? &(*gradients)[this_pair] : nullptr;
        smooth(d, t, gradient);
        const double r = d.norm();
        if (r > 0.0) {
          const DipoleCoupling c = kernel_.coupling(r, a[i], a[j]);
          t += c.tensor(d / r);
          // The force pass then contracts the kernel's gradient less grad R in one; a pair whose
          // kernel gradient is not of that form keeps grad R and its kernel is evaluated there.
          TensorGradient kernel_gradient;
          if (gradient != nullptr && kernel_force_gradient(c, d / r, r, kernel_gradient)) {
            for (std::size_t k = 0; k < 10; ++k) {
              gradient->component[k] = kernel_gradient.component[k] - gradient->component[k];
            }
          } else if (gradient != nullptr) {
            (*generic)[this_pair] = 1;
          }
        } else if (gradient != nullptr) {
          (*generic)[this_pair] = 1;
        }
        g.template block<3, 3>(static_cast<Eigen::Index>(3 * oj), column) = t;
      }
    }
  }

  /// Below this many particles the loops run on one thread.
  static constexpr std::size_t parallel_min_particles = 64;

  Parameters parameters_;
  [[no_unique_address]] Kernel kernel_{};
  std::shared_ptr<const Lattice> lattice_;
  DenseInteractionMatrix dense_;  ///< G in the order of height (dense mode)
  mutable std::vector<Vec3> scratch_;
  mutable parallel::ThreadBuffers<Vec3> force_buffers_;
  mutable parallel::ThreadBuffers<Vec3> field_buffers_;  ///< the fused pass's second buffers
  mutable parallel::ThreadFlags thread_flags_;
  mutable std::vector<double> partial_energy_;
  std::vector<Index> order_;                   ///< particles by height (set in `prepare`)
  /// Per pair (dense mode): the kernel's force gradient less grad R, or grad R alone where
  /// generic_pair_ is set (coincident centres, a kernel gradient not symmetric in all indices).
  std::vector<TensorGradient> pair_gradient_;
  std::vector<unsigned char> generic_pair_;  ///< [0/1] per pair (dense mode)
  double period_x_ = 1.0, period_y_ = 1.0, inverse_period_x_ = 1.0, inverse_period_y_ = 1.0;
  bool valid_ = false;
  bool dense_valid_ = false;
};

static_assert(DipoleSum<SlabEwaldSum<PointDipole>>);
static_assert(DipoleSum<SlabEwaldSum<VolumeAveragedDipole>>);

}  // namespace mrfluid::magnetic
