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
#include "mrfluid/magnetic/slab_ewald_lattice.hpp"
#include "mrfluid/magnetic/slab_ewald_pairs.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <span>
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
      lattice_.ensure(domain, parameters_.tolerance, parameters_.table_cells_per_period);
    } catch (const InvalidArgument&) {  // a period ratio the Ewald sum does not cover
      valid_ = false;
      ctx.flag("SlabEwaldSum: the cell's period ratio L_x / L_y is outside about 1/5 ... 5", -1, -1,
               domain.length().x() / domain.length().y(), Severity::error);
      return;
    }
    const Index n = particles.size();
    scratch_.resize(n);
    pairs_.sort_by_height(particles);
    if (n <= parameters_.dense_max_particles) {
      pairs_.build_with_gradients(particles, lattice_, kernel_, dense_.write(pairs_.order()), threads_for(n));
      dense_valid_ = true;
    }
  }

  void apply(const Particles& particles, const Domain& /*domain*/,
             std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m) const noexcept {
    const Index n = particles.size();
    if (!valid_ || !lattice_.ready()) {
      for (Index i = 0; i < n; ++i) field_A_m[i].setZero();
      return;
    }
    if (dense_valid_) {
      dense_.multiply(moment_A_m2, field_A_m, parallel_min_particles);
      return;
    }
    const auto x = particles.position();
    const auto a = particles.radius();
    for (Index i = 0; i < n; ++i) field_A_m[i] = lattice_.self() * moment_A_m2[i];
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
    if (!valid_ || !lattice_.ready()) {
      g.setZero(size, size);
      return;
    }
    const Eigen::MatrixXd* sorted = &dense_.stored();
    Eigen::MatrixXd built;
    if (!dense_valid_) {
      pairs_.build(particles, lattice_, kernel_, built, threads_for(n));
      sorted = &built;
    }
    // Back from the order of height to the particles' order, both triangles.
    g.resize(size, size);
    const auto order = pairs_.order();
    for (Index oj = 0; oj < n; ++oj) {
      const auto cj = static_cast<Eigen::Index>(3 * order[oj]);
      for (Index oi = oj; oi < n; ++oi) {
        const auto ci = static_cast<Eigen::Index>(3 * order[oi]);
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
    if (!valid_ || !lattice_.ready()) return;
    const auto x = particles.position();
    const auto a = particles.radius();
    const Index n = particles.size();
    const int threads = threads_for(n);
    force_buffers_.reset(threads, n, Vec3::Zero());
    struct Row {
      Vec3 field = Vec3::Zero();
    };
    pairs_.for_each_pair(
        n, threads, Row{}, std::array{&force_buffers_},
        [this, x, a, displacement_m, moment_A_m2, dense = dense_valid_, generic = pairs_.generic(),
         gradient = pairs_.gradients()](int, const auto& out, Row& row, Index i, Index j, std::size_t pair) {
          Vec3* field = out[0];
          const Vec3& mi = moment_A_m2[i];
          const Vec3& mj = moment_A_m2[j];
          const Vec3 delta = displacement_m[j] - displacement_m[i];
          if (dense && !generic[pair]) {  // stored: -dG/dd
            const TensorGradient& g = gradient[pair];
            row.field -= g.contract(mj, delta);
            field[j] -= g.contract(mi, delta);
            return;
          }
          Vec3 to_i, to_j;
          generic_motion(x[i], x[j], a[i], a[j], mi, mj, delta, dense ? &gradient[pair] : nullptr, to_i, to_j);
          row.field += to_i;
          field[j] += to_j;
        },
        [&](int, const auto& out, const Row& row, Index i) { out[0][i] += row.field; },
        [&](const parallel::Range& rows) { force_buffers_.reduce_into(field_A_m, rows.begin, rows.end); });
  }

  /// add_forces_without_energy and add_motion_field for the same moments in one pass: the dense
  /// mode reads each stored pair gradient once (NearFieldUpdate's far forces and far motion at
  /// its products); otherwise the two passes.
  void add_forces_and_motion_field(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
                                   std::span<const Vec3> displacement_m, std::span<Vec3> force_N,
                                   std::span<Vec3> field_A_m, const StepContext& ctx) const {
    if (!valid_ || !lattice_.ready()) return;
    if (!dense_valid_) {
      add_forces_without_energy(particles, domain, moment_A_m2, force_N, ctx);
      add_motion_field(particles, domain, displacement_m, moment_A_m2, field_A_m);
      return;
    }
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto id = particles.id();
    const Index n = particles.size();
    const int threads = threads_for(n);
    force_buffers_.reset(threads, n, Vec3::Zero());
    field_buffers_.reset(threads, n, Vec3::Zero());
    thread_flags_.reset(threads);
    struct Row {
      Vec3 force = Vec3::Zero();
      Vec3 field = Vec3::Zero();
    };
    pairs_.for_each_pair(
        n, threads, Row{}, std::array{&force_buffers_, &field_buffers_},
        [this, &ctx, x, a, id, displacement_m, moment_A_m2, generic = pairs_.generic(),
         gradient = pairs_.gradients()](int thread, const auto& out, Row& row, Index i, Index j, std::size_t pair) {
          Vec3* force = out[0];
          Vec3* field = out[1];
          const Vec3& mi = moment_A_m2[i];
          const Vec3& mj = moment_A_m2[j];
          const Vec3 delta = displacement_m[j] - displacement_m[i];
          const TensorGradient& g = gradient[pair];
          if (!generic[pair]) {  // the pair's whole gradient, -dG/dd
            const Vec3 f = g.force_on_i(mi, mj);
            row.force += f;
            force[j] -= f;
            row.field -= g.contract(mj, delta);
            field[j] -= g.contract(mi, delta);
            return;
          }
          Vec3 to_i, to_j;
          generic_motion(x[i], x[j], a[i], a[j], mi, mj, delta, &g, to_i, to_j);
          row.field += to_i;
          field[j] += to_j;
          const Vec3 f = generic_force(thread, ctx, x, a, id, i, j, mi, mj, g);
          row.force += f;
          force[j] -= f;
        },
        [&](int, const auto& out, const Row& row, Index i) {
          out[0][i] += row.force;
          out[1][i] += row.field;
        },
        [&](const parallel::Range& rows) {
          force_buffers_.reduce_into(force_N, rows.begin, rows.end);
          field_buffers_.reduce_into(field_A_m, rows.begin, rows.end);
        });
    thread_flags_.merge_into(ctx);
  }

  /// The smooth part R(d) of the lattice tensor (and its gradient when `gradient` is not null)
  /// at a minimum-image separation d, as this sum evaluates it (table or direct). Valid after
  /// `prepare` on a slab domain.
  void smooth(const Vec3& d, Mat3& tensor, TensorGradient* gradient) const noexcept {
    lattice_.smooth(d, tensor, gradient);
  }
  /// grad R(d) [1/m^4] at a minimum-image separation d (valid after `prepare`).
  [[nodiscard]] TensorGradient smooth_gradient(const Vec3& d) const noexcept { return lattice_.smooth_gradient(d); }
  /// G_ii = sum'_n T(n) [1/m^3] (valid after `prepare`).
  [[nodiscard]] Mat3 self_tensor() const noexcept { return lattice_.self(); }

 private:
  /// The force pass (add_forces), with the dense mode's energy product only when `with_energy`.
  double force_pass(const Particles& particles, const Domain& /*domain*/, std::span<const Vec3> moment_A_m2,
                    std::span<Vec3> force_N, const StepContext& ctx, bool with_energy) const noexcept {
    if (!valid_ || !lattice_.ready()) return 0.0;
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto id = particles.id();
    const Index n = particles.size();
    // Rows (in order of height, as `build` stored the gradients) split over the threads; each
    // thread sums its forces into its own buffer, reduced in thread order.
    const int threads = threads_for(n);
    force_buffers_.reset(threads, n, Vec3::Zero());
    thread_flags_.reset(threads);
    partial_energy_.assign(static_cast<std::size_t>(threads), 0.0);
    struct Row {
      Vec3 force = Vec3::Zero();
      double energy_J = 0.0;  ///< the pairs' energy in the direct mode [J]
    };
    pairs_.for_each_pair(
        n, threads, Row{}, std::array{&force_buffers_},
        [this, &ctx, x, a, id, moment_A_m2, dense = dense_valid_, generic = pairs_.generic(),
         gradient = pairs_.gradients()](int thread, const auto& out, Row& row, Index i, Index j, std::size_t pair) {
          Vec3* force = out[0];
          const Vec3& mi = moment_A_m2[i];
          const Vec3& mj = moment_A_m2[j];
          if (dense && !generic[pair]) {  // the pair's whole gradient, stored
            const Vec3 f = gradient[pair].force_on_i(mi, mj);
            row.force += f;
            force[j] -= f;
            return;
          }
          // D is odd: the gradient at x_i - x_j = -d is -D(d).
          const Vec3 d = separation(x[i], x[j]);
          const TensorGradient smooth_g = dense ? gradient[pair] : smooth_gradient(d);
          const Vec3 f = generic_force(thread, ctx, x, a, id, i, j, mi, mj, smooth_g);
          row.force += f;
          force[j] -= f;
          const double r = d.norm();
          if (!dense && r > 0.0) {
            Mat3 smooth_t;
            smooth(d, smooth_t, nullptr);
            row.energy_J += kernel_.coupling(r, a[i], a[j]).energy(d / r, mi, mj) - constants::mu0 * mi.dot(smooth_t * mj);
          }
        },
        [&](int thread, const auto& out, const Row& row, Index i) {
          out[0][i] += row.force;
          double& energy_J = partial_energy_[static_cast<std::size_t>(thread)];
          energy_J += row.energy_J;
          const Vec3& mi = moment_A_m2[i];
          if (!dense_valid_) energy_J -= 0.5 * constants::mu0 * mi.dot(lattice_.self() * mi);
        },
        [&](const parallel::Range& rows) { force_buffers_.reduce_into(force_N, rows.begin, rows.end); });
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

  /// A pair's force on i without a whole stored gradient: the kernel's pair force less the smooth
  /// part's, mu0 D(d) : m_i m_j with D = `smooth_gradient` = grad R(d); coincident centres with a
  /// moment are an error flag (and no force).
  template <class Positions, class Radii, class Ids>
  [[nodiscard]] Vec3 generic_force(int thread, const StepContext& ctx, const Positions& x, const Radii& a,
                                   const Ids& id, Index i, Index j, const Vec3& mi, const Vec3& mj,
                                   const TensorGradient& smooth_gradient) const {
    const Vec3 d = separation(x[i], x[j]);
    const double r = d.norm();
    if (r == 0.0) {
      if (mi.squaredNorm() > 0.0 || mj.squaredNorm() > 0.0) {
        thread_flags_.context(ctx, thread)
            .flag("magnetic dipoles at coincident centres, distance [m]", id[i], id[j], 0.0, Severity::error);
      }
      return Vec3::Zero();
    }
    return kernel_.coupling(r, a[i], a[j]).force_on_i(d / r, r, mi, mj) - smooth_gradient.force_on_i(mi, mj);
  }

  /// The minimum image of x_j - x_i on the two periodic axes.
  [[nodiscard]] Vec3 separation(const Vec3& xi, const Vec3& xj) const noexcept { return lattice_.separation(xi, xj); }

  [[nodiscard]] Mat3 pair_tensor(const Vec3& d, double radius_i, double radius_j) const noexcept {
    Mat3 t;
    smooth(d, t, nullptr);
    const double r = d.norm();
    if (r > 0.0) t += kernel_.coupling(r, radius_i, radius_j).tensor(d / r);
    return t;
  }

  /// Below this many particles the loops run on one thread.
  static constexpr std::size_t parallel_min_particles = 64;
  [[nodiscard]] static int threads_for(Index n) noexcept { return parallel::threads_for(n, parallel_min_particles); }

  Parameters parameters_;
  [[no_unique_address]] Kernel kernel_{};
  SlabEwaldLattice lattice_;  ///< R, grad R and R(0) of the cell (shared by copies)
  DenseInteractionMatrix dense_;  ///< G in the order of height (dense mode)
  mutable std::vector<Vec3> scratch_;
  mutable parallel::ThreadBuffers<Vec3> force_buffers_;
  mutable parallel::ThreadBuffers<Vec3> field_buffers_;  ///< the fused pass's second buffers
  mutable parallel::ThreadFlags thread_flags_;
  mutable std::vector<double> partial_energy_;
  SlabEwaldPairs pairs_;  ///< the particles by height, the pairs' gradients (dense mode)
  bool valid_ = false;
  bool dense_valid_ = false;
};

static_assert(DipoleSum<SlabEwaldSum<PointDipole>>);
static_assert(DipoleSum<SlabEwaldSum<VolumeAveragedDipole>>);

}  // namespace mrfluid::magnetic
