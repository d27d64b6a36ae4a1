// Speed against error of every approximation knob of the paper's chain-formation scene (0.3 T,
// 362 spheres, mutual dipoles, Schiller-Naumann drag with added mass): one CSV row per setting.
//
// Knobs, each swept with the others at the harness's baseline (tolerance 1e-8, SlabEwaldSum with
// a 64-cell table, K = 10 with the forces held between solves, dt = 1e-7 s; the row named
// "default" (the paper scenes' default until 4b4931a; theirs now is the extrapolate row at K = 80,
// 20 um, 2 sweeps): the mutual solver's relative tolerance; the periodic
// method and its resolution or cutoff (SlabEwaldSum table cells, MinimumImageSum r_c, ImageSum
// R_c with the continuum tail); the magnetic interval K (forces held between solves); K with the
// near-field correction (magnetic/near_field_correction.hpp) and its reach; K with the near-field
// update (magnetic/near_field_update.hpp: the near block's moments too); K with the update and
// the slow forces extrapolated from the last two solves (SimulationOptions::
// extrapolate_slow_forces), 32-cell table; the same with the sweeps restarted from the solve's
// moments every step (continue_sweeps off); the update's sweeps within a shorter moment reach
// than its forces (NearFieldUpdateParameters::moment_reach_gap_m); the update with the far
// field of the moments' change every L steps (NearFieldUpdateParameters::
// far_field_interval_steps, knob far_field, value L), and the same with the far pairs' forces
// kept at the solve's (NearFieldUpdateParameters::far_forces off, knob far_forces), and with
// the far pairs' field on the moments following their motion (NearFieldUpdateParameters::
// far_motion, knob far_motion, value L); the default with all three and its sweeps within a
// shorter moment reach (knob far_moment_reach, value the moment reach [m]); dt.
//
// Per setting, over `--seeds` seeds (placements) of `--window-ms` simulated ms each:
//   s_per_simulated_ms  CPU time of the run (one thread, measurements excluded; cpu_time.hpp)
//                       per simulated millisecond
//   rms_force_error     sqrt(sum |F_held - F_ref|^2 / sum |F_ref|^2) over particles and about
//                       `--snapshots` snapshots of each run (snapshot_stride: phases spread over
//                       K; fewer where K is long), F_held the magnetic
//                       forces the run applies at that step (the held ones, plus the near-field
//                       correction or update where it is on), F_ref a fresh solve on that
//                       configuration: CG to 1e-12 from zero, SlabEwaldSum with a 128-cell table
//                       (2.8e-6 from the direct Ewald sum, docs/long_range_report.md). Includes
//                       the solver residual, the periodic method's error and the lag of K.
//   cluster_spread      the cluster-count curve (9 times over the window): half the min-max range
//                       over the seeds, averaged over the times; *_ratio: divided by the
//                       reference setting's spread; cluster_shift_ratio: mean |mean curve -
//                       reference mean curve| over the reference spread (the ensembles differ
//                       when it exceeds ~1)
//   energy_residual     |E_total(end) - E_total(0)| / (|dissipated| + |drag work|) of the ledger
//   cg_iterations       mean iterations of the run's solves at the snapshots
//   rms_moment_error    (near-field update rows; nan elsewhere) sqrt(sum |m_run - m_ref|^2 /
//                       sum |m_ref|^2), m_run the update's moments at the snapshot
//   rms_force_error_of_moments  (the same rows) the force error that the run's moments alone
//                       give: F(m_run) - F_ref, F(m_run) the forces of those moments evaluated
//                       exactly on the configuration (128-cell table); the rest of
//                       rms_force_error is the lag of the forces the run applies for them
// The reference setting (the ensemble the spreads are compared with, and the K = 1 point of the
// interval curve): K = 1, the other knobs at their defaults.
//
//   report_speed_error [--window-ms 0.2] [--seeds 3]
//                      [--knob all|reference|tolerance|periodic|interval|near|moments|table_update|extrapolate|restart|moment_reach|far_field|far_forces|far_motion|far_moment_reach|dt[,...]]
//                      [--out perf_speed_error.csv] [--more] [--snapshots 25]
// (knob table_update: the paper scenes' default, K = 20 with the near-field update, with 16- and
// 32-cell tables; its 64-cell point is the moments row of the same K.)
// --more adds tolerance 1e-3, the 32-cell table, r_c = 25 um and R_c = 200 um. The default (0.2 ms,
// 3 seeds, 39 settings) takes about 20 minutes on one free core, mostly K = 1 and 2;
// --window-ms 2 covers the formation and the start of the plateau (ten times longer).
#include "cpu_time.hpp"
#include "paper_variant.hpp"

