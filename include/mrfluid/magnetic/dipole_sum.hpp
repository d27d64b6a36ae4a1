#pragma once
/// \file dipole_sum.hpp
/// The long-range-treatment concept: how the dipoles of all particles (and of their periodic or
/// wall images) add up at each particle. One policy per treatment: IsolatedSum (no images, this
/// library's reference, isolated_sum.hpp); Magnetics II adds minimum image, periodic images with
/// a continuum tail, slab Ewald and wall images behind the same four expressions. The dipole
/// interaction itself (point dipole or a regularised overlap kernel) is the Sum's own template
/// parameter (dipole.hpp, DipoleKernel).
///
/// With G the symmetric 3N x 3N interaction matrix (the block G_ij maps m_j to its field at x_i,
/// all images of j included; G_ii holds i's own images, zero without images):
///
/// | expression (s: S&, cs: const S&)                 | type   | meaning                        |
/// |--------------------------------------------------|--------|--------------------------------|
/// | `s.prepare(particles, domain, ctx)`              | void   | once per field evaluation, before the others: set up for the current positions (image lists, Ewald tables) |
/// | `cs.apply(particles, domain, moments, field)`    | void   | field[i] = sum_j G_ij m_j [A/m] (overwrites) |
/// | `cs.assemble(particles, domain, G)`              | void   | G as a dense Eigen::MatrixXd (resized to 3N x 3N) |
/// | `cs.add_forces(particles, domain, moments, force, ctx)` | double | force[i] += mu0 (m_i . grad) of the field of the other dipoles (and images) at x_i [N]; returns the interaction energy -(mu0/2) sum_i m_i . (G m)_i [J] |
///
/// Optional: `cs.add_forces_without_energy(particles, domain, moments, force, ctx)`, the same
/// forces without the energy, for a Sum whose energy costs extra (SlabEwaldSum's dense product);
/// NearFieldUpdate's far forces use it where it is there (far_field_product.hpp).
/// Optional: `cs.add_motion_field(particles, domain, displacement, moments, field)`, field[i] +=
/// the first-order change of (G m)_i [A/m] when the particles move from the prepared positions
/// by displacement [m] (SlabEwaldSum, IsolatedSum); NearFieldUpdate's far_motion needs it.
/// Optional: `cs.add_forces_and_motion_field(particles, domain, moments, displacement, force,
/// field, ctx)`, add_forces_without_energy and add_motion_field for the same moments in one pass
/// (SlabEwaldSum; far_field_product.hpp calls the two where it is missing).
///
/// Positions are the wrapped ones (Particles::position()). A Sum flags problems (coincident
/// centres) through ctx and never throws.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"

#include <Eigen/Core>

#include <concepts>
#include <span>

namespace mrfluid::magnetic {

template <class S>
concept DipoleSum = requires(S& s, const S& cs, const Particles& p, const Domain& d,
                             const StepContext& ctx, std::span<const Vec3> moments,
                             std::span<Vec3> out, Eigen::MatrixXd& dense) {
  s.prepare(p, d, ctx);
  cs.apply(p, d, moments, out);
  cs.assemble(p, d, dense);
  { cs.add_forces(p, d, moments, out, ctx) } -> std::convertible_to<double>;
};

}  // namespace mrfluid::magnetic
