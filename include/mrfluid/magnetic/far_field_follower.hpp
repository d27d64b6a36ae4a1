#pragma once
/// \file far_field_follower.hpp
/// NearFieldUpdate's far field (near_field_update.hpp): FarFieldFollower holds what the
/// products leave between them and does the work at a product and at a solve, on the slow Sum
/// bound for the evaluation (FieldProduct) with the helpers of far_field_product.hpp.
///
/// With `far_field_interval_steps` L > 0, every L-th step after a solve the field of the moments'
/// change since the solve, m - m^0, at the far pairs and every periodic image (the slow
/// MutualDipoles' G at the solve's positions times the change, less the sweep pairs' share;
/// far_field_product.hpp) is computed from the last step's moments and added to H_rest until
/// the next one. It is what the slab's demagnetization and the rest of the cell answer to a
/// contact that snaps shut: in the paper scene at K = 80 it halves the moments' error
/// (docs/performance.md). With the slow forces extrapolated, H_rest's extrapolation then keeps
/// only the part due to the motion: at each solve the moments' part of its change since the solve
/// before, the far field of m^0 - m^(-1) with the new G, is taken out. So L must be below K: an
/// interval without a product is worse than L = 0, and the first solve after one warns (once).
/// With `far_forces` (the default when L > 0) the far pairs' and images' forces follow the same
/// change at each product: the Sum's force pass at the solve's positions for the last step's
/// moments, less its pass for m^0 (at the solve) and less every near pair's change at r^0
/// (far_field_product.hpp); the difference is held until the next product, and with the forces
/// extrapolated its moments' part at each solve (for m^0 - m^(-1)) joins the share of the
/// extrapolation this policy follows. In the paper scene it takes the K = 80 error from 4.6e-3
/// to 3.6e-3 (docs/performance.md).
/// With `far_motion` (off by default; L > 0) the far pairs' and images' field on the moments
/// also follows the particles' motion since the solve at each product: the Sum's first-order
/// field of the displacements, `add_motion_field` (dipole_sum.hpp; per pair (dG_ij / dd) .
/// (dx_j - dx_i) m_j for the last step's moments), less the sweep pairs' share ((dT / dd)(r^0),
/// DipoleCoupling::field_change), held until the next product; the rest field is then not
/// extrapolated (the forces still are). The far motion is not on a line through the solves
/// where contacts form within an interval (docs/magnetics.md).
///
/// G comes from the slow MutualDipoles through NearFieldUpdate::follow_slow, which a Simulation calls before
/// each evaluation when the MutualDipoles comes earlier in its force set (a caller that drives
/// the policy by hand calls it before each compute_field); L > 0 without it is refused. The
/// cost, every L steps and once more at each solve: one product with G (dense; at 362 particles
/// ~0.4 ms on one thread of the machine of 2026-12-20) and a loop over the sweep pairs (~0.17 ms
/// for the paper scene's ~6.5 k at a 20 um reach); with far_forces, one force pass of the Sum
/// more (~1.1 ms with SlabEwaldSum's stored pair gradients) and a kernel evaluation per near
/// pair, and two more passes at each solve; with far_motion, the motion's contraction in the
/// same pass over the stored pair gradients (~1.8 ms for both, docs/performance.md).

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/far_field_product.hpp"

#include <algorithm>
#include <cstddef>
#include <span>
#include <vector>

namespace mrfluid::magnetic::detail {

class FarFieldFollower {
 public:
  /// The handle on the slow Sum, bound for one evaluation.
  [[nodiscard]] FieldProduct& product() noexcept { return product_; }
  [[nodiscard]] const FieldProduct& product() const noexcept { return product_; }

  /// At a solve: the particles at the solve's positions and, with `far_forces`, F_sum(m^0) [N].
  void record_solve(const Particles& particles, const Domain& domain, const StepContext& ctx,
                    std::span<const Vec3> solve_moment_A_m2, bool far_forces) {
    solve_particles_ = particles;
    solve_particles_valid_ = true;
    solve_sum_force_.clear();
    if (far_forces) {
      solve_sum_force_.resize(particles.size());
      product_.forces(solve_particles_, domain, solve_moment_A_m2, solve_sum_force_, ctx);
    }
  }

  /// At a solve with the solve before recorded (the extrapolation's rates): takes the moments'
  /// part of the changes since that solve out, the far field of m^0 - m^(-1) with this solve's G
  /// from `rest_field_change` [A/m] and, with `far_forces`, the far forces' change
  /// F_far(m^0) - F_far(m^(-1)) from `followed_force_change` [N] (this policy follows it itself).
  template <class Pair, DipoleKernel Kernel>
  void take_out_moments_part(const Domain& domain, const StepContext& ctx, std::span<const Pair> pairs,
                             std::size_t sweep_pairs, const Kernel& kernel, std::span<const Vec3> previous_moment_A_m2,
                             std::span<const Vec3> solve_moment_A_m2, bool far_forces,
                             std::span<Vec3> rest_field_change, std::span<Vec3> followed_force_change) {
    const Index n = solve_moment_A_m2.size();
    change_.resize(n);
    for (Index i = 0; i < n; ++i) change_[i] = solve_moment_A_m2[i] - previous_moment_A_m2[i];
    far_field_of_change(product_, solve_particles_, domain, pairs, sweep_pairs, kernel, change_, far_field_);
    for (Index i = 0; i < n; ++i) rest_field_change[i] -= far_field_[i];
    if (far_forces) {
      far_force_of_change(product_, solve_particles_, domain, ctx, pairs, kernel, previous_moment_A_m2,
                          solve_moment_A_m2, solve_sum_force_, sum_force_, far_force_);
      for (Index i = 0; i < n; ++i) followed_force_change[i] -= far_force_[i];
    }
  }