#include <mrfluid/analysis/snapshot_analysis.hpp>
#include <mrfluid/magnetic/near_field_correction.hpp>
#include <mrfluid/magnetic/near_field_update.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numeric>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using namespace mrfluid;
using paper::Knobs;
using VA = magnetic::VolumeAveragedDipole;

struct Options {
  double window_ms = 0.2;
  std::uint64_t seeds = 3;
  std::string knob = "all";
  std::string out = "perf_speed_error.csv";
  bool more = false;
  std::uint64_t snapshots = 25;  ///< force-error snapshots per run (about)
};

constexpr int kClusterPoints = 9;  // cluster counts at 0, w/8, ..., w

struct Run {
  double wall_s = 0, error_sq = 0, norm_sq = 0, energy_residual = 0, iterations = 0;
  double moment_error_sq = 0, moment_norm_sq = 0, moments_force_error_sq = 0;  ///< update rows only
  int snapshots = 0;
  std::vector<double> clusters;
};

magnetic::SlabEwaldSum<VA> slab(Index cells) {
  magnetic::SlabEwaldParameters p;
  p.table_cells_per_period = cells;
  return magnetic::SlabEwaldSum<VA>{p};
}

struct Reference {
  std::vector<Vec3> force_N, moment_A_m2;
};

/// The converged magnetic forces and moments on a configuration (fresh, no warm start).
Reference reference_solve(const Particles& p, const Domain& box, const StepContext& ctx) {
  static paper::MagneticsWith<magnetic::SlabEwaldSum<VA>> reference{
      magnetic::paper_magnets(Knobs{}.polarization_T), magnetic::LinearMagnetization{},
      magnetic::MutualSolverParameters{.relative_tolerance = 1e-12, .warm_start = false}, slab(128)};
  std::vector<Vec3> f(p.size(), Vec3::Zero()), t(p.size(), Vec3::Zero()), m(p.size(), Vec3::Zero());
  FieldOutput out{f, t, m, 0.0};
  reference.compute_field(p, box, ctx, out);
  return {f, m};
}

/// The magnetic forces of the given moments on a configuration, evaluated as the reference does
/// (128-cell table), without a solve: the applied field's and the pairs' with all images.
std::vector<Vec3> forces_of_moments(const Particles& p, const Domain& box, const StepContext& ctx,
                                    std::span<const Vec3> moment_A_m2) {
  static magnetic::SlabEwaldSum<VA> sum = slab(128);
  static const magnetic::CuboidMagnets magnets = magnetic::paper_magnets(Knobs{}.polarization_T);
  std::vector<Vec3> f(p.size());
  for (Index i = 0; i < p.size(); ++i) {
    f[i] = constants::mu0 * (magnetic::field_and_gradient(magnets, p.position()[i]).grad_H_A_m2 * moment_A_m2[i]);
  }
  sum.prepare(p, box, ctx);
  sum.add_forces(p, box, moment_A_m2, f, ctx);
  return f;
}

/// The magnetic forces a run applies at this step: the last solve's, plus, with a near-field
/// correction, F_ij(r(t)) - F_ij(r(t_r)) at the held moments for the pairs within its reach now
/// and at the solve (magnetic/near_field_correction.hpp).
std::vector<Vec3> applied_forces(const Snapshot& s, const paper::MagneticRecord& record, const Knobs& k) {
  std::vector<Vec3> f = record.force_N;
  if (!(k.near_field_gap_m > 0.0) || s.step % k.magnetic_interval == 0) return f;
  const auto x = s.particles.position();
  const auto a = s.particles.radius();
  const auto m = s.particles.magnetic_moment();
  const VA kernel;
  for (Index i = 0; i < x.size(); ++i) {
    for (Index j = i + 1; j < x.size(); ++j) {
      const Vec3 now = s.domain.minimum_image(x[j] - x[i]);
      const Vec3 then = s.domain.minimum_image(record.position_m[j] - record.position_m[i]);
      const double d_now = now.norm(), d_then = then.norm();
      if (!(d_now - a[i] - a[j] < k.near_field_gap_m) || !(d_then - a[i] - a[j] < k.near_field_gap_m)) continue;
      const Vec3 df = kernel.coupling(d_now, a[i], a[j]).force_on_i(now / d_now, d_now, m[i], m[j]) -
                      kernel.coupling(d_then, a[i], a[j]).force_on_i(then / d_then, d_then, m[i], m[j]);
      f[i] += df;
      f[j] -= df;
    }
  }
  return f;
}

