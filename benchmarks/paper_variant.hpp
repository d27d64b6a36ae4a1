#pragma once
// The paper's chain-formation scene (examples/paper_physics.hpp) with its approximation knobs
// open: the periodic dipole sum (any DipoleSum type), the mutual solver's tolerance, the magnetic
// interval K and dt. The magnetic policy records the forces of its last evaluation, i.e. the
// forces the Simulation holds until the next solve, so that a harness can compare them with a
// converged solve on the same configuration. Same particles (seed), same Table 1 physics as
// paper::make_simulation; only the magnetic policy's type and parameters differ.
#include "paper_physics.hpp"

#include <mrfluid/magnetic/image_sum.hpp>
#include <mrfluid/magnetic/minimum_image_sum.hpp>

#include <cstdint>
#include <utility>
#include <vector>

namespace paper {

template <class Sum>
using MagneticsWith = magnetic::MutualDipoles<magnetic::CuboidMagnets, magnetic::LinearMagnetization, Sum>;

/// What a harness needs to rebuild the magnetic forces a run applies: the forces of the last
/// solve [N] (with this the only slow policy, the held forces) and the positions of that solve
/// [m] (the references of a near-field correction).
struct MagneticRecord {
  std::vector<Vec3> force_N;
  std::vector<Vec3> position_m;
};

/// MutualDipoles that copies each evaluation's forces and positions to `*record` (if set).
template <class Sum>
struct RecordedMagnetics : MagneticsWith<Sum> {
  using Base = MagneticsWith<Sum>;
  using Base::Base;
  MagneticRecord* record = nullptr;

  void compute_field(const Particles& particles, const Domain& domain, const StepContext& ctx, FieldOutput& out) {
    Base::compute_field(particles, domain, ctx, out);
    if (record != nullptr) {
      record->force_N.assign(out.force_N.begin(), out.force_N.end());
      record->position_m.assign(particles.position().begin(), particles.position().end());
    }
  }
};

struct Knobs {
  std::uint64_t seed = 1;
  /// K [steps]: 10, the speed-error harness's baseline with the forces held (its "default" row),
  /// not the paper scenes' default (Config, K = 80 with the update): the rows that keep the
  /// baseline's K took Config's from 4b4931a to 2026-12-20 and were labelled K = 10.
  std::uint64_t magnetic_interval = 10;
  double time_step_s = Config{}.time_step_s;
  double solver_tolerance = magnetic::MutualSolverParameters{}.relative_tolerance;
  double polarization_T = Config{}.polarization_T;
  double near_field_gap_m = 0.0;  ///< > 0: a NearFieldCorrection with this reach [m] corrects the held forces every step
  /// >= 0 (with near_field_gap_m > 0): a NearFieldUpdate with this many moment sweeps instead
  int near_moment_sweeps = -1;
  bool extrapolate = false;  ///< SimulationOptions::extrapolate_slow_forces
  bool continue_sweeps = true;  ///< NearFieldUpdateParameters::continue_sweeps
  double near_moment_gap_m = -1.0;  ///< NearFieldUpdateParameters::moment_reach_gap_m (< 0: the whole reach)
  int far_field_interval = 0;       ///< NearFieldUpdateParameters::far_field_interval_steps (0: off)
  bool far_forces = true;           ///< NearFieldUpdateParameters::far_forces
  bool far_motion = false;          ///< NearFieldUpdateParameters::far_motion
};

/// `Extra...`: more policies after the paper's (a NearFieldCorrection or NearFieldUpdate), the paper's indices kept.
template <class Sum, class... Extra>
using VariantPhysics = Forces<contact::LinearSpringDashpot, contact::PlaneWalls, fluid::SchillerNaumannDrag<fluid::StillFluid>,
                              fluid::AddedMass<fluid::StillFluid>, fluid::RotationalDrag<fluid::StillFluid>,
                              Slow<RecordedMagnetics<Sum>>, magnetic::RunawayOverlapDetector<>, Extra...>;
template <class Sum, class... Extra>
using VariantSimulation = Simulation<VelocityVerlet, neighbour::VerletList<>, VariantPhysics<Sum, Extra...>>;

/// The still-fluid paper scene with `sum`, the knobs and `extra` policies; the last solve goes to
/// *record. dt above the stability estimate warns instead of throwing (the dt sweep measures
/// what happens).
template <class Sum, class... Extra>
VariantSimulation<Sum, Extra...> make_variant(Sum sum, const Knobs& k, MagneticRecord* record, Extra... extra) {
  const Domain box = paper_domain();
  Config c;  // Table 1 and the scenes' defaults, with the knobs' dt, K and extrapolation
  c.time_step_s = k.time_step_s;
  c.magnetic_interval = k.magnetic_interval;
  c.magnetic_extrapolation = k.extrapolate;
  const contact::SpringDashpotParameters law = contact_law(c);
  const fluid::FluidProperties oil = carrier_fluid();
  magnetic::MutualSolverParameters solver;
  solver.relative_tolerance = k.solver_tolerance;
  RecordedMagnetics<Sum> magnetics{magnetic::paper_magnets(k.polarization_T), magnetic::LinearMagnetization{}, solver,
                                   std::move(sum)};
  magnetics.record = record;
  VariantPhysics<Sum, Extra...> physics{contact::LinearSpringDashpot{law},
                              contact::PlaneWalls{law, box},
                              fluid::SchillerNaumannDrag<fluid::StillFluid>{oil},
                              fluid::AddedMass<fluid::StillFluid>{oil},
                              fluid::RotationalDrag<fluid::StillFluid>{oil},
                              Slow<RecordedMagnetics<Sum>>{std::move(magnetics)},
                              runaway_detector(c),
                                        std::move(extra)...};
  Particles particles = paper_particles(box, k.seed);
  SimulationOptions options = simulation_options(c, particles);
  options.on_unstable_time_step = TimeStepCheck::warn;
  return VariantSimulation<Sum, Extra...>{std::move(particles), box, std::move(physics), options,
                                neighbour::VerletList<>{0.1 * Config::radius_m}};
}

}  // namespace paper
