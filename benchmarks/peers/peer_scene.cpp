// The paper scene for peer codes (LAMMPS, LIGGGHTS) and our matching runs, one core.
//
//   peer_scene data <file> [seed] [style]   writes the scene's particles (paper_physics.hpp's
//                                           placement from the seed) as a LAMMPS data file;
//                                           style = dipole (atom_style hybrid sphere dipole, the
//                                           moments m_i = alpha H_ext(x_i) of the magnets at
//                                           0.3 T, A m^2) or sphere (atom_style sphere / LIGGGHTS
//                                           granular)
//   peer_scene time <mode> [steps] [seed]   times our matching executable: prints
//                                           "<mode> <us per step>"
//
// Modes (the same particles, Table 1 parameters, dt = 1e-7 s, Verlet list with a 0.5 um skin):
//   contacts_still  linear spring-dashpot with history, friction 0.5, z walls, Stokes drag
//   contacts_shear  the same with the upper wall at 0.1 m/s along x and the drag relative to the
//                   Couette flow
//   contacts_still_untallied, contacts_shear_untallied   the same runs without the energy
//                   ledger's drag-work tally (SimulationOptions::tally_drag_work = false: the
//                   same trajectory; the peers keep no energy ledger)
//   contacts_shear_streaming, contacts_shear_streaming_untallied   contacts_shear with the
//                   Verlet list measuring displacements against the Couette flow
//                   (VerletList::set_streaming_velocity_gradient: the same trajectory, fewer
//                   rebuilds; the peers rebuild on the plain half-skin rule)
//   dipoles_cutoff  contacts_still + fixed induced point dipoles (no mutual solve), pairs within
//                   3 diameters (minimum image), every step: LAMMPS lj/cut/dipole/cut with fix nve
//   dipoles_cutoff_scanned   dipoles_cutoff without MinimumImageSum's candidate list (every
//                   pair scanned in the force pass, as before 2026-12-21; the same results)
//   dipoles_cutoff_tabulated   dipoles_cutoff with the magnets' field from a table
//                   (magnetic::TabulatedField, 5 um nodes; its error is far below the cutoff's)
//   dipoles_slab    the same dipoles summed over every lateral image (SlabEwaldSum, table L/64),
//                   every step: LAMMPS ewald/dipole or pppm/dipole with kspace_modify slab
//   paper           the full paper scene as examples/paper_physics.hpp sets it up (mutual
//                   dipoles, Schiller-Naumann + added mass + rotational drag, a solve every
//                   K = 80 steps, the far part extrapolated and magnetic::NearFieldUpdate in
//                   between: reach 20 um, 2 sweeps, the far field of the moments' change, its
//                   far forces and the far pairs' motion every 16 steps; docs/performance.md
//                   has its RMS force error)
//   paper_no_motion the same without the far pairs' motion (the default until 2026-12-20 21:30
//                   UTC; 0.36%)
//   paper_no_far    the same without the far field of the moments' change (the default until
//                   2026-12-20 13:40 UTC; 0.68%)
//   paper_k20       the default until the extrapolation: K = 20 with the update, the slow forces
//                   held between solves (0.54%, first measured as 0.33%)
//   paper_held      the default before: K = 10, forces held between solves (3.3%, first 2.1%)
//   paper_k1        the full paper scene solved every step (K = 1)
//   paper_update    K = 20 with the update (10 um, 4 sweeps, held), built as
//                   benchmarks/paper_variant.hpp does (the speed-error harness's scene; the
//                   same physics as `paper_k20`)
//   paper_update_table64, paper_update_table16   the same with a 64- or 16-cell slab table (the
//                   paper scenes use 32, the library's default is 64)
// Prints "<mode> <CPU us per step> <wall us per step>" (the wall clock counts every thread once).
#include "../cpu_time.hpp"
#include "../paper_variant.hpp"
#include "paper_physics.hpp"

