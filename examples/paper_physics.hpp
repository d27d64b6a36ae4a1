#pragma once
// The physics of the scenes of Tsujimoto et al. 2025, §3 (Table 1), shared by
// paper_chain_formation.cpp (§3.2, still fluid), paper_shear_flow.cpp (§3.3, the upper wall and a
// Couette flow moving in +x) and the tests of the early window. The paper's parameters live
// here, in the examples, not in the library.
//
// DEM contact between spheres and with the two z walls (Eqs. 1-5), Schiller-Naumann drag with
// added mass (Eqs. 6-8; the history term left out, as in the paper) and Stokes rotational drag,
// mutual induced dipoles in the field of the two cuboid magnets (Eqs. 9-11) with the overlap-
// regularised interaction and the scene's long-range treatment (PaperDipoleSum), solved every
// Config::magnetic_interval steps; in between, the moments and forces of near pairs follow the
// motion every step (magnetic::NearFieldUpdate) on the rest of the field, which with the far
// forces is extrapolated from the last two solves (docs/performance.md), and the runaway-overlap
// detector names the pair and the stiffness that would hold it when Table 1's soft spring gives
// way.
#include <mrfluid/analysis/clusters.hpp>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/rotational_drag.hpp>
#include <mrfluid/fluid/schiller_naumann.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/near_field_update.hpp>
#include <mrfluid/magnetic/runaway_overlap.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace paper {

using namespace mrfluid;

enum class Scene { chain_formation, shear_flow };

/// The long-range treatment: the cell is periodic in x and y (§3.1), so the dipoles of every
/// lateral image count, including the slab's own demagnetization, which roughly halves the
/// magnetic forces against an isolated cell (docs/magnetics.md); summed by a 2D Ewald sum with a
/// tabulated smooth part, with the overlap-regularised kernel for the pair's own image. The
/// table has 32 cells per period (the library's default is 64): 7e-5 RMS force error against
/// the direct sum (docs/long_range_report.md), 45x below what the multiple time stepping leaves
/// (3.3e-3, the same with 16, 32 or 64 cells), and the 8x smaller table makes a step ~18%
/// cheaper (docs/performance.md, "Defaults and why").
using PaperDipoleSum = magnetic::SlabEwaldSum<magnetic::VolumeAveragedDipole>;
inline constexpr Index paper_table_cells = 32;
inline PaperDipoleSum paper_dipole_sum(const Domain& /*cell*/) {
  magnetic::SlabEwaldParameters p;
  p.table_cells_per_period = paper_table_cells;
  return PaperDipoleSum{p};
}
inline constexpr const char* paper_dipole_sum_name =
    "slab Ewald (periodic x, y), volume-averaged dipoles, tabulated (32 cells per period)";

