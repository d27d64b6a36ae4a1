#pragma once
/// \file fixed_induced_dipoles.hpp
/// Fixed induced dipoles: each sphere is magnetized by the applied field alone (no mutual
/// induction, no solve), and the dipoles then attract and repel each other. The cheapest model;
/// exact in the dilute limit, it underestimates moments in chains (by 2.5x in a long chain at
/// mu_r = 3000, PHYSICS.md). A field policy (core/concepts.hpp, FieldForce).
///
///     m_i = g_i( H_ext(x_i) )                          (g: the magnetization law)
///     F_i = mu0 grad H_ext(x_i) m_i + sum_j F_ij(m_i, m_j)   (dipole.hpp; F_ji = -F_ij)
///     U   = sum_i [ W_i(m_i) - mu0 m_i . H_ext(x_i) ] - (mu0/2) sum_i m_i . (G m)_i
///
/// For linear spheres W_i - mu0 m_i . H_ext = -(mu0/2) alpha_i |H_ext|^2, the potential of the
/// gradient force; the pair term is the dipole-dipole energy at fixed moments, so in a uniform
/// field F = -grad U exactly (in a non-uniform field the moments' dependence on position is not
/// fed back into the pair forces: U is then the energy of the model, not of a potential).
/// No magnetic torque (moments parallel to the applied field; see mutual_dipoles.hpp).
/// Two such dipoles head to tail under Stokes drag meet after
/// t = mu (r0^5 / a^5 - 32) / (40 mu0 beta^2 H0^2) (PHYSICS.md).

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/field_source.hpp"
#include "mrfluid/magnetic/isolated_sum.hpp"
#include "mrfluid/magnetic/linear_magnetization.hpp"
#include "mrfluid/magnetic/magnetization.hpp"

#include <span>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

template <FieldSource Sources, MagnetizationLaw Law = LinearMagnetization,
          DipoleSum Sum = IsolatedSum<PointDipole>>
class FixedInducedDipoles {
 public:
  using sources_type = Sources;
  using law_type = Law;
  using sum_type = Sum;

  explicit FixedInducedDipoles(Sources sources, Law law = Law{}, Sum sum = Sum{})
      : sources_(std::move(sources)), law_(std::move(law)), sum_(std::move(sum)) {}

  void compute_field(const Particles& particles, const Domain& domain, const StepContext& ctx,
                     FieldOutput& out) {
    const Index n = particles.size();
    external_.resize(n);
    moments_.resize(n);
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto mu_r = particles.relative_permeability();
    const auto id = particles.id();
    double energy_J = 0.0;
    for (Index i = 0; i < n; ++i) {
      const FieldAndGradient fg = field_and_gradient(sources_, x[i]);
      external_[i] = fg.H_A_m;
      moments_[i] = law_.moment(a[i], mu_r[i], fg.H_A_m);
      if (!moments_[i].allFinite()) {
        ctx.flag("non-finite applied field or induced moment at a particle, |m| [A m^2]", id[i], -1,
                 moments_[i].norm(), Severity::error);
      }
      out.force_N[i] += constants::mu0 * (fg.grad_H_A_m2 * moments_[i]);
      out.magnetic_moment_A_m2[i] = moments_[i];
      energy_J += law_.magnetization_energy_J(a[i], mu_r[i], moments_[i]) -
                  constants::mu0 * moments_[i].dot(fg.H_A_m);
    }
    sum_.prepare(particles, domain, ctx);
    energy_J += sum_.add_forces(particles, domain, moments_, out.force_N, ctx);
    out.stored_energy_J = energy_J;
  }

  /// From the last evaluation, per particle: the applied field [A/m] and the moments [A m^2].
  [[nodiscard]] std::span<const Vec3> external_field_A_m() const noexcept { return external_; }
  [[nodiscard]] std::span<const Vec3> moments_A_m2() const noexcept { return moments_; }
  /// Those move with their particles (Simulation::reorder).
  void reorder(std::span<const Index> order) {
    mrfluid::detail::permute_slots(external_, order);
    mrfluid::detail::permute_slots(moments_, order);
  }
  [[nodiscard]] const Sources& sources() const noexcept { return sources_; }
  [[nodiscard]] Sources& sources() noexcept { return sources_; }
  [[nodiscard]] const Law& law() const noexcept { return law_; }
  [[nodiscard]] const Sum& sum() const noexcept { return sum_; }

 private:
  Sources sources_;
  Law law_;
  Sum sum_;
  std::vector<Vec3> external_, moments_;
};

}  // namespace mrfluid::magnetic
