#pragma once
/// \file stress.hpp
/// The virial stress tensor of the particles, split by contribution, plus the suspending fluid's
/// own viscous stress and the wall shear stress. Sources: the virial (Irving-Kirkwood) stress of a
/// particle system, e.g. Allen & Tildesley, "Computer Simulation of Liquids" (2nd ed., 2017),
/// §2.7; Batchelor, J. Fluid Mech. 41, 545 (1970) for the particle stress of a suspension.
///
/// Convention (docs/analysis.md): the Cauchy stress, tension positive; sigma_ab is the a-component
/// of the traction on a plane of normal b (t_a = sigma_ab n_b); SI [Pa]; V the volume [m^3].
///   pair part     sigma_ab = +(1/V) sum_pairs F_i,a r_ij,b      r_ij = x_j - x_i (minimum image),
///                                                               F_i the force on i from j
///   body part     sigma_ab = -(1/V) sum_i F_i,a (x_i - x_ref)_b  per-particle forces (drag, ...)
///   kinetic part  sigma_ab = -(1/V) sum_i m_i v'_a v'_b,        v' = v_i - u(x_i)
///   fluid         sigma    = mu (grad u + grad u^T);   simple shear u_x = gamma_dot z:
///                                                      sigma_xz = sigma_zx = mu gamma_dot
/// So a stretched (attracting) bond along z gives sigma_zz > 0, a compressed (repelling) bond
/// sigma_zz < 0 (a pressure), and chains in tension tilted towards +x give sigma_xz > 0, the
/// stress resisting +x shear (the MR effect). A pair force written as two body forces gives the
/// same tensor as the pair part, so the parts add consistently. In this convention the pair
/// part is the negative of the pressure-tensor virial -(1/V) sum (x_i - x_j) (x) F_i.
///
/// The virial theorem (time average of d/dt sum m v (x) x = 0) says that in a steady state the
/// pair + kinetic parts balance the body part of all external forces (walls, drag, field
/// gradients): their sum averages to zero. The body part depends on x_ref unless the forces sum
/// to zero (shifting x_ref by c adds (1/V) (sum F) (x) c), and its columns b along a periodic axis
/// depend on where positions are wrapped: only columns b along bounded axes (here z: xz, yz, zz)
/// are meaningful. The pair part uses the minimum image, so a record from a long-range sum over
/// periodic images must carry its own separation (ImagePairForceRecord).

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"

#include <concepts>
#include <cstddef>
#include <ranges>
#include <span>
#include <string>

