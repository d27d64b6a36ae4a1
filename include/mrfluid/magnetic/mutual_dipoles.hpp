#pragma once
/// \file mutual_dipoles.hpp
/// Mutual (self-consistent) induced dipoles: the magnetic moment method of Tsujimoto et al.
/// 2025, §2.3, with one element per sphere. A field policy (core/concepts.hpp, FieldForce).
///
///     m_i = g_i( H_ext(x_i) + sum_{j} G_ij m_j )                         (Eq. 10)
///     F_i = mu0 (m_i . grad) H_total(x_i)                                 (Eq. 11)
///         = mu0 grad H_ext(x_i) m_i + sum_j F_ij(m_i, m_j)   (dipole.hpp; F_ji = -F_ij)
///     U   = sum_i [ W_i(m_i) - mu0 m_i . H_ext(x_i) ] - (mu0/2) sum_i m_i . (G m)_i
///         = -(mu0/2) sum_i m_i . H_ext(x_i)                    for linear spheres,
///
/// g_i the magnetization law (linear_magnetization.hpp: m = 4 pi a^3 beta H_loc, or the
/// saturating saturating_magnetization.hpp), G the long-range treatment (dipole_sum.hpp;
/// IsolatedSum by default) with its dipole kernel (dipole.hpp; PointDipole by default), W_i the
/// magnetization work of the law. Because the moments make U stationary, F_i = -dU/dx_i with the
/// moments re-solved (tests/magnetic/test_mutual_dipoles.cpp checks it by finite differences).
///
/// The applied field is evaluated at each particle's wrapped position. Induced moments of
/// isotropic spheres are parallel to their local field, so mu0 m x H_loc = 0: no magnetic torque
/// (permanent dipoles, which need orientations, are not modelled).
///
/// Where the applied field is zero at every particle the moments are zero and the evaluation
/// returns at once (no long-range set-up, no solve).
///
/// Each evaluation solves the system (mutual_solve.hpp: dense Cholesky for small N, matrix-free
/// conjugate gradients warm-started from the previous evaluation's moments, Newton for
/// saturating laws). `last_solve()` reports the method, iteration counts and final residual. A
/// solve that does not reach `relative_tolerance`, or a system that is not positive definite
/// (overlapping spheres past the polarization catastrophe), raises an error flag: the Simulation
/// stops with a SimulationError saying so.
///
/// Units: H [A/m], m [A m^2], F [N], U [J]; the sources' polarization J in tesla.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/field_source.hpp"
#include "mrfluid/magnetic/isolated_sum.hpp"
#include "mrfluid/magnetic/linear_magnetization.hpp"
#include "mrfluid/magnetic/magnetization.hpp"
#include "mrfluid/magnetic/mutual_solve.hpp"

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

template <FieldSource Sources, MagnetizationLaw Law = LinearMagnetization,
          DipoleSum Sum = IsolatedSum<PointDipole>>
class MutualDipoles {
 public:
  using Parameters = MutualSolverParameters;
  using sources_type = Sources;
  using law_type = Law;
  using sum_type = Sum;

  explicit MutualDipoles(Sources sources, Law law = Law{}, Parameters parameters = Parameters{},
                         Sum sum = Sum{})
      : sources_(std::move(sources)),
        law_(std::move(law)),
        parameters_(parameters),
        sum_(std::move(sum)) {
    parameters_.validate();
  }

  void compute_field(const Particles& particles, const Domain& domain, const StepContext& ctx,
                     FieldOutput& out) {
    const Index n = particles.size();
    external_.resize(n);
    gradient_.resize(n);
    local_.resize(n);
    moments_.resize(n);
    const auto x = particles.position();
    // The applied field at each particle: independent per particle, so split over the threads.
    const int threads = parallel::threads_for(n, 64);
    static_cast<void>(threads);  // used only by the pragma
    MRFLUID_OMP(parallel for num_threads(threads) schedule(static))
    for (Index i = 0; i < n; ++i) {
      const FieldAndGradient fg = field_and_gradient(sources_, x[i]);
      external_[i] = fg.H_A_m;
      gradient_[i] = fg.grad_H_A_m2;
    }
    // No applied field anywhere (J = 0, a control run): the moments are exactly zero and so are
    // every force and energy; skip the long-range set-up and the solve.
    if (std::all_of(external_.begin(), external_.end(), [](const Vec3& h) { return h.isZero(0.0); })) {
      std::fill(moments_.begin(), moments_.end(), Vec3::Zero());
      std::fill(local_.begin(), local_.end(), Vec3::Zero());
      for (Index i = 0; i < n; ++i) out.magnetic_moment_A_m2[i] = Vec3::Zero();
      out.stored_energy_J = 0.0;
      report_ = MutualSolveReport{};
      previous_moments_ = moments_;
      previous_ids_.assign(particles.id().begin(), particles.id().end());
      return;
    }
    sum_.prepare(particles, domain, ctx);
    const bool warm =
        parameters_.warm_start && previous_ids_.size() == n &&
        std::equal(previous_ids_.begin(), previous_ids_.end(), particles.id().begin());
    report_ =
        solver_.solve(law_, sum_, particles, domain, external_,
                      warm ? std::span<const Vec3>(previous_moments_) : std::span<const Vec3>(),
                      moments_, local_, parameters_);
    raise_solver_flags(particles, ctx);

    const auto a = particles.radius();
    const auto mu_r = particles.relative_permeability();
    double energy_J = 0.0;
    for (Index i = 0; i < n; ++i) {
      out.force_N[i] += constants::mu0 * (gradient_[i] * moments_[i]);
      out.magnetic_moment_A_m2[i] = moments_[i];
      if constexpr (Law::is_linear) {
        energy_J -= 0.5 * constants::mu0 * moments_[i].dot(external_[i]);
      } else {
        energy_J += law_.magnetization_energy_J(a[i], mu_r[i], moments_[i]) -
                    constants::mu0 * moments_[i].dot(external_[i]);
      }
    }
    const double pair_energy_J = sum_.add_forces(particles, domain, moments_, out.force_N, ctx);
    if constexpr (!Law::is_linear) energy_J += pair_energy_J;
    out.stored_energy_J = energy_J;

    previous_moments_ = moments_;
    previous_ids_.assign(particles.id().begin(), particles.id().end());
  }

