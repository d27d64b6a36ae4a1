#pragma once
// The contact-only scene of the pay-only-for-what-you-use check (issue 7, target 4): polydisperse
// iron spheres (radii 4-6 um, 7870 kg/m^3) in a fully periodic box at packing fraction 0.36,
// placed by random sequential addition at radii 10% smaller and then given their radii (about
// half a contact per sphere, as benchmarks/bench_contact.cpp), random velocities and spins;
// Table 1's linear spring-dashpot with history; velocity Verlet at dt = 5e-8 s; a Verlet list
// with a 1 um skin. Includes core/ and contact/ only (no fluid/, no magnetic/).
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/core/constants.hpp>
#include <mrfluid/core/domain.hpp>
#include <mrfluid/core/interaction.hpp>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/core/random.hpp>
#include <mrfluid/core/random_packing.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace pay_only {

inline constexpr double kTimeStep_s = 5e-8;
inline constexpr double kSkin_m = 1e-6;

struct Scene {
  mrfluid::Domain domain;
  mrfluid::Particles particles;
};

inline mrfluid::contact::SpringDashpotParameters table1_law() {
  return {.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = 1e-6, .tangential_stiffness_N_m = 3.0,
          .tangential_damping_N_s_m = 1e-6, .friction_coefficient = 0.5};
}

inline Scene contact_scene(std::size_t n) {
  using namespace mrfluid;
  Random rng(11);
  std::vector<double> radii(n), shrunk(n);
  double volume = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    radii[k] = rng.uniform(4e-6, 6e-6);
    shrunk[k] = radii[k] / 1.1;
    volume += 4.0 / 3.0 * constants::pi * std::pow(radii[k], 3);
  }
  const double length = std::cbrt(volume / 0.36);
  Domain box{Vec3::Zero(), Vec3::Constant(length), {true, true, true}};
  const std::vector<Vec3> centres = random_packing(box, shrunk, RandomPackingOptions{.seed = 3});
  Particles p;
  for (std::size_t k = 0; k < n; ++k) {
    p.add({.position_m = centres[k],
           .velocity_m_s = Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)),
           .angular_velocity_rad_s = Vec3(rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4)),
           .radius_m = radii[k],
           .density_kg_m3 = 7870});
  }
  return {box, std::move(p)};
}

/// The kinematics of candidate pair (i, j), built as the Simulation's pair loop builds them.
inline mrfluid::PairKinematics pair_kinematics(const mrfluid::Particles& p, const mrfluid::Domain& box, mrfluid::Index i,
                                               mrfluid::Index j) {
  const auto x = p.position();
  const auto r = p.radius();
  const auto m = p.mass();
  mrfluid::PairKinematics k;
  k.i = i;
  k.j = j;
  k.id_i = p.id()[i];
  k.id_j = p.id()[j];
  k.separation_m = box.minimum_image(x[j] - x[i]);
  k.distance_m = k.separation_m.norm();
  k.normal = k.separation_m / k.distance_m;
  k.radius_i_m = r[i];
  k.radius_j_m = r[j];
  k.overlap_m = r[i] + r[j] - k.distance_m;
  k.velocity_i_m_s = p.velocity()[i];
  k.velocity_j_m_s = p.velocity()[j];
  k.angular_velocity_i_rad_s = p.angular_velocity()[i];
  k.angular_velocity_j_rad_s = p.angular_velocity()[j];
  k.effective_radius_m = r[i] * r[j] / (r[i] + r[j]);
  k.effective_mass_kg = m[i] * m[j] / (m[i] + m[j]);
  k.particles = &p;
  return k;
}

/// CPU time per step [us] of the scene through mrfluid::Simulation, built in a translation unit
/// that includes every physics folder (full_build.cpp) or only core/, contact/, integrate/ and
/// neighbour/ (lean_build.cpp). Each TU wraps the law in its own type, so each times its own
/// instantiation. Also returns the kinetic energy at the end [J] (the runs must agree).
struct Timing {
  double us_per_step = 0.0;
  double kinetic_J = 0.0;
};
Timing time_full_build(std::size_t n, std::uint64_t steps);
Timing time_lean_build(std::size_t n, std::uint64_t steps);

}  // namespace pay_only
