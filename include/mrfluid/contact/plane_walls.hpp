#pragma once
/// \file plane_walls.hpp
/// Sphere-wall DEM contact against two planar walls normal to z (the paper's cell: walls at the
/// z bounds, periodic in x and y), with the same linear spring-dashpot law as sphere-sphere
/// contact (spring_dashpot_law.hpp, Tsujimoto et al. 2025 Eqs. 1-5), the wall taking the part of
/// an infinitely heavy, non-rotating body j. Each wall moves in its own plane at a prescribed
/// velocity [m/s] (the shear case: the upper wall at +0.1 m/s along x).
///
/// For particle i of radius R at height z: overlap delta = R - (z - z_lower) with n = -z (lower
/// wall), delta = R - (z_upper - z) with n = +z (upper wall); the contact point moves at
/// v_i + omega_i x (l n) - v_wall. Boundary work (what the moving wall gives the particles) is
/// the work of the wall's force at the wall's velocity, F . v_wall dt, in the same quadrature as
/// the integrator (core/energy.hpp). The per-particle state keeps the tangential history for
/// each wall and the force each wall exerted on the particle at the last evaluation;
/// force_on_walls_N() sums the particles' reaction on each wall (for the wall shear stress).

#include "mrfluid/contact/linear_spring_dashpot.hpp"
#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <string>

namespace mrfluid::contact {

/// Per particle: the contact with each wall (index PlaneWalls::lower, PlaneWalls::upper).
struct WallContacts {
  std::array<Vec3, 2> force_N{Vec3::Zero(),
                              Vec3::Zero()};  ///< force of each wall on the particle [N]
  /// Whether wall w's contact must be evaluated again even without overlap: it touched at the
  /// last evaluation (a release to book) or left a force to clear. It repeats what history and
  /// force_N say, beside force_N, so that the test for a particle away from both walls reads
  /// one cache line and writes none.
  std::array<bool, 2> engaged{false, false};
  /// The padding before `history`, explicit and zero (the state is written bitwise to checkpoints).
  std::array<unsigned char, 6> unused{};
  std::array<ContactHistory, 2> history{};
};
static_assert(sizeof(WallContacts) == 2 * sizeof(Vec3) + 2 * sizeof(bool) + 6 + 2 * sizeof(ContactHistory),
              "WallContacts must have no implicit padding (it is written bitwise)");

class PlaneWalls {
 public:
  using Parameters = SpringDashpotParameters;
  using particle_state_type = WallContacts;
  static constexpr std::size_t lower = 0;
  static constexpr std::size_t upper = 1;

  /// One wall: the plane z = z_m [m], moving in its plane at velocity_m_s [m/s] (z component 0).
  struct Wall {
    double z_m = std::numeric_limits<double>::quiet_NaN();
    Vec3 velocity_m_s = Vec3::Zero();
  };

  /// Walls at given heights; the particles live between them.
  PlaneWalls(const Parameters& law, const Wall& lower_wall, const Wall& upper_wall)
      : law_(law), walls_{lower_wall, upper_wall} {
    law_.validate("PlaneWalls::Parameters");
    require_finite("PlaneWalls lower wall z_m", walls_[lower].z_m);
    require_finite("PlaneWalls upper wall z_m", walls_[upper].z_m);
    if (!(walls_[upper].z_m > walls_[lower].z_m)) {
      throw InvalidArgument("PlaneWalls upper wall z_m",
                            mrfluid::detail::format_value(walls_[upper].z_m),
                            "a height above the lower wall's, " +
                                mrfluid::detail::format_value(walls_[lower].z_m) + " m");
    }
    check_velocity(lower, walls_[lower].velocity_m_s);
    check_velocity(upper, walls_[upper].velocity_m_s);
  }

  /// Walls at the z bounds of a domain that is bounded (not periodic) in z.
  PlaneWalls(const Parameters& law, const Domain& domain,
             const Vec3& lower_velocity_m_s = Vec3::Zero(),
             const Vec3& upper_velocity_m_s = Vec3::Zero())
      : PlaneWalls(law, Wall{checked_bounds(domain).lo()[axis::z], lower_velocity_m_s},
                   Wall{domain.hi()[axis::z], upper_velocity_m_s}) {}

  [[nodiscard]] const Parameters& parameters() const noexcept { return law_; }
  [[nodiscard]] const Wall& wall(std::size_t w) const noexcept { return walls_[w]; }
  /// Changes a wall's velocity [m/s] (in its plane), e.g. to start the shear.
  void set_wall_velocity(std::size_t w, const Vec3& velocity_m_s) {
    if (w > upper) {
      throw InvalidArgument("PlaneWalls::set_wall_velocity wall", std::to_string(w),
                            "PlaneWalls::lower (0) or PlaneWalls::upper (1)");
    }
    check_velocity(w, velocity_m_s);
    walls_[w].velocity_m_s = velocity_m_s;
  }