#include <mrfluid/fluid/stokes_drag.hpp>
#include <mrfluid/magnetic/fixed_induced_dipoles.hpp>
#include <mrfluid/magnetic/minimum_image_sum.hpp>
#include <mrfluid/magnetic/near_field_update.hpp>
#include <mrfluid/magnetic/tabulated_field.hpp>

#include <chrono>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace {

using namespace mrfluid;
using paper::Config;

const Domain kBox{Vec3::Zero(), Vec3::Constant(Config::cell_m), {true, true, false}};
constexpr double kSkin_m = 0.1 * Config::radius_m;
constexpr double kPolarization_T = 0.3;

contact::SpringDashpotParameters table1_law() {
  return {.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = Config::damping_N_s_m,
          .tangential_stiffness_N_m = 3.0, .tangential_damping_N_s_m = Config::damping_N_s_m,
          .friction_coefficient = Config::friction};
}
const fluid::FluidProperties kOil{.density_kg_m3 = Config::fluid_density_kg_m3, .viscosity_Pa_s = Config::viscosity_Pa_s};

int write_data(const std::string& file, std::uint64_t seed, const std::string& style) {
  const Particles p = paper::paper_particles(kBox, seed);
  const auto magnets = magnetic::paper_magnets(kPolarization_T);
  const magnetic::LinearMagnetization law;
  std::ofstream out(file);
  out.precision(17);
  out << "mrfluid paper scene, seed " << seed << ", " << p.size() << " spheres (SI units)\n\n"
      << p.size() << " atoms\n1 atom types\n\n"
      << "0 " << Config::cell_m << " xlo xhi\n0 " << Config::cell_m << " ylo yhi\n0 " << Config::cell_m
      << " zlo zhi\n\nAtoms # " << (style == "dipole" ? "hybrid" : "sphere") << "\n\n";
  for (Index i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position()[i];
    const double d = 2 * p.radius()[i], rho = Config::particle_density_kg_m3;
    if (style == "dipole") {
      const Vec3 m = law.moment(p.radius()[i], p.relative_permeability()[i],
                                magnetic::field_and_gradient(magnets, x).H_A_m);
      // hybrid sphere dipole: id type x y z | diameter density | q mux muy muz
      out << i + 1 << " 1 " << x.x() << ' ' << x.y() << ' ' << x.z() << ' ' << d << ' ' << rho << " 0 " << m.x()
          << ' ' << m.y() << ' ' << m.z() << '\n';
    } else {
      out << i + 1 << " 1 " << d << ' ' << rho << ' ' << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
    }
  }
  return out ? 0 : 1;
}

double g_wall_us_per_step = 0.0;  // of the last time_per_step_us

template <class Sim>
double time_per_step_us(Sim& sim, std::uint64_t steps) {
  sim.run(steps / 10);  // warm-up: caches, neighbour lists, first contacts
  const double start = perf::cpu_seconds();
  const auto wall_start = std::chrono::steady_clock::now();
  sim.run(steps);
  g_wall_us_per_step = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - wall_start).count() /
                       static_cast<double>(steps);
  return 1e6 * (perf::cpu_seconds() - start) /
         static_cast<double>(steps);
}

/// The contact scenes; `streaming` [1/s]: the velocity gradient the Verlet list measures
/// displacements against (zero: the plain half-skin rule).
template <class Flow, class... Extra>
double contacts(std::uint64_t steps, std::uint64_t seed, bool tally_drag_work, const Flow& flow, const Vec3& upper_wall,
                const Mat3& streaming, Extra... extra) {
  using Physics = Forces<contact::LinearSpringDashpot, contact::PlaneWalls, fluid::StokesDrag<Flow>, Extra...>;
  Physics physics{contact::LinearSpringDashpot{table1_law()}, contact::PlaneWalls{table1_law(), kBox, Vec3::Zero(), upper_wall},
                  fluid::StokesDrag<Flow>{kOil, flow}, std::move(extra)...};
  neighbour::VerletList<> list{kSkin_m};
  list.set_streaming_velocity_gradient(streaming);
  Simulation<VelocityVerlet, neighbour::VerletList<>, Physics> sim{
      paper::paper_particles(kBox, seed), kBox, std::move(physics),
      {.time_step_s = Config{}.time_step_s, .tally_drag_work = tally_drag_work}, std::move(list)};
  return time_per_step_us(sim, steps);
}

