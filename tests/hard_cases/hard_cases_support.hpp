// Shared helpers of the hard-case tests (issue 8, "Hard cases"): the strong-field scene, a
// reduced copy of the paper's (examples/paper_physics.hpp) with a selectable magnetization law,
// and small utilities. The paper's scene is 362 spheres in a 0.1 mm cube (periodic in x, y,
// walls in z) between the two 0.2 x 0.2 x 0.1 mm magnets. The reduced scene keeps the height, the
// magnets, the particles, the fluid and the volume fraction and narrows the periodic cell to a
// 0.05 mm square column centred over the magnets, x, y in [0.025, 0.075] mm: 90 spheres (362/4 =
// 90.5, volume fraction 0.1885 against 0.1895), so chains span the same 10 diameters from wall to
// wall and carry the same loads, in the same field (the paper's magnets, unchanged), at a
// quarter of the particles.
#pragma once
#include "../../examples/paper_physics.hpp"

#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/rotational_drag.hpp>
#include <mrfluid/fluid/schiller_naumann.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/runaway_overlap.hpp>
#include <mrfluid/magnetic/saturating_magnetization.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace hard_cases {

using namespace mrfluid;

// Table 1 of Tsujimoto et al. 2025, from the paper scenes' own configuration.
inline constexpr double kRadius_m = paper::Config::radius_m;
inline constexpr double kIronDensity_kg_m3 = paper::Config::particle_density_kg_m3;
inline constexpr double kIronPermeability = paper::Config::relative_permeability;
inline constexpr double kOilDensity_kg_m3 = paper::Config::fluid_density_kg_m3;
inline constexpr double kOilViscosity_Pa_s = paper::Config::viscosity_Pa_s;
inline constexpr double kTableStiffness_N_m = 3.0;  // paper::Config's default contact_stiffness_N_m
inline constexpr double kTableDamping_N_s_m = paper::Config::damping_N_s_m;
inline constexpr double kTableFriction = paper::Config::friction;
inline constexpr double kTableTimeStep_s = 1e-7;  // paper::Config's default time_step_s

/// Table 1's contact law with the stiffness k_n = k_s = k [N/m].
inline contact::SpringDashpotParameters table1_contact(double stiffness_N_m = kTableStiffness_N_m) {
  return {.normal_stiffness_N_m = stiffness_N_m,
          .normal_damping_N_s_m = kTableDamping_N_s_m,
          .tangential_stiffness_N_m = stiffness_N_m,
          .tangential_damping_N_s_m = kTableDamping_N_s_m,
          .friction_coefficient = kTableFriction};
}
inline const fluid::FluidProperties kOil{.density_kg_m3 = kOilDensity_kg_m3,
                                         .viscosity_Pa_s = kOilViscosity_Pa_s};

/// The reduced strong-field scene (file comment).
struct StrongFieldConfig {
  double polarization_T = 0.5;
  double stiffness_N_m = kTableStiffness_N_m;
  double time_step_s = kTableTimeStep_s;
  double overlap_threshold = 0.1;  ///< detector threshold, overlap / (R_i + R_j)
  bool stop_on_runaway = false;
  std::uint64_t seed = 1;
  std::uint64_t magnetic_interval = 10;  ///< as the paper scenes: solve every 10 steps
  std::uint64_t check_every_steps = 10;  ///< detector, as the paper scenes
  /// Width of the periodic column [m], centred over the magnets (x, y = 0.05 mm); the paper's
  /// cell is 0.1 mm wide. The number of spheres keeps the paper's 362 per 0.1 mm square.
  double column_width_m = 5e-5;
  static constexpr double centre_m = 5e-5, height_m = 1e-4;
  [[nodiscard]] int particles() const {
    return static_cast<int>(std::lround(362.0 * column_width_m * column_width_m / 1e-8));
  }
};

template <class Law>
using StrongFieldMagnetics =
    magnetic::MutualDipoles<magnetic::CuboidMagnets, Law,
                            magnetic::SlabEwaldSum<magnetic::VolumeAveragedDipole>>;
using Detector = magnetic::RunawayOverlapDetector<>;
template <class Law>
using StrongFieldPhysics =
    Forces<contact::LinearSpringDashpot, contact::PlaneWalls, fluid::SchillerNaumannDrag<>,
           fluid::AddedMass<>, fluid::RotationalDrag<>, Slow<StrongFieldMagnetics<Law>>, Detector>;