/// The snapshots' stride [steps]: about steps / snapshots, coprime with K, and with
/// (stride mod K) / K within 0.05 of 0.382 or 0.618 (the golden section) where some stride below
/// steps / snapshots + K has it, else the nearest found. The phases j stride mod K of the snapshots then spread over the
/// whole interval: a stride of 1 mod K samples only its first ~25 phases (81 for K = 80, the
/// stride used until 2026-12-20, which hid the larger errors late in the interval).
std::uint64_t snapshot_stride(std::uint64_t steps, std::uint64_t interval, std::uint64_t snapshots) {
  const std::uint64_t base = std::max<std::uint64_t>(1, steps / snapshots);
  if (interval <= 2) {
    std::uint64_t stride = base;
    while (std::gcd(stride, interval) != 1) ++stride;
    return stride;
  }
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  std::uint64_t best = base;
  double best_distance = 2.0;
  for (std::uint64_t stride = base; stride < base + interval; ++stride) {
    if (std::gcd(stride, interval) != 1) continue;
    const double phase = static_cast<double>(stride % interval) / static_cast<double>(interval);
    const double distance = std::min(std::abs(phase - golden), std::abs(phase - (1.0 - golden)));
    if (distance < 0.05) return stride;
    if (distance < best_distance) {
      best_distance = distance;
      best = stride;
    }
  }
  return best;
}

/// `Update`: the run's last policy is a NearFieldUpdate (index 7), whose added forces are read.
template <bool Update = false, class Sim>
Run run_sim(Sim sim, const paper::MagneticRecord& record, const Knobs& k, const Options& o) {
  const auto steps = static_cast<std::uint64_t>(std::llround(o.window_ms * 1e-3 / k.time_step_s));
  const std::uint64_t measure_every = snapshot_stride(steps, k.magnetic_interval, o.snapshots);
  const double cluster_every_s = o.window_ms * 1e-3 / (kClusterPoints - 1);
  const double energy0 = sim.energy().total_J();
  Run r;
  double observer_s = 0.0;
  FlagBuffer flags;
  auto observe = [&](const Snapshot& s) {
    const double start = perf::cpu_seconds();
    if (s.time_s >= static_cast<double>(r.clusters.size()) * cluster_every_s - 0.5 * k.time_step_s &&
        r.clusters.size() < kClusterPoints) {
      r.clusters.push_back(static_cast<double>(analysis::analyse_snapshot(s).clusters.n_clusters()));
    }
    if (s.step > 0 && s.step % measure_every == 0) {
      const StepContext ctx{s.time_s, k.time_step_s, s.step, &s.domain, &flags};
      const Reference solved = reference_solve(s.particles, s.domain, ctx);
      const std::vector<Vec3>& ref = solved.force_N;
      std::vector<Vec3> applied;
      if constexpr (Update) {
        // A NearFieldUpdate: the held (or extrapolated) forces plus what it added at this step.
        applied = record.force_N;
        const auto& update = sim.forces().template get<7>();
        const auto added = update.last_correction_N();
        for (std::size_t i = 0; i < applied.size(); ++i) applied[i] = sim.applied_slow_force_N(i) + added[i];
        // The split: the run's moments, and the forces they alone would give.
        const auto moments = update.updated_moments_A_m2();
        const std::vector<Vec3> of_moments = forces_of_moments(s.particles, s.domain, ctx, moments);
        for (std::size_t i = 0; i < ref.size(); ++i) {
          r.moment_error_sq += (moments[i] - solved.moment_A_m2[i]).squaredNorm();
          r.moment_norm_sq += solved.moment_A_m2[i].squaredNorm();
          r.moments_force_error_sq += (of_moments[i] - ref[i]).squaredNorm();
        }
      } else {
        applied = applied_forces(s, record, k);
      }
      for (std::size_t i = 0; i < ref.size(); ++i) {
        r.error_sq += (applied[i] - ref[i]).squaredNorm();
        r.norm_sq += ref[i].squaredNorm();
      }
      r.iterations += static_cast<double>(sim.forces().template get<5>().last_solve().iterations);
      ++r.snapshots;
    }
    observer_s += perf::cpu_seconds() - start;
  };
  const double start = perf::cpu_seconds();
  sim.run(steps, observe);
  r.wall_s = perf::cpu_seconds() - start - observer_s;
  const EnergyLedger& e = sim.energy();
  r.energy_residual = std::abs(e.total_J() - energy0) / (std::abs(e.dissipated_J) + std::abs(e.drag_work_J));
  return r;
}

