#pragma once
/// \file far_field_product.hpp
/// The far field of a change of moments, for NearFieldUpdate (near_field_update.hpp): the
/// product of the slow MutualDipoles' interaction matrix G with the change dm, less the share of
/// the pairs that the update's sweeps follow themselves,
///
///     H_far,i = (G dm)_i - sum_{j in sweep pairs of i} T(r^0_ij) dm_j,
///
/// G from the Sum's `apply` (dipole_sum.hpp): every other particle and every periodic image,
/// the slab's demagnetization included. NearFieldUpdate passes the particles at the solve's
/// positions, so that G is the solve's for any Sum (SlabEwaldSum's dense matrix is), and T(r^0),
/// the pair tensor at the separation recorded at the solve, takes out exactly the sweep pairs'
/// blocks, as the update's rest field leaves them out. With far_motion, the Sum's first-order
/// field of the particles' motion since the solve, less the sweep pairs' share, likewise.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"

#include <algorithm>
#include <span>
#include <vector>

namespace mrfluid::magnetic::detail {

/// A non-owning handle on a Sum's `apply`, `add_forces`, its optional motion field passes (and `prepare`, for after a
/// checkpoint's load, which does not store the Sum's set-up), set for one evaluation (NearFieldUpdate::follow_slow) and
/// cleared after it, so that a copied or moved Simulation never calls through a stale one.
class FieldProduct {
 public:
  template <DipoleSum S>
  void bind(S& sum) noexcept {
    sum_ = &sum;
    apply_ = [](const void* s, const Particles& p, const Domain& d, std::span<const Vec3> m, std::span<Vec3> h) {
      static_cast<const S*>(s)->apply(p, d, m, h);
    };
    prepare_ = [](void* s, const Particles& p, const Domain& d, const StepContext& ctx) {
      static_cast<S*>(s)->prepare(p, d, ctx);
    };
    // A Sum that can skip the energy (SlabEwaldSum's dense product) does.
    add_forces_ = [](const void* s, const Particles& p, const Domain& d, std::span<const Vec3> m, std::span<Vec3> f,
                     const StepContext& ctx) {
      const S& bound = *static_cast<const S*>(s);
      if constexpr (requires { bound.add_forces_without_energy(p, d, m, f, ctx); }) {
        bound.add_forces_without_energy(p, d, m, f, ctx);
      } else {
        static_cast<void>(bound.add_forces(p, d, m, f, ctx));
      }
    };
    // The first-order field of the particles' motion, where the Sum has it (SlabEwaldSum).
    motion_ = nullptr;
    if constexpr (requires(const S& bound, const Particles& p, const Domain& d, std::span<const Vec3> v, std::span<Vec3> h) {
                    bound.add_motion_field(p, d, v, v, h);
                  }) {
      motion_ = [](const void* s, const Particles& p, const Domain& d, std::span<const Vec3> dx, std::span<const Vec3> m,
                   std::span<Vec3> h) { static_cast<const S*>(s)->add_motion_field(p, d, dx, m, h); };
    }
    fused_ = nullptr;
    if constexpr (requires(const S& bound, const Particles& p, const Domain& d, std::span<const Vec3> v, std::span<Vec3> h,
                           const StepContext& ctx) { bound.add_forces_and_motion_field(p, d, v, v, h, h, ctx); }) {
      fused_ = [](const void* s, const Particles& p, const Domain& d, std::span<const Vec3> m, std::span<const Vec3> dx,
                  std::span<Vec3> f, std::span<Vec3> h, const StepContext& ctx) {
        static_cast<const S*>(s)->add_forces_and_motion_field(p, d, m, dx, f, h, ctx);
      };
    }
  }
  /// force = the Sum's forces for the moments [N], field = their first-order motion field for
  /// the displacements [A/m] (both overwritten): one pass where the Sum has
  /// `add_forces_and_motion_field` (SlabEwaldSum's dense mode reads each stored pair gradient
  /// once), else the two.
  void forces_and_motion_field(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
                               std::span<const Vec3> displacement_m, std::span<Vec3> force_N, std::span<Vec3> field_A_m,
                               const StepContext& ctx) const {
    if (fused_ == nullptr) {
      forces(particles, domain, moment_A_m2, force_N, ctx);
      motion_field(particles, domain, displacement_m, moment_A_m2, field_A_m);
      return;
    }
    std::fill(force_N.begin(), force_N.end(), Vec3::Zero());
    std::fill(field_A_m.begin(), field_A_m.end(), Vec3::Zero());
    fused_(sum_, particles, domain, moment_A_m2, displacement_m, force_N, field_A_m, ctx);
  }
  /// Whether the bound Sum has `add_motion_field`.
  [[nodiscard]] bool has_motion_field() const noexcept { return motion_ != nullptr; }
  /// field[i] = the first-order change of sum_j G_ij m_j for the displacements [A/m] (overwrites).
  void motion_field(const Particles& particles, const Domain& domain, std::span<const Vec3> displacement_m,
                    std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m) const {
    std::fill(field_A_m.begin(), field_A_m.end(), Vec3::Zero());
    motion_(sum_, particles, domain, displacement_m, moment_A_m2, field_A_m);
  }
  void reset() noexcept {
    fused_ = nullptr;
    motion_ = nullptr;
    sum_ = nullptr;
    apply_ = nullptr;
    prepare_ = nullptr;
    add_forces_ = nullptr;
  }
  /// The Sum set up again for these (the last solve's) positions.
  void prepare(const Particles& particles, const Domain& domain, const StepContext& ctx) const {
    prepare_(sum_, particles, domain, ctx);
  }
  [[nodiscard]] bool bound() const noexcept { return sum_ != nullptr; }
  /// field[i] = sum_j G_ij m_j [A/m]
  void operator()(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
                  std::span<Vec3> field_A_m) const {
    apply_(sum_, particles, domain, moment_A_m2, field_A_m);
  }
  /// force[i] = the Sum's force on i for these moments [N] (overwrites)
  void forces(const Particles& particles, const Domain& domain, std::span<const Vec3> moment_A_m2,
              std::span<Vec3> force_N, const StepContext& ctx) const {
    std::fill(force_N.begin(), force_N.end(), Vec3::Zero());
    add_forces_(sum_, particles, domain, moment_A_m2, force_N, ctx);
  }