  /// Contact of particle i with both walls. Always inlined into the body pass: a test per wall
  /// for almost every particle, and g++'s heuristics dropped it whenever the pass grew.
  [[nodiscard, gnu::always_inline]] BodyResult body_force(const Particles& particles, Index i,
                                                          particle_state_type& state,
                                                          const StepContext& ctx) const noexcept {
    BodyResult result;
    const double z = particles.position()[i][axis::z];
    const double radius = particles.radius()[i];
    const std::array<double, 2> overlap{radius - (z - walls_[lower].z_m), radius - (walls_[upper].z_m - z)};
    // Most particles are away from both walls: this test is all they cost. The contact itself
    // is out of line and returns its result by value, so that this function inlines into the
    // body pass and `result` stays in registers (passing it by reference put it in memory,
    // and the pass's vector loads of it stalled on the scalar stores).
    if (!(overlap[lower] > 0.0) && !(overlap[upper] > 0.0) && !state.engaged[lower] && !state.engaged[upper]) {
      return result;
    }
    for (std::size_t w = 0; w < 2; ++w) {
      state.force_N[w].setZero();
      if (!(overlap[w] > 0.0) && !state.engaged[w]) continue;
      const BodyResult c = contact(particles, i, w, overlap[w], state, ctx);
      result.force_N += c.force_N;
      result.torque_Nm += c.torque_Nm;
      result.stored_energy_J += c.stored_energy_J;
      result.dissipated_energy_J += c.dissipated_energy_J;
      result.boundary_work_J += c.boundary_work_J;
    }
    return result;
  }

  /// Stability limit [s] for the lightest particle against a wall: normal mode sqrt(k_n / m),
  /// tangential-rotational sqrt(k_s / m_t) with 1/m_t = 1/m + R^2/I (the wall side drops out).
  [[nodiscard]] double max_time_step(const Particles& particles) const noexcept {
    double lightest = std::numeric_limits<double>::infinity();
    double mobility = 0.0;
    for (Index i = 0; i < particles.size(); ++i) {
      lightest = std::min(lightest, particles.mass()[i]);
      mobility = std::max(mobility, 1.0 / particles.mass()[i] + particles.radius()[i] *
                                                                    particles.radius()[i] /
                                                                    particles.inertia()[i]);
    }
    if (particles.empty()) return std::numeric_limits<double>::infinity();
    return std::min(
        spring_dashpot_time_step_s(law_.normal_stiffness_N_m, law_.normal_damping_N_s_m, lightest,
                                   law_.timing),
        spring_dashpot_time_step_s(law_.tangential_stiffness_N_m, law_.tangential_damping_N_s_m,
                                   1.0 / mobility, law_.timing));
  }

  /// The force the particles exert on each wall [N] at the last evaluation (minus the sum of the
  /// walls' forces on them): index lower, upper. The x component over the wall area is the wall
  /// shear stress.
  [[nodiscard]] static std::array<Vec3, 2> force_on_walls_N(
      std::span<const WallContacts> states) noexcept {
    std::array<Vec3, 2> total{Vec3::Zero(), Vec3::Zero()};
    for (const WallContacts& s : states) {
      total[lower] -= s.force_N[lower];
      total[upper] -= s.force_N[upper];
    }
    return total;
  }

 private:
  /// The contact of particle i with wall w at `overlap` [m].
  [[gnu::noinline]] BodyResult contact(const Particles& particles, Index i, std::size_t w, double overlap,
                                       particle_state_type& state, const StepContext& ctx) const noexcept {
    const double radius = particles.radius()[i];
    const ContactInput input{w == lower ? Vec3(-Vec3::UnitZ()) : Vec3(Vec3::UnitZ()),
                             overlap,
                             particles.velocity()[i] - walls_[w].velocity_m_s,
                             particles.angular_velocity()[i],
                             Vec3::Zero(),
                             radius,
                             0.0};
    const ContactOutcome o = evaluate_contact(law_, input, state.history[w], ctx.dt_s);
    if (overlap >= radius) {
      ctx.flag(
          "particle centre reached a wall (time step too large, stiffness too low or "
          "forces too strong); wall overlap [m]",
          particles.id()[i], -1, overlap, Severity::error);
    }
    state.force_N[w] = o.force_i_N;
    state.engaged[w] = state.history[w].touching || o.force_i_N != Vec3::Zero();
    return BodyResult{o.force_i_N, o.torque_i_Nm, o.stored_energy_J, o.dissipated_energy_J,
                      ctx.dt_s * o.work_force_N.dot(walls_[w].velocity_m_s)};
  }

  static const Domain& checked_bounds(const Domain& domain) {
    if (domain.periodic(axis::z)) {
      throw InvalidArgument("PlaneWalls domain periodic z", "true",
                            "a domain bounded in z (walls sit at its z bounds)");
    }
    return domain;
  }
  static void check_velocity(std::size_t w, const Vec3& velocity_m_s) {
    const std::string name =
        std::string("PlaneWalls ") + (w == lower ? "lower" : "upper") + " wall velocity_m_s";
    require_finite_vector(name, velocity_m_s);
    if (velocity_m_s[axis::z] != 0.0) {
      throw InvalidArgument(name + "[z]", mrfluid::detail::format_value(velocity_m_s[axis::z]),
                            "0: a wall moves in its own plane (x, y)");
    }
  }

  Parameters law_;
  std::array<Wall, 2> walls_;
};

static_assert(BodyForce<PlaneWalls> && LimitsTimeStep<PlaneWalls>);

}  // namespace mrfluid::contact

namespace mrfluid {
template <>
struct bitwise_serializable<contact::WallContacts> : std::true_type {};
}  // namespace mrfluid