template <class Law>
using StrongFieldSimulation =
    Simulation<VelocityVerlet, neighbour::VerletList<>, StrongFieldPhysics<Law>>;
inline constexpr std::size_t kMagneticsIndex = 5, kDetectorIndex = 6;

inline Domain strong_field_column(const StrongFieldConfig& c) {
  const double lo = StrongFieldConfig::centre_m - 0.5 * c.column_width_m;
  const double hi = StrongFieldConfig::centre_m + 0.5 * c.column_width_m;
  return Domain{Vec3(lo, lo, 0.0), Vec3(hi, hi, StrongFieldConfig::height_m), {true, true, false}};
}

template <class Law = magnetic::LinearMagnetization>
StrongFieldSimulation<Law> make_strong_field_scene(const StrongFieldConfig& c, Law law = Law{},
                                                   WarningSink warnings = {}) {
  const Domain box = strong_field_column(c);
  const auto spring = table1_contact(c.stiffness_N_m);
  const std::vector<double> radii(static_cast<std::size_t>(c.particles()), kRadius_m);
  Particles particles;
  for (const Vec3& x :
       random_packing(box, radii, {.seed = c.seed, .surface_clearance_m = 0.05 * kRadius_m})) {
    particles.add({.position_m = x,
                   .radius_m = kRadius_m,
                   .density_kg_m3 = kIronDensity_kg_m3,
                   .relative_permeability = kIronPermeability});
  }
  StrongFieldPhysics<Law> physics{contact::LinearSpringDashpot{spring},
                                  contact::PlaneWalls{spring, box},
                                  fluid::SchillerNaumannDrag<>{kOil},
                                  fluid::AddedMass<>{kOil},
                                  fluid::RotationalDrag<>{kOil},
                                  Slow<StrongFieldMagnetics<Law>>{StrongFieldMagnetics<Law>{
                                      magnetic::paper_magnets(c.polarization_T), std::move(law),
                                      magnetic::MutualSolverParameters{}}},
                                  Detector{{.overlap_fraction_threshold = c.overlap_threshold,
                                            .stop_on_runaway = c.stop_on_runaway,
                                            .check_every_steps = c.check_every_steps,
                                            .contact_damping_N_s_m = kTableDamping_N_s_m,
                                            .contact_stiffness_N_m = c.stiffness_N_m}}};
  SimulationOptions options{.time_step_s = c.time_step_s,
                            .slow_interval_steps = c.magnetic_interval};
  options.warnings = std::move(warnings);
  return StrongFieldSimulation<Law>{std::move(particles), box, std::move(physics), options,
                                    neighbour::VerletList<>{0.1 * kRadius_m}};
}

/// Largest overlap of any pair, as a fraction of R_i + R_j (minimum image), and of any sphere
/// with the walls z = lo, hi of the domain, as a fraction of its diameter; O(N^2), the test's own.
struct Overlaps {
  double pair = 0.0;
  double wall = 0.0;
};
inline Overlaps largest_overlaps(const Particles& p, const Domain& box) {
  Overlaps o;
  const auto x = p.position();
  const auto a = p.radius();
  for (Index i = 0; i < p.size(); ++i) {
    for (Index j = i + 1; j < p.size(); ++j) {
      const double r = box.minimum_image(x[j] - x[i]).norm();
      o.pair = std::max(o.pair, 1.0 - r / (a[i] + a[j]));
    }
    const double gap = std::min(x[i].z() - box.lo().z(), box.hi().z() - x[i].z());
    o.wall = std::max(o.wall, (a[i] - gap) / (2.0 * a[i]));
  }
  return o;
}

/// True when every position, velocity, spin, force and moment is finite.
inline bool all_finite(const Particles& p) {
  for (Index i = 0; i < p.size(); ++i) {
    if (!p.position()[i].allFinite() || !p.velocity()[i].allFinite() ||
        !p.angular_velocity()[i].allFinite() || !p.force()[i].allFinite() ||
        !p.magnetic_moment()[i].allFinite()) {
      return false;
    }
  }
  return true;
}

}  // namespace hard_cases