 private:
  void* sum_ = nullptr;
  void (*apply_)(const void*, const Particles&, const Domain&, std::span<const Vec3>, std::span<Vec3>) = nullptr;
  void (*prepare_)(void*, const Particles&, const Domain&, const StepContext&) = nullptr;
  void (*add_forces_)(const void*, const Particles&, const Domain&, std::span<const Vec3>, std::span<Vec3>,
                      const StepContext&) = nullptr;
  void (*motion_)(const void*, const Particles&, const Domain&, std::span<const Vec3>, std::span<const Vec3>,
                  std::span<Vec3>) = nullptr;
  void (*fused_)(const void*, const Particles&, const Domain&, std::span<const Vec3>, std::span<const Vec3>,
                 std::span<Vec3>, std::span<Vec3>, const StepContext&) = nullptr;
};

/// Calls visit(pair, coupling, unit, r) for each of `pairs` at its recorded separation r^0 > 0
/// (members i, j and reference_separation_m, as NearFieldPair), the kernel's coupling there.
template <class Pair, DipoleKernel Kernel, class Visit>
void for_each_recorded_pair(const Particles& particles, std::span<const Pair> pairs, const Kernel& kernel, Visit&& visit) {
  const auto a = particles.radius();
  for (const Pair& p : pairs) {
    const double r = p.reference_separation_m.norm();
    if (!(r > 0.0)) continue;
    visit(p, kernel.coupling(r, a[p.i], a[p.j]), Vec3(p.reference_separation_m / r), r);
  }
}

/// H_far of the change `change_A_m2` into `field_A_m` (resized), the sweep pairs being the first
/// `sweep_pairs` of `pairs` (members i, j and reference_separation_m, as NearFieldPair).
template <class Pair, DipoleKernel Kernel>
void far_field_of_change(const FieldProduct& product, const Particles& particles, const Domain& domain,
                         std::span<const Pair> pairs, std::size_t sweep_pairs, const Kernel& kernel,
                         std::span<const Vec3> change_A_m2, std::vector<Vec3>& field_A_m) {
  field_A_m.resize(particles.size());
  product(particles, domain, change_A_m2, field_A_m);
  for_each_recorded_pair(particles, pairs.first(sweep_pairs), kernel,
                         [&](const Pair& p, const DipoleCoupling& c, const Vec3& unit, double /*r*/) {
                           field_A_m[p.i] -= c.field(unit, change_A_m2[p.j]);
                           field_A_m[p.j] -= c.field(unit, change_A_m2[p.i]);
                         });
}

/// The sweep pairs' share taken out of a Sum's motion field `field_A_m` (far_motion_field).
template <class Pair, DipoleKernel Kernel>
void take_out_sweep_pairs_motion(const Particles& particles, std::span<const Pair> pairs, std::size_t sweep_pairs,
                                 const Kernel& kernel, std::span<const Vec3> displacement_m,
                                 std::span<const Vec3> moment_A_m2, std::span<Vec3> field_A_m) {
  for_each_recorded_pair(particles, pairs.first(sweep_pairs), kernel,
                         [&](const Pair& p, const DipoleCoupling& c, const Vec3& unit, double r) {
                           const Vec3 delta = displacement_m[p.j] - displacement_m[p.i];
                           field_A_m[p.i] -= c.field_change(unit, r, moment_A_m2[p.j], delta);
                           field_A_m[p.j] -= c.field_change(unit, r, moment_A_m2[p.i], delta);
                         });
}

/// The far pairs' and images' first-order field of the particles' motion since the solve,
///
///     H_motion,i = sum_j (dG_ij / dd) . (dx_j - dx_i) m_j - sum_{j in sweep pairs of i} (dT / dd)(r^0_ij) . (dx_j - dx_i) m_j,
///
/// into `field_A_m` (resized): the Sum's motion field at the solve's positions (`particles`)
/// less the sweep pairs' share, which the sweeps follow at their current separations.
template <class Pair, DipoleKernel Kernel>
void far_motion_field(const FieldProduct& product, const Particles& particles, const Domain& domain,
                      std::span<const Pair> pairs, std::size_t sweep_pairs, const Kernel& kernel,
                      std::span<const Vec3> displacement_m, std::span<const Vec3> moment_A_m2,
                      std::vector<Vec3>& field_A_m) {
  field_A_m.resize(particles.size());
  product.motion_field(particles, domain, displacement_m, moment_A_m2, field_A_m);
  take_out_sweep_pairs_motion(particles, pairs, sweep_pairs, kernel, displacement_m, moment_A_m2,
                              std::span<Vec3>(field_A_m));
}

}  // namespace mrfluid::magnetic::detail