namespace mrfluid::analysis {

/// A pairwise force from any source (a magnetic solver, a test): the force on i from j [N]; j
/// receives -force_i_N. The separation is the minimum image of x_j - x_i.
struct PairForceRecord {
  Index i = 0;
  Index j = 0;
  Vec3 force_i_N = Vec3::Zero();
};

/// A pairwise force with its own separation r_ij = x_j' - x_i [m], for a periodic image j' of j
/// beyond the minimum image (long-range sums).
struct ImagePairForceRecord {
  Index i = 0;
  Index j = 0;
  Vec3 separation_m = Vec3::Zero();
  Vec3 force_i_N = Vec3::Zero();
};

/// A record with storage indices i, j and the force on i, force_i_N [N] (PairRecord of
/// integrate/pair_store.hpp, PairForceRecord, ImagePairForceRecord, or a user's struct).
template <class R>
concept PairForceRecordLike = requires(const R& r) {
  { r.i } -> std::convertible_to<Index>;
  { r.j } -> std::convertible_to<Index>;
  { r.force_i_N } -> std::convertible_to<Vec3>;
};

/// A record that states its separation r_ij [m] itself.
template <class R>
concept HasExplicitSeparation = requires(const R& r) {
  { r.separation_m } -> std::convertible_to<Vec3>;
};

/// The pair part of the virial stress [Pa] of `records` (each pair once) over volume_m3 [m^3].
/// Throws InvalidArgument for a record whose indices are out of range.
template <std::ranges::input_range Records>
  requires PairForceRecordLike<std::ranges::range_value_t<Records>>
[[nodiscard]] Mat3 pair_virial_stress_Pa(const Particles& particles, const Domain& domain,
                                         const Records& records, double volume_m3) {
  require_positive("pair_virial_stress_Pa volume_m3", volume_m3);
  using Record = std::ranges::range_value_t<Records>;
  const auto x = particles.position();
  const Index n = particles.size();
  Mat3 sum = Mat3::Zero();
  std::size_t k = 0;
  for (const auto& record : records) {
    const Index i = record.i;
    const Index j = record.j;
    if (i >= n || j >= n) {
      throw InvalidArgument("pair_virial_stress_Pa records[" + std::to_string(k) + "]",
                            "(" + std::to_string(i) + ", " + std::to_string(j) + ")",
                            "storage indices below the number of particles, " + std::to_string(n));
    }
    Vec3 separation;
    if constexpr (HasExplicitSeparation<Record>) {
      separation = record.separation_m;
    } else {
      separation = domain.minimum_image(x[j] - x[i]);
    }
    const Vec3 force_i = record.force_i_N;
    sum += force_i * separation.transpose();
    ++k;
  }
  return sum / volume_m3;
}

/// The pair part of the virial stress [Pa] of a pairwise law evaluated here on every pair (i < j),
/// O(N^2), with the minimum-image separation: `force_on_i(r_ij, i, j)` returns the force on i
/// [N] for separation r_ij = x_j - x_i [m]. For a law the Snapshot's pairs do not carry, e.g. the
/// magnetic virial from the current moments with magnetic::dipole_pair_force. Images beyond the
/// minimum image are left out (give ImagePairForceRecords to pair_virial_stress_Pa for those).
template <class PairForceFunction>
  requires std::invocable<const PairForceFunction&, const Vec3&, Index, Index>
[[nodiscard]] Mat3 all_pairs_virial_stress_Pa(const Particles& particles, const Domain& domain,
                                              const PairForceFunction& force_on_i, double volume_m3) {
  require_positive("all_pairs_virial_stress_Pa volume_m3", volume_m3);
  const auto x = particles.position();
  Mat3 sum = Mat3::Zero();
  for (Index i = 0; i < particles.size(); ++i) {
    for (Index j = i + 1; j < particles.size(); ++j) {
      const Vec3 separation = domain.minimum_image(x[j] - x[i]);
      const Vec3 force_i = force_on_i(separation, i, j);
      sum += force_i * separation.transpose();
    }
  }
  return sum / volume_m3;
}

/// The body part of the virial stress [Pa] of per-particle forces `force_N` (by storage index,
/// one per particle) about `reference_m`, over volume_m3. See the file comment on its meaning.
[[nodiscard]] inline Mat3 body_force_virial_stress_Pa(const Particles& particles,
                                                      std::span<const Vec3> force_N,
                                                      const Vec3& reference_m, double volume_m3) {
  require_positive("body_force_virial_stress_Pa volume_m3", volume_m3);
  require_finite_vector("body_force_virial_stress_Pa reference_m", reference_m);
  if (force_N.size() != particles.size()) {
    throw InvalidArgument("body_force_virial_stress_Pa force_N.size()",
                          std::to_string(force_N.size()),
                          "the number of particles, " + std::to_string(particles.size()));
  }
  const auto x = particles.position();
  Mat3 sum = Mat3::Zero();
  for (Index i = 0; i < particles.size(); ++i) {
    sum += force_N[i] * (x[i] - reference_m).transpose();
  }
  return -sum / volume_m3;
}

/// A fluid at rest everywhere: the default local fluid velocity of kinetic_stress_Pa.
struct FluidAtRest {
  Vec3 operator()(const Vec3& /*position_m*/) const noexcept { return Vec3::Zero(); }
};

/// The kinetic part of the virial stress [Pa]: -(1/V) sum m v' (x) v', with v' the velocity
/// relative to the local fluid velocity `fluid_velocity(x_i)` [m/s] (e.g. the Couette profile).
/// Masses are the particles' own (no added mass).
template <class FluidVelocity = FluidAtRest>
  requires std::invocable<const FluidVelocity&, const Vec3&>
[[nodiscard]] Mat3 kinetic_stress_Pa(const Particles& particles, double volume_m3,
                                     const FluidVelocity& fluid_velocity = FluidVelocity{}) {
  require_positive("kinetic_stress_Pa volume_m3", volume_m3);
  const auto x = particles.position();
  const auto v = particles.velocity();
  const auto m = particles.mass();
  Mat3 sum = Mat3::Zero();
  for (Index i = 0; i < particles.size(); ++i) {
    const Vec3 u = fluid_velocity(x[i]);
    const Vec3 relative = v[i] - u;
    sum += m[i] * relative * relative.transpose();
  }
  return -sum / volume_m3;
}

/// The viscous stress [Pa] of a Newtonian fluid of viscosity mu [Pa s] with velocity gradient
/// G_ab = du_a/dx_b [1/s]: mu (G + G^T). The suspending fluid's own stress, not weighted by the
/// fluid volume fraction.
[[nodiscard]] inline Mat3 newtonian_fluid_stress_Pa(double viscosity_Pa_s,
                                                    const Mat3& velocity_gradient_1_s) {
  require_non_negative("newtonian_fluid_stress_Pa viscosity_Pa_s", viscosity_Pa_s);
  return viscosity_Pa_s * (velocity_gradient_1_s + velocity_gradient_1_s.transpose());
}

/// The viscous stress [Pa] of simple shear u_x = gamma_dot z: xz = zx = mu gamma_dot, all else 0.
[[nodiscard]] inline Mat3 simple_shear_fluid_stress_Pa(double viscosity_Pa_s,
                                                       double shear_rate_1_s) {
  require_finite("simple_shear_fluid_stress_Pa shear_rate_1_s", shear_rate_1_s);
  Mat3 gradient = Mat3::Zero();
  gradient(axis::x, axis::z) = shear_rate_1_s;
  return newtonian_fluid_stress_Pa(viscosity_Pa_s, gradient);
}

/// The area [m^2] of a z wall spanning the domain's x-y cross-section: L_x L_y.
[[nodiscard]] inline double wall_area_m2(const Domain& domain) noexcept {
  return domain.length().x() * domain.length().y();
}

/// The shear stress on a wall [Pa]: the total x force the particles exert on it [N] over its
/// area [m^2]. Sign as given: with the upper wall moving in +x, the particles drag it back, so
/// its value is negative while the lower wall's (dragged forward) is positive.
[[nodiscard]] inline double wall_shear_stress_Pa(double wall_force_x_N, double wall_area_m2) {
  require_finite("wall_shear_stress_Pa wall_force_x_N", wall_force_x_N);
  require_positive("wall_shear_stress_Pa wall_area_m2", wall_area_m2);
  return wall_force_x_N / wall_area_m2;
}

/// The stress split by contribution [Pa]; each part filled by the caller from the functions
/// above (contact and magnetic from pair_virial_stress_Pa of their own forces, drag from
/// body_force_virial_stress_Pa, ...). A part that does not apply stays zero.
struct StressBreakdown {
  Mat3 contact_Pa = Mat3::Zero();   ///< pair part of the contact forces
  Mat3 magnetic_Pa = Mat3::Zero();  ///< pair part of the dipole forces (+ body part of field gradients)
  Mat3 drag_Pa = Mat3::Zero();      ///< body part of the fluid forces on the particles
  Mat3 kinetic_Pa = Mat3::Zero();   ///< kinetic part, relative to the local fluid velocity
  Mat3 fluid_Pa = Mat3::Zero();     ///< the suspending fluid's viscous stress

  [[nodiscard]] Mat3 total_Pa() const {
    return contact_Pa + magnetic_Pa + drag_Pa + kinetic_Pa + fluid_Pa;
  }
  /// The particles' part alone (everything but the fluid).
  [[nodiscard]] Mat3 particles_Pa() const { return contact_Pa + magnetic_Pa + drag_Pa + kinetic_Pa; }
};

}  // namespace mrfluid::analysis