template <class Sum>
Run run_one(Sum sum, const Knobs& k, const Options& o) {
  paper::MagneticRecord record;
  if (k.near_field_gap_m > 0.0 && k.near_moment_sweeps >= 0) {
    return run_sim<true>(paper::make_variant(std::move(sum), k, &record,
                                       magnetic::NearFieldUpdate<magnetic::CuboidMagnets, VA>{
                                           {.reach_gap_m = k.near_field_gap_m,
                                            .moment_sweeps = k.near_moment_sweeps,
                                            .continue_sweeps = k.continue_sweeps,
                                            .moment_reach_gap_m = k.near_moment_gap_m,
                                            .far_field_interval_steps = k.far_field_interval,
                                            .far_forces = k.far_forces,
                                            .far_motion = k.far_motion},
                                           magnetic::paper_magnets(k.polarization_T)}),
                   record, k, o);
  }
  if (k.near_field_gap_m > 0.0) {
    return run_sim(paper::make_variant(std::move(sum), k, &record,
                                       magnetic::NearFieldCorrection<VA>{{.reach_gap_m = k.near_field_gap_m}}),
                   record, k, o);
  }
  return run_sim(paper::make_variant(std::move(sum), k, &record), record, k, o);
}

struct Setting {
  std::string knob, label;
  double value;
  std::function<Run(const Knobs&, const Options&)> run;
  Knobs knobs;
};