template <class Sum>
magnetic::FixedInducedDipoles<magnetic::CuboidMagnets, magnetic::LinearMagnetization, Sum> fixed_dipoles(Sum sum) {
  return magnetic::FixedInducedDipoles<magnetic::CuboidMagnets, magnetic::LinearMagnetization, Sum>{
      magnetic::paper_magnets(kPolarization_T), magnetic::LinearMagnetization{}, std::move(sum)};
}

/// The same with the magnets' field tabulated every 5 um over the centres' reach (z within half
/// a radius of the walls): largest errors 1.1e-5 of |H| and 7e-4 of |grad H| over the paper's
/// particles (bench_paper_kernels BM_Paper_FieldSourcesTabulated/5000).
template <class Sum>
magnetic::FixedInducedDipoles<magnetic::TabulatedField, magnetic::LinearMagnetization, Sum> tabulated_fixed_dipoles(Sum sum) {
  const double half_radius_m = 0.5 * Config::radius_m;
  return magnetic::FixedInducedDipoles<magnetic::TabulatedField, magnetic::LinearMagnetization, Sum>{
      magnetic::TabulatedField::sample(magnetic::paper_magnets(kPolarization_T), Vec3(0, 0, half_radius_m),
                                       Vec3(Config::cell_m, Config::cell_m, Config::cell_m - half_radius_m), 5e-6),
      magnetic::LinearMagnetization{}, std::move(sum)};
}

/// The paper scene with `c`'s defaults (`far`: with the far field of the moments' change), or
/// with K = `interval` and the forces held between solves.
double paper_scene(std::uint64_t steps, std::uint64_t seed, std::uint64_t interval = 0, bool far = true,
                   bool motion = true) {
  Config c;
  c.seed = seed;
  if (!far) c.near_field_far_interval = 0;
  c.near_field_far_motion = motion;
  if (interval > 0) {
    c.magnetic_interval = interval;
    c.near_field_reach_m = 0.0;
    c.near_field_sweeps = 0;
    c.near_field_far_interval = 0;
    c.magnetic_extrapolation = false;
  }
  c.polarization_T = kPolarization_T;
  auto sim = paper::make_simulation(paper::Scene::chain_formation, c, fluid::StillFluid{});
  return time_per_step_us(sim, steps);
}

/// The paper scenes' default until the extrapolation: K = 20, the update, the forces held.
double paper_k20_held(std::uint64_t steps, std::uint64_t seed) {
  Config c;
  c.seed = seed;
  c.magnetic_interval = 20;
  c.near_field_reach_m = 10e-6;
  c.near_field_sweeps = 4;
  c.near_field_far_interval = 0;
  c.magnetic_extrapolation = false;
  c.polarization_T = kPolarization_T;
  auto sim = paper::make_simulation(paper::Scene::chain_formation, c, fluid::StillFluid{});
  return time_per_step_us(sim, steps);
}

