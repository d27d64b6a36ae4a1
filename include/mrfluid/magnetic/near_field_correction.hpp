#pragma once
/// \file near_field_correction.hpp
/// Multiple time stepping for the magnetics with a near/far split, in the spirit of RESPA
/// (Tuckerman, Berne & Martyna, J. Chem. Phys. 97, 1990 (1992); the near/far split of Streett,
/// Tildesley & Saville, Mol. Phys. 35, 639 (1978)). A pair policy (core/concepts.hpp, PairForce).
///
/// A `Slow<MutualDipoles<...>>` solves the moments and evaluates every magnetic force once every
/// K steps (SimulationOptions::slow_interval_steps) and the Simulation holds those forces in
/// between. Between two solves a pair in or near contact moves by a sizeable fraction of its
/// gap, and its force, which goes as 1/r^4, changes most: the held force's lag is dominated by
/// the near pairs. This policy adds, every step, the change of each near pair's force since the
/// last solve, at the moments of that solve:
///
///   F_i(t) = F_i^held(t_r) + sum_{j near i} [ F_ij(m_i, m_j, r_ij(t)) - F_ij(m_i, m_j, r_ij(t_r)) ]
///
/// F_ij the pair force of the kernel (dipole.hpp; use the kernel of the scene's DipoleSum) for the
/// nearest image, m the moments of the last solve (Particles::magnetic_moment()), t_r the last
/// solve's step (StepContext::slow_refresh). A pair is near while its surface gap is below
/// `reach_gap_m`. On a refresh step the correction is zero, so there the force is the solve's.
///
/// What stays lagged: the moments themselves (the far field and each moment's change with the
/// geometry, which move slowly), the other periodic images of a near pair, and pairs that came
/// within reach after the last solve (they have no reference separation and are corrected from
/// the next solve on). benchmarks/report_speed_error.cpp measures the remaining force error
/// against a converged solve every step (docs/performance.md).
///
/// Energy: each pair stores U_ij(r(t)) - U_ij(r(t_r)) at the held moments, the potential of its
/// correction force, so the ledger sees the correction as conservative within an interval.

#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"

#include <cmath>
#include <utility>

namespace mrfluid::magnetic {

/// A near pair's separation at the last solve (the reference of its correction).
struct NearFieldReference {
  Vec3 separation_m = Vec3::Zero();  ///< r_ij = x_j - x_i at the last refresh [m]
  bool valid = false;                ///< false until the pair has been near at a refresh
};

template <DipoleKernel Kernel = PointDipole>
class NearFieldCorrection {
 public:
  using pair_state_type = NearFieldReference;

  struct Parameters {
    double reach_gap_m = 0.0;  ///< surface gap [m] within which a pair is corrected, > 0
  };

  explicit NearFieldCorrection(const Parameters& p, Kernel kernel = Kernel{})
      : parameters_(p), kernel_(std::move(kernel)) {
    require_positive("NearFieldCorrection::reach_gap_m", p.reach_gap_m);
  }

  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }
  [[nodiscard]] double interaction_gap(const Particles& /*particles*/) const noexcept {
    return parameters_.reach_gap_m;
  }

  [[nodiscard]] PairResult pair_force(const PairKinematics& k, pair_state_type& reference,
                                      const StepContext& ctx) const noexcept {
    if (ctx.slow_refresh) {
      reference = NearFieldReference{k.separation_m, true};
      return {};
    }
    if (!reference.valid) return {};
    const auto m = k.particles->magnetic_moment();
    const Vec3& m_i = m[k.i];
    const Vec3& m_j = m[k.j];
    const double then_distance_m = reference.separation_m.norm();
    const Vec3 then_normal = reference.separation_m / then_distance_m;
    const DipoleCoupling now = kernel_.coupling(k.distance_m, k.radius_i_m, k.radius_j_m);
    const DipoleCoupling then = kernel_.coupling(then_distance_m, k.radius_i_m, k.radius_j_m);
    PairResult r;
    r.force_i_N = now.force_on_i(k.normal, k.distance_m, m_i, m_j) -
                  then.force_on_i(then_normal, then_distance_m, m_i, m_j);
    r.stored_energy_J = now.energy(k.normal, m_i, m_j) - then.energy(then_normal, m_i, m_j);
    return r;
  }

 private:
  Parameters parameters_;
  Kernel kernel_;
};

}  // namespace mrfluid::magnetic