  /// After a solve: nothing held until the first product.
  void clear_held(Index n) {
    far_field_.assign(n, Vec3::Zero());
    far_force_.clear();
    motion_field_.clear();
  }

  /// A product: from the near block's moments `updated` and the solve's `solve_moment`, at the
  /// current positions of `particles` (for the displacements since `solve_position` [m]).
  template <class Pair, DipoleKernel Kernel>
  void product_step(const Particles& particles, const Domain& domain, const StepContext& ctx,
                    std::span<const Vec3> solve_position, std::span<const Pair> pairs, std::size_t sweep_pairs,
                    const Kernel& kernel, std::span<const Vec3> updated, std::span<const Vec3> solve_moment,
                    bool far_forces, bool far_motion) {
    const Index n = particles.size();
    change_.resize(n);
    for (Index i = 0; i < n; ++i) change_[i] = updated[i] - solve_moment[i];
    if (!solve_particles_valid_) {  // after a checkpoint's load: G as the last solve had it
      solve_particles_ = particles;
      std::copy(solve_position.begin(), solve_position.end(), solve_particles_.position().begin());
      solve_particles_valid_ = true;
      product_.prepare(solve_particles_, domain, ctx);
      solve_sum_force_.clear();  // F_sum(m^0) again below
    }
    far_field_of_change(product_, solve_particles_, domain, pairs, sweep_pairs, kernel, change_, far_field_);
    if (far_forces && solve_sum_force_.size() != n) {  // after a checkpoint's load
      solve_sum_force_.resize(n);
      product_.forces(solve_particles_, domain, solve_moment, solve_sum_force_, ctx);
    }
    if (far_motion) {  // the displacements since the solve, at this step
      const auto x = particles.position();
      displacement_.resize(n);
      for (Index i = 0; i < n; ++i) displacement_[i] = domain.minimum_image(x[i] - solve_position[i]);
    }
    if (far_forces && far_motion) {  // one pass over the Sum's pairs for both
      sum_force_.resize(n);
      motion_field_.resize(n);
      product_.forces_and_motion_field(solve_particles_, domain, updated, displacement_, sum_force_, motion_field_, ctx);
      far_force_change_from(solve_particles_, pairs, kernel, updated, solve_moment, sum_force_, solve_sum_force_,
                            far_force_);
      take_out_sweep_pairs_motion(solve_particles_, pairs, sweep_pairs, kernel, displacement_, updated,
                                  std::span<Vec3>(motion_field_));
    } else if (far_forces) {
      far_force_of_change(product_, solve_particles_, domain, ctx, pairs, kernel, updated, solve_moment,
                          solve_sum_force_, sum_force_, far_force_);
    } else if (far_motion) {
      far_motion_field(product_, solve_particles_, domain, pairs, sweep_pairs, kernel, displacement_, updated,
                       motion_field_);
    }
  }

  /// field += the held far field of the moments' change and of the motion [A/m].
  void add_held_field(std::span<Vec3> field) const {
    const Index n = field.size();
    if (far_field_.size() == n) {
      for (Index i = 0; i < n; ++i) field[i] += far_field_[i];
    }
    if (motion_field_.size() == n) {
      for (Index i = 0; i < n; ++i) field[i] += motion_field_[i];
    }
  }
  /// force += the held far forces' change [N] (far_forces).
  void add_held_forces(std::span<Vec3> force) const {
    const Index n = force.size();
    if (far_force_.size() != n) return;
    for (Index i = 0; i < n; ++i) force[i] += far_force_[i];
  }

  /// Checkpoint: the held fields and forces (the solve's particles are rebuilt at the next
  /// product, and F_sum(m^0) with them).
  void save(OutArchive& out) const {
    out.write(far_field_);
    out.write(far_force_);
    out.write(motion_field_);
  }
  void load(InArchive& in) {
    in.read(far_field_);
    in.read(far_force_);
    in.read(motion_field_);
    solve_particles_valid_ = false;
  }

 private:
  FieldProduct product_;               ///< G of the slow MutualDipoles, for one evaluation
  std::vector<Vec3> far_field_;        ///< H_far of m - m^0 at the last product [A/m]
  std::vector<Vec3> change_;           ///< scratch: a change of moments [A m^2]
  std::vector<Vec3> far_force_;        ///< dF_far of m - m^0 at the last product [N] (far_forces)
  std::vector<Vec3> motion_field_;     ///< H_far of the motion since the solve at the last product [A/m] (far_motion)
  std::vector<Vec3> displacement_;     ///< scratch: x - x^0 (minimum image) [m] (far_motion)
  std::vector<Vec3> solve_sum_force_;  ///< F_sum(m^0) at the solve [N] (far_forces)
  std::vector<Vec3> sum_force_;        ///< scratch: F_sum of the product's moments [N]
  /// The particles at the solve's positions, for G at those positions with any Sum (one that
  /// keeps a dense matrix ignores them); rebuilt from the solve's positions after a load.
  Particles solve_particles_;
  bool solve_particles_valid_ = false;
};

}  // namespace mrfluid::magnetic::detail