double paper_with_update(std::uint64_t steps, std::uint64_t seed, Index table_cells = paper::paper_table_cells) {
  paper::Knobs k;
  k.seed = seed;
  k.magnetic_interval = 20;
  k.polarization_T = kPolarization_T;
  magnetic::SlabEwaldParameters slab;
  slab.table_cells_per_period = table_cells;
  auto sim = paper::make_variant(paper::PaperDipoleSum{slab}, k, nullptr,
                                 magnetic::NearFieldUpdate<magnetic::CuboidMagnets, magnetic::VolumeAveragedDipole>{
                                     {.reach_gap_m = 10e-6, .moment_sweeps = 4}, magnetic::paper_magnets(kPolarization_T)});
  return time_per_step_us(sim, steps);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "data" && argc > 2) {
    return write_data(argv[2], argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1, argc > 4 ? argv[4] : "dipole");
  }
  if (command == "time" && argc > 2) {
    const std::string mode = argv[2];
    const std::uint64_t steps = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 2000;
    const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
    const fluid::CouetteFlow couette{{.wall_speed_m_s = 0.1, .z_lower_m = 0.0, .z_upper_m = Config::cell_m}};
    double us = -1;
    const Mat3 none = Mat3::Zero();
    const Mat3 shear = couette.velocity_gradient(Vec3::Constant(0.5 * Config::cell_m), 0.0);
    if (mode == "contacts_still") us = contacts(steps, seed, true, fluid::StillFluid{}, Vec3::Zero(), none);
    if (mode == "contacts_shear") us = contacts(steps, seed, true, couette, Vec3(0.1, 0, 0), none);
    if (mode == "contacts_still_untallied") us = contacts(steps, seed, false, fluid::StillFluid{}, Vec3::Zero(), none);
    if (mode == "contacts_shear_untallied") us = contacts(steps, seed, false, couette, Vec3(0.1, 0, 0), none);
    if (mode == "contacts_shear_streaming") us = contacts(steps, seed, true, couette, Vec3(0.1, 0, 0), shear);
    if (mode == "contacts_shear_streaming_untallied") us = contacts(steps, seed, false, couette, Vec3(0.1, 0, 0), shear);
    if (mode == "dipoles_cutoff") {
      us = contacts(steps, seed, true, fluid::StillFluid{}, Vec3::Zero(), none,
                    fixed_dipoles(magnetic::MinimumImageSum<magnetic::PointDipole>{{.cutoff_m = 3 * 2 * Config::radius_m}}));
    }
    if (mode == "dipoles_cutoff_scanned") {
      us = contacts(steps, seed, true, fluid::StillFluid{}, Vec3::Zero(), none,
                    fixed_dipoles(magnetic::MinimumImageSum<magnetic::PointDipole>{
                        {.cutoff_m = 3 * 2 * Config::radius_m, .candidate_list = false}}));
    }
    if (mode == "dipoles_cutoff_tabulated") {
      us = contacts(steps, seed, true, fluid::StillFluid{}, Vec3::Zero(), none,
                    tabulated_fixed_dipoles(magnetic::MinimumImageSum<magnetic::PointDipole>{{.cutoff_m = 3 * 2 * Config::radius_m}}));
    }
    if (mode == "dipoles_slab") {
      us = contacts(steps, seed, true, fluid::StillFluid{}, Vec3::Zero(), none,
                    fixed_dipoles(magnetic::SlabEwaldSum<magnetic::PointDipole>{}));
    }
    if (mode == "paper") us = paper_scene(steps, seed);
    if (mode == "paper_no_far") us = paper_scene(steps, seed, 0, false);
    if (mode == "paper_no_motion") us = paper_scene(steps, seed, 0, true, false);
    if (mode == "paper_held") us = paper_scene(steps, seed, 10);
    if (mode == "paper_k20") us = paper_k20_held(steps, seed);
    if (mode == "paper_k1") us = paper_scene(steps, seed, 1);
    if (mode == "paper_update") us = paper_with_update(steps, seed);
    if (mode == "paper_update_table64") us = paper_with_update(steps, seed, 64);
    if (mode == "paper_update_table16") us = paper_with_update(steps, seed, 16);
    if (us < 0) {
      std::fprintf(stderr, "peer_scene: unknown mode '%s'\n", mode.c_str());
      return 2;
    }
    std::printf("%s %.3f %.3f\n", mode.c_str(), us, g_wall_us_per_step);
    return 0;
  }
  std::fprintf(stderr, "usage: peer_scene data <file> [seed] [dipole|sphere]\n       peer_scene time <mode> [steps] [seed]\n");
  return 2;
}