/// Table 1 and §3.1; every value can be changed from the command line or a scene file.
struct Config {
  double polarization_T = 0.3;         ///< J of both magnets (the paper's "magnetization")
  double duration_s = 10e-3;
  std::string output;                  ///< default ./out/<scene>
  std::uint64_t seed = 1;
  double snapshot_interval_s = 1e-4;
  int threads = 1;
  /// Multiple time stepping of the magnetics (docs/performance.md, "Speed against error"): a
  /// mutual-dipole solve every `magnetic_interval` steps; in between, the moments and forces of
  /// pairs with surface gaps below `near_field_reach_m` are updated every step with
  /// `near_field_sweeps` Jacobi sweeps (continued from step to step), the rest extrapolated from
  /// the last two solves, and every `near_field_far_interval` steps the far field of the moments'
  /// change since the solve enters the update, with its far forces and the far pairs' motion.
  /// K = 80 with a 20 um reach, 2 sweeps and the far field, forces and motion every 16 steps has
  /// 0.30% RMS magnetic force error in the formation window (without the motion: 0.36%; the far
  /// field without its forces: 0.46%; without the far field, the default until 2026-12-20:
  /// 0.68%; K = 20, 10 um, 4 sweeps, held: 0.54%; K = 20 with 20 um and 2 sweeps and the far
  /// field every 4 steps: 0.16% at about twice the cost per step; docs/performance.md).
  /// magnetic_extrapolation = false with near_field_reach_m = near_field_sweeps = 0 holds the
  /// forces between solves.
  std::uint64_t magnetic_interval = 80;  ///< steps between mutual-dipole solves
  double near_field_reach_m = 20e-6;     ///< surface gap of the pairs updated between solves [m]
  int near_field_sweeps = 2;             ///< Jacobi sweeps of their moments per step, [0, 16]
  /// Every this many steps the far field of the moments' change since the solve enters the
  /// update (NearFieldUpdateParameters::far_field_interval_steps; 0: off), in [0, 1e6] and
  /// below magnetic_interval to be of use; -1 (the default): automatic, far_field_interval(c).
  int near_field_far_interval = -1;
  /// With the far field on (far_field_interval(c) > 0) and K >= 40: at each of its steps the far
  /// pairs' field on the moments also follows the particles' motion since the solve, to first
  /// order (NearFieldUpdateParameters::far_motion), instead of being extrapolated; far_motion(c).
  bool near_field_far_motion = true;
  /// With the far field on: at each of its steps the far pairs' and images' forces follow the
  /// moments' change too (NearFieldUpdateParameters::far_forces), instead of the line through
  /// the solves alone; far_forces(c). Without them K = 80 has 0.46% (docs/performance.md).
  bool near_field_far_forces = true;
  /// Between solves the slow forces and the rest of the field are extrapolated along the line
  /// through the last two solves (integrate/slow_field_hold.hpp), instead of held.
  bool magnetic_extrapolation = true;
  double contact_stiffness_N_m = 3.0;  ///< k_n = k_s (Table 1: 3.0)
  double time_step_s = 1e-7;           ///< Table 1
  double max_overlap_warning = 0.1;    ///< runaway detector threshold, overlap / diameter
  bool stop_on_runaway = false;        ///< the detector stops the run instead of warning
  double wall_speed_m_s = 0.1;         ///< shear scene: upper wall speed along +x (§3.3)
  // Fixed by the paper (§3.1, Table 1):
  static constexpr int particles = 362;
  static constexpr double radius_m = 5e-6;
  static constexpr double particle_density_kg_m3 = 7870.0;
  static constexpr double relative_permeability = 3000.0;
  static constexpr double fluid_density_kg_m3 = 828.5;
  static constexpr double viscosity_Pa_s = 0.01;
  static constexpr double damping_N_s_m = 1e-6;
  static constexpr double friction = 0.5;
  static constexpr double cell_m = 1e-4;
};

/// The far-field interval L that `c` asks for: near_field_far_interval, or where it is -1, K / 5
/// from K = 10 on (16 at the default K = 80; 4 at K = 20, 8 at K = 40: the points measured in
/// docs/performance.md) and 0 (off) below, where a product every step or two costs more than
/// it saves.
inline int far_field_interval(const Config& c) {
  if (c.near_field_far_interval >= 0) return c.near_field_far_interval;
  return c.magnetic_interval >= 10 ? static_cast<int>(std::min<std::uint64_t>(c.magnetic_interval / 5, 1000000)) : 0;
}

/// Whether the update follows the far forces of the moments' change: near_field_far_forces
/// where the far field is on.
inline bool far_forces(const Config& c) { return c.near_field_far_forces && far_field_interval(c) > 0; }

/// Whether the update follows the far pairs' motion: near_field_far_motion where the far field
/// is on and K >= 40. Below, an interval (under 4 us) is shorter than the particles' relaxation
/// time (~4.4 us), their motion lies on the line through the solves, and the extrapolation is
/// the better of the two (K = 20: 1.58e-3 against 1.70e-3; docs/performance.md).
inline bool far_motion(const Config& c) {
  return c.near_field_far_motion && far_field_interval(c) > 0 && c.magnetic_interval >= 40;
}

inline Particles paper_particles(const Domain& box, std::uint64_t seed) {
  const std::vector<double> radii(Config::particles, Config::radius_m);
  const auto centres = random_packing(box, radii, {.seed = seed, .surface_clearance_m = 0.05 * Config::radius_m});
  Particles p;
  for (const Vec3& x : centres) {
    p.add({.position_m = x, .radius_m = Config::radius_m, .density_kg_m3 = Config::particle_density_kg_m3,
           .relative_permeability = Config::relative_permeability});
  }
  return p;
}

inline Vec3 upper_wall_velocity_of(Scene scene, const Config& c) {
  return scene == Scene::shear_flow ? Vec3(c.wall_speed_m_s, 0, 0) : Vec3::Zero();
}