std::string g(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

template <class Sum>
std::function<Run(const Knobs&, const Options&)> with(Sum sum) {
  return [sum](const Knobs& k, const Options& o) { return run_one(sum, k, o); };
}

/// The settings; `more` adds tolerance 1e-3, the 32-cell table, r_c = 25 um and R_c = 200 um.
std::vector<Setting> settings(bool more) {
  std::vector<Setting> s;
  const Knobs d;
  s.push_back({"reference", "K=1 tol=1e-8 table=64", 1, with(slab(64)), Knobs{.magnetic_interval = 1}});
  s.push_back({"default", "K=10 tol=1e-8 table=64", 10, with(slab(64)), d});
  for (const double tol : more ? std::vector<double>{1e-2, 1e-3, 1e-4, 1e-6} : std::vector<double>{1e-2, 1e-4, 1e-6}) {
    Knobs k = d;
    k.solver_tolerance = tol;
    s.push_back({"tolerance", "tol=" + g(tol), tol, with(slab(64)), k});
  }
  for (const Index cells : more ? std::vector<Index>{16, 32, 128} : std::vector<Index>{16, 128}) s.push_back({"periodic", "slab table=" + std::to_string(cells), static_cast<double>(cells), with(slab(cells)), d});
  for (const double rc_um : more ? std::vector<double>{25.0, 50.0} : std::vector<double>{50.0}) {
    s.push_back({"periodic", "minimum image r_c=" + g(rc_um) + "um", rc_um,
                 with(magnetic::MinimumImageSum<VA>{{.cutoff_m = rc_um * 1e-6}}), d});
  }
  for (const double rc_um : more ? std::vector<double>{100.0, 200.0} : std::vector<double>{100.0}) {
    s.push_back({"periodic", "image sum R_c=" + g(rc_um) + "um", rc_um,
                 with(magnetic::ImageSum<VA>{{.image_radius_m = rc_um * 1e-6}}), d});
  }
  for (const std::uint64_t kk : {2, 5, 20, 50}) {
    Knobs k = d;
    k.magnetic_interval = kk;
    s.push_back({"interval", "K=" + std::to_string(kk), static_cast<double>(kk), with(slab(64)), k});
  }
  for (const auto& [kk, gap_um] : std::vector<std::pair<std::uint64_t, double>>{{10, 5.0}, {10, 10.0}, {20, 10.0}, {50, 10.0}}) {
    Knobs k = d;
    k.magnetic_interval = kk;
    k.near_field_gap_m = gap_um * 1e-6;
    s.push_back({"near", "K=" + std::to_string(kk) + " near-field gap " + g(gap_um) + "um", static_cast<double>(kk),
                 with(slab(64)), k});
  }
  // (K, moment sweeps, reach [m]) of the near-field update
  const std::vector<std::tuple<std::uint64_t, int, double>> updates{
      {2, 4, 10e-6}, {5, 4, 10e-6}, {10, 2, 5e-6}, {10, 4, 10e-6}, {20, 4, 10e-6}, {50, 4, 10e-6}, {20, 8, 20e-6}, {10, 8, 40e-6}};
  for (const auto& [kk, sweeps, gap] : updates) {
    Knobs k = d;
    k.magnetic_interval = kk;
    k.near_field_gap_m = gap;
    k.near_moment_sweeps = sweeps;
    s.push_back({"moments", "K=" + std::to_string(kk) + " near-field update " + g(gap * 1e6) + "um " + std::to_string(sweeps) + " sweeps",
                 static_cast<double>(kk), with(slab(64)), k});
  }
  // The paper scenes' default (K = 20, update 10 um, 4 sweeps) with smaller slab tables.
  for (const Index cells : {16, 32}) {
    Knobs k = d;
    k.magnetic_interval = 20;
    k.near_field_gap_m = 10e-6;
    k.near_moment_sweeps = 4;
    s.push_back({"table_update", "K=20 near-field update 10um 4 sweeps slab table=" + std::to_string(cells),
                 static_cast<double>(cells), with(slab(cells)), k});
  }
  // The update with the slow forces and the rest field extrapolated from the last two solves
  // (the paper scenes' default since e77c64d: K = 80, 20 um, 2 sweeps).
  for (const auto& [kk, sweeps, gap] : std::vector<std::tuple<std::uint64_t, int, double>>{
           {20, 4, 10e-6}, {40, 4, 10e-6}, {80, 4, 10e-6}, {40, 2, 10e-6}, {40, 4, 20e-6}, {10, 2, 20e-6}, {20, 2, 20e-6},
           {40, 2, 20e-6}, {80, 2, 20e-6}, {160, 2, 20e-6}, {80, 2, 40e-6}}) {
    Knobs k = d;
    k.magnetic_interval = kk;
    k.near_field_gap_m = gap;
    k.near_moment_sweeps = sweeps;
    k.extrapolate = true;
    s.push_back({"extrapolate", "K=" + std::to_string(kk) + " near-field update " + g(gap * 1e6) + "um " + std::to_string(sweeps) +
                                    " sweeps extrapolated slab table=32",
                 static_cast<double>(kk), with(slab(32)), k});
  }
  // The sweeps started from the solve's moments every step: the paper scenes' default until
  // e77c64d (K = 20, held) and their default now.
  for (const auto& [kk, sweeps, gap, ex] : std::vector<std::tuple<std::uint64_t, int, double, bool>>{
           {20, 4, 10e-6, false}, {80, 2, 20e-6, true}}) {
    Knobs k = d;
    k.magnetic_interval = kk;
    k.near_field_gap_m = gap;
    k.near_moment_sweeps = sweeps;
    k.extrapolate = ex;
    k.continue_sweeps = false;
    s.push_back({"restart", "K=" + std::to_string(kk) + " near-field update " + g(gap * 1e6) + "um " + std::to_string(sweeps) +
                                    " sweeps from the solve's moments" + (ex ? " extrapolated" : "") + " slab table=32",
                 static_cast<double>(kk), with(slab(32)), k});
  }
  // The sweeps over the pairs within a shorter moment reach, the forces over the whole reach.
  for (const auto& [gap, moment_gap] : std::vector<std::pair<double, double>>{
           {20e-6, 5e-6}, {20e-6, 10e-6}, {40e-6, 10e-6}, {40e-6, 20e-6}}) {
    Knobs k = d;
    k.magnetic_interval = 80;
    k.near_field_gap_m = gap;
    k.near_moment_sweeps = 2;
    k.near_moment_gap_m = moment_gap;
    k.extrapolate = true;
    s.push_back({"moment_reach", "K=80 near-field update " + g(gap * 1e6) + "um 2 sweeps within " + g(moment_gap * 1e6) +
                                     "um extrapolated slab table=32",
                 moment_gap, with(slab(32)), k});
  }
  // The far field of the moments' change every L steps (the slow MutualDipoles' G times the
  // change since the solve, into the update's rest field, and its far forces), extrapolated,
  // 32-cell table. L = 0: the same without it (at K = 80, the paper scenes' default), for the
  // time per step. Knob far_forces: the same with the far forces kept at the solve's (the rows
  // of the far-field knob before 2026-12-20, 18:40 UTC).
  // Knob far_motion: the same with the far pairs' and images' field on the moments following
  // the particles' motion since the solve to first order at each product (the Sum's stored
  // pair gradients), instead of the rest field's extrapolation.
  // Knob far_moment_reach: the paper scenes' default (K = 80, the far field, forces and motion
  // every 16 steps) with the sweeps over the pairs within a shorter moment reach; the far
  // products then carry the other near pairs' field of the moments' change and of the motion.
  auto far_row = [&](std::uint64_t kk, int far, const std::string& knob, double moment_gap = -1.0) {
    Knobs k = d;
    k.magnetic_interval = kk;
    k.near_field_gap_m = 20e-6;
    k.near_moment_sweeps = 2;
    k.near_moment_gap_m = moment_gap;
    k.extrapolate = true;
    k.far_field_interval = far;
    k.far_forces = knob != "far_forces";
    k.far_motion = knob == "far_motion" || knob == "far_moment_reach";
    s.push_back({knob,
                 "K=" + std::to_string(kk) + " near-field update 20um 2 sweeps" +
                     (moment_gap >= 0.0 ? " within " + g(moment_gap * 1e6) + "um" : "") + " far field" +
                     (k.far_motion ? " and motion" : "") + " every " + std::to_string(far) +
                     (k.far_forces ? " steps" : " steps without its forces") + " extrapolated slab table=32",
                 moment_gap >= 0.0 ? moment_gap : static_cast<double>(far), with(slab(32)), k});
  };
  for (const auto& [kk, far] : std::vector<std::pair<std::uint64_t, int>>{
           {80, 0}, {80, 4}, {80, 8}, {80, 16}, {80, 32}, {40, 0}, {40, 8}, {20, 0}, {20, 4}}) {
    far_row(kk, far, "far_field");
  }
  for (const auto& [kk, far] : std::vector<std::pair<std::uint64_t, int>>{{80, 16}, {40, 8}, {20, 4}}) {
    far_row(kk, far, "far_forces");
  }
  for (const auto& [kk, far] : std::vector<std::pair<std::uint64_t, int>>{{80, 4}, {80, 8}, {80, 16}, {40, 8}, {20, 4}}) {
    far_row(kk, far, "far_motion");
  }
  for (const double moment_gap : {20e-6, 15e-6, 10e-6, 5e-6}) far_row(80, 16, "far_moment_reach", moment_gap);
  for (const double dt : {5e-8, 2e-7}) {
    Knobs k = d;
    k.time_step_s = dt;
    s.push_back({"dt", "dt=" + g(dt), dt, with(slab(64)), k});
  }
  return s;
}

double mean_half_range(const std::vector<Run>& runs, std::vector<double>* mean_curve) {
  double spread = 0.0;
  int points = 0;
  if (mean_curve) mean_curve->assign(kClusterPoints, 0.0);
  for (int j = 0; j < kClusterPoints; ++j) {
    double lo = 1e300, hi = -1e300, sum = 0.0;
    for (const Run& r : runs) {
      const double c = j < static_cast<int>(r.clusters.size()) ? r.clusters[j] : r.clusters.back();
      lo = std::min(lo, c);
      hi = std::max(hi, c);
      sum += c;
    }
    if (mean_curve) (*mean_curve)[j] = sum / static_cast<double>(runs.size());
    if (j > 0) {
      spread += 0.5 * (hi - lo);
      ++points;
    }
  }
  return spread / points;
}

/// Whether setting knob `knob` runs for --knob `wanted` (all, or a comma-separated list). The
/// reference always runs (every spread is compared with it); the default (K = 10) runs with the
/// interval and near knobs too, as their K = 10 point without a correction.
bool selected(const std::string& wanted, const std::string& knob) {
  if (wanted == "all" || knob == "reference") return true;
  const std::string list = "," + wanted + ",";
  if (list.find("," + knob + ",") != std::string::npos) return true;
  return knob == "default" && (list.find(",interval,") != std::string::npos || list.find(",near,") != std::string::npos ||
                               list.find(",moments,") != std::string::npos);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--more") {
      o.more = true;
      --i;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "report_speed_error: %s needs a value\n", flag.c_str());
      return 2;
    }
    const std::string value = argv[i + 1];
    if (flag == "--window-ms") o.window_ms = std::strtod(value.c_str(), nullptr);
    else if (flag == "--seeds") o.seeds = std::strtoull(value.c_str(), nullptr, 10);
    else if (flag == "--snapshots") o.snapshots = std::strtoull(value.c_str(), nullptr, 10);
    else if (flag == "--knob") o.knob = value;
    else if (flag == "--out") o.out = value;
    else {
      std::fprintf(stderr, "report_speed_error: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  if (!(o.window_ms > 0) || o.seeds < 1 || o.snapshots < 1) {
    std::fprintf(stderr, "report_speed_error: --window-ms must be > 0, --seeds and --snapshots >= 1\n");
    return 2;
  }
  std::FILE* csv = std::fopen(o.out.c_str(), "w");
  if (csv == nullptr) {
    std::fprintf(stderr, "report_speed_error: cannot write %s\n", o.out.c_str());
    return 2;
  }
  std::fprintf(csv, "knob,setting,value,seeds,window_ms,us_per_step,s_per_simulated_ms,rms_force_error,cluster_spread,"
                    "cluster_spread_ratio,cluster_shift_ratio,energy_residual,cg_iterations,rms_moment_error,"
                    "rms_force_error_of_moments\n");
  double reference_spread = 0.0;
  std::vector<double> reference_curve;
  for (const Setting& s : settings(o.more)) {
    if (!selected(o.knob, s.knob)) continue;
    std::vector<Run> runs;
    double wall = 0, err = 0, norm = 0, energy = 0, iterations = 0, moment_err = 0, moment_norm = 0, moments_force_err = 0;
    int snapshots = 0;
    for (std::uint64_t seed = 1; seed <= o.seeds; ++seed) {
      Knobs k = s.knobs;
      k.seed = seed;
      runs.push_back(s.run(k, o));
      const Run& r = runs.back();
      wall += r.wall_s;
      err += r.error_sq;
      norm += r.norm_sq;
      energy += r.energy_residual / static_cast<double>(o.seeds);
      iterations += r.iterations;
      snapshots += r.snapshots;
      moment_err += r.moment_error_sq;
      moment_norm += r.moment_norm_sq;
      moments_force_err += r.moments_force_error_sq;
      std::fprintf(stderr, "%-10s %-28s seed %llu: %.1f s\n", s.knob.c_str(), s.label.c_str(),
                   static_cast<unsigned long long>(seed), r.wall_s);
    }
    std::vector<double> curve;
    const double spread = mean_half_range(runs, &curve);
    if (s.knob == "reference") {
      reference_spread = spread;
      reference_curve = curve;
    }
    double shift = 0.0;
    for (int j = 1; j < kClusterPoints; ++j) shift += std::abs(curve[j] - reference_curve[j]) / (kClusterPoints - 1);
    const double simulated_ms = o.window_ms * static_cast<double>(o.seeds);
    const double steps = simulated_ms * 1e-3 / s.knobs.time_step_s;
    const double ref_spread = reference_spread > 0 ? reference_spread : 1.0;  // counts are integers: 1 if the reference agrees exactly
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::fprintf(csv, "%s,%s,%g,%llu,%g,%.2f,%.4g,%.4g,%.4g,%.4g,%.4g,%.4g,%.2f,%.4g,%.4g\n", s.knob.c_str(), s.label.c_str(),
                 s.value, static_cast<unsigned long long>(o.seeds), o.window_ms, 1e6 * wall / steps, wall / simulated_ms,
                 norm > 0 ? std::sqrt(err / norm) : 0.0, spread, spread / ref_spread, shift / ref_spread, energy,
                 snapshots > 0 ? iterations / snapshots : 0.0, moment_norm > 0 ? std::sqrt(moment_err / moment_norm) : nan,
                 moment_norm > 0 && norm > 0 ? std::sqrt(moments_force_err / norm) : nan);
    std::fflush(csv);
  }
  std::fclose(csv);
  std::printf("report_speed_error: wrote %s\n", o.out.c_str());
  return 0;
}