namespace mrfluid::magnetic::detail {

/// far_force_of_change with F_sum(m) given (`sum_force_N`, e.g. from a fused pass).
template <class Pair, DipoleKernel Kernel>
void far_force_change_from(const Particles& particles, std::span<const Pair> pairs, const Kernel& kernel,
                           std::span<const Vec3> moment_A_m2, std::span<const Vec3> reference_A_m2,
                           std::span<const Vec3> sum_force_N, std::span<const Vec3> reference_force_N,
                           std::vector<Vec3>& force_change_N) {
  const Index n = particles.size();
  force_change_N.resize(n);
  for (Index i = 0; i < n; ++i) force_change_N[i] = sum_force_N[i] - reference_force_N[i];
  for_each_recorded_pair(particles, pairs, kernel, [&](const Pair& p, const DipoleCoupling& c, const Vec3& unit, double r) {
    const Vec3 change = c.force_on_i(unit, r, moment_A_m2[p.i], moment_A_m2[p.j]) -
                        c.force_on_i(unit, r, reference_A_m2[p.i], reference_A_m2[p.j]);
    force_change_N[p.i] -= change;
    force_change_N[p.j] += change;
  });
}

/// The change of the far pairs' and images' forces [N] when the moments go from `reference` to
/// `moment` at the solve's positions (the Sum's force pass, exact for its bilinear forces, less
/// every near pair's force change at its recorded separation, which the update follows itself),
///
///     dF_far,i = F_sum,i(m) - F_sum,i(m_ref) - sum_{j near i} [F_ij(m_i, m_j, r^0_ij) - F_ij(m_ref,i, m_ref,j, r^0_ij)],
///
/// into `force_change_N` (resized); `reference_force_N` = F_sum(m_ref), and `scratch` holds
/// F_sum(m). The pair terms cancel in pairs: the change conserves momentum.
template <class Pair, DipoleKernel Kernel>
void far_force_of_change(const FieldProduct& product, const Particles& particles, const Domain& domain,
                         const StepContext& ctx, std::span<const Pair> pairs, const Kernel& kernel,
                         std::span<const Vec3> moment_A_m2, std::span<const Vec3> reference_A_m2,
                         std::span<const Vec3> reference_force_N, std::vector<Vec3>& scratch,
                         std::vector<Vec3>& force_change_N) {
  scratch.resize(particles.size());
  product.forces(particles, domain, moment_A_m2, scratch, ctx);
  far_force_change_from(particles, pairs, kernel, moment_A_m2, reference_A_m2, scratch, reference_force_N, force_change_N);
}

}  // namespace mrfluid::magnetic::detail