using Magnetics = magnetic::MutualDipoles<magnetic::CuboidMagnets, magnetic::LinearMagnetization, PaperDipoleSum>;
/// Between solves (the kernel of PaperDipoleSum's own image).
using NearField = magnetic::NearFieldUpdate<magnetic::CuboidMagnets, magnetic::VolumeAveragedDipole>;
/// The force set; the indices (get<5>: the magnetics, get<6>: the detector, get<7>: the update)
/// are used by paper_scene.hpp and the benchmarks.
template <class Flow>
using Physics = Forces<contact::LinearSpringDashpot, contact::PlaneWalls, fluid::SchillerNaumannDrag<Flow>,
                       fluid::AddedMass<Flow>, fluid::RotationalDrag<Flow>, Slow<Magnetics>,
                       magnetic::RunawayOverlapDetector<>, NearField>;
template <class Flow>
using PaperSimulation = Simulation<VelocityVerlet, neighbour::VerletList<>, Physics<Flow>>;

/// The paper's cell: periodic in x and y, walls at z = 0 and z = cell_m [m].
inline Domain paper_domain() { return Domain{Vec3::Zero(), Vec3::Constant(Config::cell_m), {true, true, false}}; }

/// Table 1's contact law (spheres and walls alike) at `c`'s stiffness.
inline contact::SpringDashpotParameters contact_law(const Config& c) {
  return {.normal_stiffness_N_m = c.contact_stiffness_N_m, .normal_damping_N_s_m = Config::damping_N_s_m,
          .tangential_stiffness_N_m = c.contact_stiffness_N_m, .tangential_damping_N_s_m = Config::damping_N_s_m,
          .friction_coefficient = Config::friction};
}

/// Table 1's carrier fluid.
inline fluid::FluidProperties carrier_fluid() {
  return {.density_kg_m3 = Config::fluid_density_kg_m3, .viscosity_Pa_s = Config::viscosity_Pa_s};
}

/// The runaway-overlap detector as the scenes set it (every 10 steps, `c`'s threshold).
inline magnetic::RunawayOverlapDetector<> runaway_detector(const Config& c) {
  return magnetic::RunawayOverlapDetector<>{{.overlap_fraction_threshold = c.max_overlap_warning,
                                             .stop_on_runaway = c.stop_on_runaway,
                                             .check_every_steps = 10,
                                             .contact_damping_N_s_m = Config::damping_N_s_m,
                                             .contact_stiffness_N_m = c.contact_stiffness_N_m}};
}

/// The Simulation's options for `particles`: `c`'s dt, K and extrapolation, the neighbour list
/// wide enough for every pair policy (analysis::required_neighbour_gap_m).
inline SimulationOptions simulation_options(const Config& c, const Particles& particles) {
  return SimulationOptions{.time_step_s = c.time_step_s,
                           .extra_neighbour_gap_m = analysis::required_neighbour_gap_m(particles),
                           .slow_interval_steps = c.magnetic_interval,
                           .extrapolate_slow_forces = c.magnetic_extrapolation};
}

/// The scene's simulation: particles placed from the seed, every policy set from `c`.
template <class Flow>
PaperSimulation<Flow> make_simulation(Scene scene, const Config& c, const Flow& flow, WarningSink warnings = {}) {
  const Domain box = paper_domain();
  const contact::SpringDashpotParameters law = contact_law(c);
  const fluid::FluidProperties oil = carrier_fluid();
  const Vec3 upper_wall_velocity = upper_wall_velocity_of(scene, c);

  Physics<Flow> physics{contact::LinearSpringDashpot{law},
                        contact::PlaneWalls{law, box, Vec3::Zero(), upper_wall_velocity},
                        fluid::SchillerNaumannDrag<Flow>{oil, flow},
                        fluid::AddedMass<Flow>{oil, flow},
                        fluid::RotationalDrag<Flow>{oil, flow},
                        Slow<Magnetics>{Magnetics{magnetic::paper_magnets(c.polarization_T),
                                                  magnetic::LinearMagnetization{},
                                                  magnetic::MutualSolverParameters{}, paper_dipole_sum(box)}},
                        runaway_detector(c),
                        NearField{{.reach_gap_m = c.near_field_reach_m,
                                   .moment_sweeps = c.near_field_sweeps,
                                   .far_field_interval_steps = far_field_interval(c),
                                   .far_forces = far_forces(c),
                                   .far_motion = far_motion(c)},
                                  magnetic::paper_magnets(c.polarization_T)}};

  Particles particles = paper_particles(box, c.seed);
  SimulationOptions options = simulation_options(c, particles);
  options.warnings = std::move(warnings);
  return PaperSimulation<Flow>{std::move(particles), box, std::move(physics), options,
                               neighbour::VerletList<>{0.1 * Config::radius_m}};
}

}  // namespace paper