  /// The last solve: method used, iterations, final relative residual, convergence.
  [[nodiscard]] const MutualSolveReport& last_solve() const noexcept { return report_; }
  /// Per particle, from the last evaluation: applied field H_ext(x_i), local field
  /// H_ext + sum_j G_ij m_j [A/m], moments [A m^2].
  [[nodiscard]] std::span<const Vec3> external_field_A_m() const noexcept { return external_; }
  [[nodiscard]] std::span<const Vec3> local_field_A_m() const noexcept { return local_; }
  [[nodiscard]] std::span<const Vec3> moments_A_m2() const noexcept { return moments_; }

  [[nodiscard]] const Sources& sources() const noexcept { return sources_; }
  /// Mutable: a time-dependent field may be changed between steps.
  [[nodiscard]] Sources& sources() noexcept { return sources_; }
  [[nodiscard]] const Law& law() const noexcept { return law_; }
  [[nodiscard]] const Sum& sum() const noexcept { return sum_; }
  /// Mutable: a policy that uses the Sum between solves (NearFieldUpdate's far field) prepares it
  /// again at the last solve's positions after a checkpoint's load, which does not store it.
  [[nodiscard]] Sum& sum() noexcept { return sum_; }
  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }
  void set_parameters(const Parameters& p) {
    p.validate();
    parameters_ = p;
  }
  /// Forget the warm start (the next solve starts cold).
  void reset_warm_start() noexcept { previous_ids_.clear(); }

  /// The warm start and the last evaluation's per-particle fields move with their particles
  /// (Simulation::reorder), so that the next solve still starts warm.
  void reorder(std::span<const Index> order) {
    mrfluid::detail::permute_slots(external_, order);
    mrfluid::detail::permute_slots(local_, order);
    mrfluid::detail::permute_slots(moments_, order);
    mrfluid::detail::permute_slots(previous_moments_, order);
    mrfluid::detail::permute_slots(gradient_, order);
    mrfluid::detail::permute_slots(previous_ids_, order);
  }

  /// Checkpoint: the warm start and the last report, so that a restarted run repeats bit for bit.
  void save(OutArchive& out) const {
    out.write(previous_moments_);
    out.write(previous_ids_);
    out.write(report_);
  }
  void load(InArchive& in) {
    in.read(previous_moments_);
    in.read(previous_ids_);
    in.read(report_);
  }

 private:
  void raise_solver_flags(const Particles& particles, const StepContext& ctx) const noexcept {
    if (!report_.positive_definite) {
      ctx.flag(report_.method == MutualSolver::direct
                   ? "mutual-dipole system is not positive definite (spheres overlap past the "
                     "polarization catastrophe; the point-dipole model has no solution there): "
                     "Cholesky pivot <= 0; value 0"
                   : "mutual-dipole system is not positive definite (spheres overlap past the "
                     "polarization catastrophe; the point-dipole model has no solution there): "
                     "conjugate-gradient curvature p.Ap/p.p",
               -1, -1, report_.curvature, Severity::error);
    } else if (!report_.converged) {
      ctx.flag(
          Law::is_linear
              ? "mutual-dipole conjugate-gradient solve did not converge within max_iterations "
                "iterations (MutualDipoles::last_solve() has the count); final relative residual"
              : "saturating mutual-dipole Newton solve did not converge within "
                "max_newton_iterations (MutualDipoles::last_solve() has the counts); final "
                "relative residual",
          -1, -1, report_.relative_residual, Severity::error);
    }
    const auto id = particles.id();
    for (Index i = 0; i < particles.size(); ++i) {
      if (!moments_[i].allFinite()) {
        ctx.flag("non-finite magnetic moment (diverging mutual-dipole solve), |m| [A m^2]", id[i],
                 -1, moments_[i].norm(), Severity::error);
        break;
      }
    }
  }

  Sources sources_;
  Law law_;
  Parameters parameters_;
  Sum sum_;
  MutualSolve<Law, Sum> solver_;
  MutualSolveReport report_;
  std::vector<Vec3> external_, local_, moments_, previous_moments_;
  std::vector<Mat3> gradient_;
  std::vector<ParticleId> previous_ids_;
};

}  // namespace mrfluid::magnetic
