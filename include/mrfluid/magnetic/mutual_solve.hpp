#pragma once
/// \file mutual_solve.hpp
/// The self-consistent solve of the mutual dipoles (Tsujimoto et al. 2025, Eq. 10):
///
///     m_i = g_i( H_loc,i ),   H_loc,i = H_ext(x_i) + sum_j G_ij m_j,
///
/// g_i the magnetization law of particle i (m = alpha_i H for linear spheres) and G the
/// symmetric interaction matrix of the long-range treatment (dipole_sum.hpp).
///
/// Linear laws: with S = diag(sqrt(alpha_i)) the system is solved in its symmetric, Jacobi-scaled
/// form (the form diag(1/alpha) - T of the issue, multiplied by S on both sides)
///
///     (I - S G S) y = S H_ext,   m = S y,
///
/// positive definite while the spheres do not overlap (it loses definiteness at the polarization
/// catastrophe, r ~ 1.26 a for a pair at mu_r = 3000; PHYSICS.md). Its eigenvalues are about
/// 1 - beta ... 1 + beta/2 for dilute systems, so conjugate gradients converge in a few tens of
/// iterations. Particles with mu_r = 1 have alpha = 0 and drop out without special cases.
///
/// Nonlinear laws (saturation): Newton iterations on the local fields H. With D_i = dm/dH at
/// the current H_i (symmetric positive definite, magnetization.hpp) and S = D^(1/2), the residual
/// R = H_ext + G g(H) - H and the Newton step (I - G D) dH = R become the symmetric system
///
///     (I - S G S) y = S R,   H_new = H_ext + G (g(H) + S y),
///
/// solved by the same direct or CG solver (inexact Newton: the inner tolerance tightens as the
/// outer residual falls), with step halving when the residual grows.
///
/// Solvers: dense Cholesky (Eigen::LLT, in place; O(N^3), exact) or matrix-free conjugate
/// gradients (one Sum::apply per iteration, O(N^2) for IsolatedSum), warm-started from the
/// previous moments. Convergence: the relative residual ||S (H_ext + G m) - S H|| / ||S H_ext||
/// (the field residual weighted by sqrt(alpha_i); for equal linear spheres the relative field
/// residual) below `relative_tolerance`. Non-convergence and loss of definiteness are reported,
/// never hidden (the dipole models turn them into error flags).

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/magnetization.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace mrfluid::magnetic {

enum class MutualSolver : std::uint8_t {
  automatic,           ///< direct for N <= direct_max_particles, conjugate gradients above
  direct,              ///< dense Cholesky, O(N^3) time and 72 N^2 bytes of memory
  conjugate_gradient,  ///< matrix-free, warm-started
};

/// The knobs of the mutual solve.
struct MutualSolverParameters {
  MutualSolver solver = MutualSolver::automatic;
  Index direct_max_particles = 64;   ///< automatic: the largest N solved directly
  double relative_tolerance = 1e-8;  ///< in (0, 0.1]: target relative residual
  Index max_iterations = 1000;       ///< >= 1: conjugate-gradient iterations per linear solve
  Index max_newton_iterations = 50;  ///< >= 1: Newton iterations (nonlinear laws)
  bool warm_start = true;            ///< start from the previous evaluation's moments

  void validate() const {
    require_in_range("MutualSolverParameters::relative_tolerance", relative_tolerance, 1e-15, 0.1);
    if (max_iterations < 1) {
      throw InvalidArgument("MutualSolverParameters::max_iterations", "0", "an integer >= 1");
    }
    if (max_newton_iterations < 1) {
      throw InvalidArgument("MutualSolverParameters::max_newton_iterations", "0",
                            "an integer >= 1");
    }
  }
};

/// What the last solve did.
struct MutualSolveReport {
  MutualSolver method = MutualSolver::direct;  ///< the solver actually used
  Index iterations = 0;            ///< conjugate-gradient iterations (all Newton steps together)
  Index newton_iterations = 0;     ///< Newton iterations (0 for linear laws)
  double relative_residual = 0.0;  ///< final relative residual (see the file comment)
  double curvature = 0.0;  ///< CG breakdown (not positive definite): the offending p.Ap / p.p
  bool converged = true;
  bool positive_definite = true;
  bool warm_started = false;
};

template <MagnetizationLaw Law, DipoleSum Sum>
class MutualSolve {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are viewed as flat vectors");

 public:
  /// Solves for `moments` (and `local_field`, H_ext + G m at the solution); `initial_moments`
  /// may be empty (cold start). All spans have one entry per particle.
  MutualSolveReport solve(const Law& law, const Sum& sum, const Particles& particles,
                          const Domain& domain, std::span<const Vec3> external_A_m,
                          std::span<const Vec3> initial_moments, std::span<Vec3> moments,
                          std::span<Vec3> local_field, const MutualSolverParameters& p) {
    const Index n = particles.size();
    resize(n);
    MutualSolveReport report;
    report.method = p.solver == MutualSolver::automatic
                        ? (n <= p.direct_max_particles ? MutualSolver::direct
                                                       : MutualSolver::conjugate_gradient)
                        : p.solver;
    report.warm_started = !initial_moments.empty();
    if constexpr (Law::is_linear) {
      solve_linear(law, sum, particles, domain, external_A_m, initial_moments, moments, local_field,
                   p, report);
    } else {
      solve_newton(law, sum, particles, domain, external_A_m, initial_moments, moments, local_field,
                   p, report);
    }
    return report;
  }

 private:
  void resize(Index n) {
    for (auto* v : {&y_, &rhs_, &r_, &dir_, &adir_, &work_, &field_, &field_h_, &step_h_, &h_prev_,
                    &newton_r_}) {
      v->resize(n);
    }
    response_.resize(n);
  }
  static double dot(std::span<const Vec3> a, std::span<const Vec3> b) noexcept {
    double s = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) s += a[k].dot(b[k]);
    return s;
  }
  Vec3 scale(Index i, const Vec3& v) const noexcept {
    return response_[i].sqrt_derivative_times(v);
  }
  Vec3 unscale(Index i, const Vec3& v) const noexcept {
    const MomentResponse& r = response_[i];
    if (!(r.perpendicular_m3 > 0.0 && r.parallel_m3 > 0.0)) return Vec3::Zero();
    const double inv_perp = 1.0 / std::sqrt(r.perpendicular_m3);
    const double inv_par = 1.0 / std::sqrt(r.parallel_m3);
    return inv_perp * v + (inv_par - inv_perp) * r.direction.dot(v) * r.direction;
  }

  /// out = (I - S G S) in.
  void apply_system(const Sum& sum, const Particles& ps, const Domain& d, std::span<const Vec3> in,
                    std::span<Vec3> out) {
    const Index n = ps.size();
    for (Index i = 0; i < n; ++i) work_[i] = scale(i, in[i]);
    sum.apply(ps, d, work_, field_);
    for (Index i = 0; i < n; ++i) out[i] = in[i] - scale(i, field_[i]);
  }

  /// Solves (I - S G S) y = rhs_ into y_ (y_ holds the initial guess), to an absolute residual
  /// `target`. Returns the iterations used; sets report.positive_definite on breakdown.
  Index conjugate_gradient(const Sum& sum, const Particles& ps, const Domain& d, double target,
                           Index max_iterations, MutualSolveReport& report) {
    const Index n = ps.size();
    apply_system(sum, ps, d, y_, adir_);
    for (Index i = 0; i < n; ++i) r_[i] = rhs_[i] - adir_[i];
    double rr = dot(r_, r_);
    for (Index i = 0; i < n; ++i) dir_[i] = r_[i];
    Index k = 0;
    while (k < max_iterations && std::sqrt(rr) > target) {
      apply_system(sum, ps, d, dir_, adir_);
      const double curvature = dot(dir_, adir_);
      if (!(curvature > 0.0)) {
        report.positive_definite = false;
        report.curvature = curvature / dot(dir_, dir_);
        break;
      }
      const double step = rr / curvature;
      for (Index i = 0; i < n; ++i) {
        y_[i] += step * dir_[i];
        r_[i] -= step * adir_[i];
      }
      const double rr_new = dot(r_, r_);
      for (Index i = 0; i < n; ++i) dir_[i] = r_[i] + (rr_new / rr) * dir_[i];
      rr = rr_new;
      ++k;
    }
    return k;
  }

  /// Solves (I - S G S) y = rhs_ densely into y_.
  void direct(const Sum& sum, const Particles& ps, const Domain& d, MutualSolveReport& report) {
    const Index n = ps.size();
    sum.assemble(ps, d, dense_);
    for (Index i = 0; i < n; ++i) sqrt_d_[i] = response_matrix(i);
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j < n; ++j) {
        auto block = dense_.template block<3, 3>(static_cast<Eigen::Index>(3 * i),
                                                 static_cast<Eigen::Index>(3 * j));
        const Mat3 scaled = -(sqrt_d_[i] * block * sqrt_d_[j]);
        block = scaled;
      }
    }
    dense_.diagonal().array() += 1.0;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> cholesky(dense_);
    if (cholesky.info() != Eigen::Success) {
      report.positive_definite = false;  // a non-positive Cholesky pivot
      return;
    }
    const auto size = static_cast<Eigen::Index>(3 * n);
    Eigen::Map<const Eigen::VectorXd> b(flat_data(rhs_), size);
    Eigen::Map<Eigen::VectorXd> y(flat_data(y_), size);
    y = cholesky.solve(b);
  }
  Mat3 response_matrix(Index i) const noexcept {
    Mat3 s;
    for (int k = 0; k < 3; ++k) s.col(k) = scale(i, Vec3::Unit(k));
    return s;
  }

  void solve_linear(const Law& law, const Sum& sum, const Particles& ps, const Domain& d,
                    std::span<const Vec3> external, std::span<const Vec3> initial,
                    std::span<Vec3> moments, std::span<Vec3> local_field,
                    const MutualSolverParameters& p, MutualSolveReport& report) {
    const Index n = ps.size();
    const auto a = ps.radius();
    const auto mu_r = ps.relative_permeability();
    for (Index i = 0; i < n; ++i) {
      response_[i] = law.response(a[i], mu_r[i], external[i]);
      rhs_[i] = scale(i, external[i]);
      y_[i] = initial.empty() ? Vec3::Zero() : unscale(i, initial[i]);
    }
    const double norm_b = std::sqrt(dot(rhs_, rhs_));
    if (report.method == MutualSolver::direct) sqrt_d_.resize(n);
    if (norm_b > 0.0) {
      if (report.method == MutualSolver::direct) {
        direct(sum, ps, d, report);
      } else {
        // Restart while the true residual (recomputed below) misses the target.
        const double target = p.relative_tolerance * norm_b;
        for (int restart = 0; restart < 3 && report.positive_definite; ++restart) {
          report.iterations +=
              conjugate_gradient(sum, ps, d, target, p.max_iterations - report.iterations, report);
          if (report.iterations >= p.max_iterations || true_residual(sum, ps, d) <= target) break;
        }
      }
    } else {
      for (Index i = 0; i < n; ++i) y_[i].setZero();
    }
    for (Index i = 0; i < n; ++i) moments[i] = scale(i, y_[i]);
    sum.apply(ps, d, moments, field_);
    double residual_sq = 0.0;
    for (Index i = 0; i < n; ++i) {
      local_field[i] = external[i] + field_[i];
      residual_sq += (scale(i, local_field[i]) - y_[i]).squaredNorm();
    }
    report.relative_residual = norm_b > 0.0 ? std::sqrt(residual_sq) / norm_b : 0.0;
    report.converged = report.positive_definite &&
                       report.relative_residual <= p.relative_tolerance &&
                       std::isfinite(report.relative_residual);
  }
  /// ||S H_ext + S G S y - y|| for the current y_ (uses r_ and adir_ as scratch).
  double true_residual(const Sum& sum, const Particles& ps, const Domain& d) {
    apply_system(sum, ps, d, y_, adir_);
    double s = 0.0;
    for (Index i = 0; i < ps.size(); ++i) s += (rhs_[i] - adir_[i]).squaredNorm();
    return std::sqrt(s);
  }

  void solve_newton(const Law& law, const Sum& sum, const Particles& ps, const Domain& d,
                    std::span<const Vec3> external, std::span<const Vec3> initial,
                    std::span<Vec3> moments, std::span<Vec3> local_field,
                    const MutualSolverParameters& p, MutualSolveReport& report) {
    const Index n = ps.size();
    const auto a = ps.radius();
    const auto mu_r = ps.relative_permeability();
    if (report.method == MutualSolver::direct) sqrt_d_.resize(n);
    // H: the iterate of the local fields, kept in field_h_.
    if (!initial.empty()) {
      sum.apply(ps, d, initial, field_);
      for (Index i = 0; i < n; ++i) field_h_[i] = external[i] + field_[i];
    } else {
      for (Index i = 0; i < n; ++i) field_h_[i] = external[i];
    }
    double previous_rel = std::numeric_limits<double>::infinity();
    double step_fraction = 1.0;
    report.converged = false;
    for (Index k = 0; k <= p.max_newton_iterations; ++k) {
      for (Index i = 0; i < n; ++i) {
        response_[i] = law.response(a[i], mu_r[i], field_h_[i]);
        moments[i] = response_[i].moment_A_m2;
      }
      sum.apply(ps, d, moments, field_);
      double ref_sq = 0.0, res_sq = 0.0;
      for (Index i = 0; i < n; ++i) {
        local_field[i] = external[i] + field_[i];
        newton_r_[i] = local_field[i] - field_h_[i];  // R = H_ext + G m - H
        rhs_[i] = scale(i, newton_r_[i]);
        ref_sq += scale(i, external[i]).squaredNorm();
        res_sq += rhs_[i].squaredNorm();
      }
      const double rel = ref_sq > 0.0
                             ? std::sqrt(res_sq / ref_sq)
                             : (res_sq > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
      report.relative_residual = rel;
      report.newton_iterations = k;
      if (rel <= p.relative_tolerance) {
        report.converged = true;
        return;
      }
      if (k == p.max_newton_iterations || !std::isfinite(rel)) return;
      if (rel > previous_rel && step_fraction > 1.0 / 1024.0) {
        // The full step made things worse: halve it from the previous iterate.
        step_fraction *= 0.5;
        for (Index i = 0; i < n; ++i) field_h_[i] = h_prev_[i] + step_fraction * step_h_[i];
        continue;
      }
      previous_rel = rel;
      step_fraction = 1.0;
      for (Index i = 0; i < n; ++i) y_[i].setZero();
      if (report.method == MutualSolver::direct) {
        direct(sum, ps, d, report);
      } else {
        const double target =
            std::max(0.25 * p.relative_tolerance, std::min(0.1, std::sqrt(rel)) * rel) *
            std::sqrt(ref_sq);
        report.iterations += conjugate_gradient(sum, ps, d, target, p.max_iterations, report);
      }
      if (!report.positive_definite) return;
      // dH = R + G S y.
      for (Index i = 0; i < n; ++i) work_[i] = scale(i, y_[i]);
      sum.apply(ps, d, work_, field_);
      for (Index i = 0; i < n; ++i) {
        h_prev_[i] = field_h_[i];
        step_h_[i] = newton_r_[i] + field_[i];
        field_h_[i] += step_h_[i];
      }
    }
  }

  std::vector<Vec3> y_, rhs_, r_, dir_, adir_, work_, field_, field_h_, step_h_, h_prev_, newton_r_;
  std::vector<MomentResponse> response_;
  std::vector<Mat3> sqrt_d_;
  Eigen::MatrixXd dense_;
};

}  // namespace mrfluid::magnetic
