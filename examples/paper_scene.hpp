#pragma once
// The command-line programs of the paper scenes (paper_physics.hpp holds their physics): flags
// and scene file, outputs (<output>/timeseries.csv, snapshots in extended XYZ and VTK,
// manifest.json), a progress line.
#include "paper_physics.hpp"

#include <mrfluid/analysis/analysis.hpp>
#include <mrfluid/io/io.hpp>
#include <mrfluid/magnetic/dipole.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace paper {

using namespace mrfluid;

/// A CLI11 check that the text is a number in (lo, hi) or [lo, hi], with a short message.
inline CLI::Validator number_in(double lo, double hi, bool open_low = false) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        std::size_t used = 0;
        double v = 0.0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !std::isfinite(v)) return "expected a number, got '" + text + "'";
        if ((open_low ? v <= lo : v < lo) || v > hi) {
          return "value " + text + " out of range: expected " + (open_low ? "> " : ">= ") +
                 mrfluid::detail::format_value(lo) + " and <= " + mrfluid::detail::format_value(hi);
        }
        return std::string{};
      },
      "NUMBER");
}
inline const CLI::Validator positive = number_in(0.0, 1e300, true);

inline const char* name(Scene s) { return s == Scene::chain_formation ? "paper_chain_formation" : "paper_shear_flow"; }

/// Parses flags (and an optional scene file with the same keys). Returns an exit status to
/// return at once (0 after --help, 2 after a bad flag), or -1 to go on.
inline int parse(int argc, char** argv, Scene scene, Config& c) {
  CLI::App app{std::string(name(scene)) + ": " +
               (scene == Scene::chain_formation
                    ? "chain formation of carbonyl-iron particles in still oil (Tsujimoto et al. 2025, §3.2)"
                    : "MR fluid between a resting and a moving wall (Tsujimoto et al. 2025, §3.3)")};
  app.set_config("--scene", "", "scene file (TOML/INI) with the same keys as the flags");
  app.allow_config_extras(CLI::config_extras_mode::error);
  app.add_option("--polarization", c.polarization_T, "magnet polarization J [T] (0.1, 0.3, 0.5 in the paper)")
      ->check(number_in(0.0, 2.0))->capture_default_str();
  app.add_option("--duration", c.duration_s, "simulated time [s]")
      ->check(positive)->capture_default_str();
  app.add_option("--output", c.output, "output folder (default ./out/<scene>)");
  app.add_option("--seed", c.seed, "seed of the random initial placement")->capture_default_str();
  app.add_option("--snapshot-interval", c.snapshot_interval_s, "time between snapshots [s]")
      ->check(positive)->capture_default_str();
  app.add_option("--threads", c.threads, "worker threads (this build runs its loops on one)")
      ->check(number_in(1, 1024))->capture_default_str();
  app.add_option("--magnetic-interval", c.magnetic_interval,
                 "steps between magnetic solves, forces held in between (1: every step)")
      ->check(number_in(1, 1e6))->capture_default_str();
  app.add_option("--contact-stiffness", c.contact_stiffness_N_m, "k_n = k_s [N/m] (Table 1: 3.0)")
      ->check(positive)->capture_default_str();
  app.add_option("--time-step", c.time_step_s, "dt [s] (Table 1: 1e-7)")
      ->check(positive)->capture_default_str();
  app.add_option("--overlap-warning", c.max_overlap_warning,
                 "runaway-overlap warning threshold, overlap / diameter (0.1: 10%)")
      ->check(number_in(0.0, 1.0, true))->capture_default_str();
  app.add_flag("--stop-on-runaway", c.stop_on_runaway,
               "stop with an error (instead of warnings) when the overlap exceeds --overlap-warning");
  if (scene == Scene::shear_flow) {
    app.add_option("--wall-speed", c.wall_speed_m_s, "upper wall speed along +x [m/s] (§3.3: 0.1)")
        ->check(number_in(-100.0, 100.0))->capture_default_str();
  }
  try {
    app.parse(argc, argv);
    if (c.snapshot_interval_s > c.duration_s) {
      throw CLI::ValidationError("--snapshot-interval", "must not exceed --duration");
    }
    if (c.output.empty()) c.output = (std::filesystem::path("out") / name(scene)).string();
    io::ensure_writable_directory(c.output);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s\n", name(scene), e.what());
    return 2;
  } catch (const mrfluid::Error& e) {
    std::fprintf(stderr, "%s: error: --output: %s\n", name(scene), e.what());
    return 2;
  }
  return -1;
}

/// A progress line on stderr about every two seconds: simulated time, steps per second, ETA.
class Progress {
 public:
  explicit Progress(std::uint64_t total_steps) : total_(total_steps), start_(clock::now()), last_(start_) {}
  void operator()(const Snapshot& s) {
    const auto now = clock::now();
    if (now - last_ < std::chrono::seconds(2) && s.step != total_) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(s.step) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - s.step) / rate : 0.0;
    std::fprintf(stderr, "\r  t = %7.3f ms  step %llu/%llu  %7.0f steps/s  ETA %5.0f s ", 1e3 * s.time_s,
                 static_cast<unsigned long long>(s.step), static_cast<unsigned long long>(total_), rate, eta);
    if (s.step == total_) std::fprintf(stderr, "\n");
  }

 private:
  using clock = std::chrono::steady_clock;
  std::uint64_t total_;
  clock::time_point start_, last_;
};

template <class Flow>
int run(Scene scene, const Config& c, Flow flow) {
  std::uint64_t warnings = 0;
  auto sink = [&](const Warning& w) {
    if (++warnings <= 5) std::fprintf(stderr, "\n%s: warning: %s\n", name(scene), w.message.c_str());
    if (warnings == 5) std::fprintf(stderr, "%s: (further warnings counted, not shown)\n", name(scene));
  };
  auto sim = make_simulation(scene, c, flow, sink);
  const Domain& box = sim.domain();
  const Vec3 upper_wall_velocity = upper_wall_velocity_of(scene, c);

  const std::filesystem::path out = c.output;
  const std::filesystem::path snapshots = out / "snapshots";
  std::filesystem::create_directories(snapshots);
  const auto steps = static_cast<std::uint64_t>(std::llround(c.duration_s / c.time_step_s));
  const auto snapshot_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(c.snapshot_interval_s / c.time_step_s)));

  io::RunManifest manifest;
  manifest.seed(c.seed)
      .set("scene", name(scene)).set("polarization_T", c.polarization_T).set("duration_s", c.duration_s)
      .set("time_step_s", c.time_step_s).set("steps", steps).set("snapshot_interval_s", c.snapshot_interval_s)
      .set("threads", c.threads).set("magnetic_interval_steps", c.magnetic_interval).set("particles", Config::particles).set("radius_m", Config::radius_m)
      .set("particle_density_kg_m3", Config::particle_density_kg_m3)
      .set("relative_permeability", Config::relative_permeability)
      .set("fluid_density_kg_m3", Config::fluid_density_kg_m3).set("viscosity_Pa_s", Config::viscosity_Pa_s)
      .set("contact_stiffness_N_m", c.contact_stiffness_N_m).set("damping_N_s_m", Config::damping_N_s_m)
      .set("friction_coefficient", Config::friction).set("cell_m", Config::cell_m)
      .set("upper_wall_velocity_m_s", upper_wall_velocity).set("long_range", paper_dipole_sum_name)
      .set("critical_time_step_s", sim.critical_time_step_s());
  io::write_file_atomically(out / "manifest.json", manifest.to_json());

  const double area = analysis::wall_area_m2(box);
  const double shear_rate = upper_wall_velocity.x() / Config::cell_m;
  io::PaperTimeseriesWriter series(out / "timeseries.csv", {"stress_xz_contact_Pa", "stress_xz_magnetic_Pa",
                                                              "mean_moment_A_m2", "solver_iterations"});
  io::PvdCollection pvd;
  std::size_t frame = 0;
  double worst_overlap = 0.0;
  auto record = [&](const Snapshot& s) {
    const auto a = analysis::analyse_snapshot(s);
    const auto walls = contact::PlaneWalls::force_on_walls_N(sim.template particle_states<1>());
    const auto m = s.particles.magnetic_moment();
    const Mat3 contact = analysis::pair_virial_stress_Pa(s.particles, s.domain, s.pairs, box.volume());
    const Mat3 magnetic = analysis::all_pairs_virial_stress_Pa(
        s.particles, s.domain, [&](const Vec3& r, Index i, Index j) { return magnetic::dipole_pair_force(r, m[i], m[j]); },
        box.volume());
    const Mat3 kinetic = analysis::kinetic_stress_Pa(s.particles, box.volume(),
                                                     [&](const Vec3& x) { return Vec3(flow.velocity(x, s.time_s)); });
    const double stress_xz = contact(0, 2) + magnetic(0, 2) + kinetic(0, 2) + Config::viscosity_Pa_s * shear_rate;
    double mean_moment = 0.0;
    for (const Vec3& mi : m) mean_moment += mi.norm() / static_cast<double>(m.size());
    const auto row = io::PaperTimeseriesRow::from(a, s.time_s, analysis::wall_shear_stress_Pa(walls[1].x(), area),
                                                  analysis::wall_shear_stress_Pa(walls[0].x(), area), stress_xz);
    const double extra[] = {contact(0, 2), magnetic(0, 2), mean_moment,
                            static_cast<double>(sim.forces().template get<5>().last_solve().iterations)};
    series.write(row, extra);
    io::write_extended_xyz(io::frame_path(snapshots, frame, ".xyz"), s, a.clusters);
    const auto vtp = io::frame_path(snapshots, frame, ".vtp");
    io::write_vtk_polydata(vtp, s, a.clusters);
    pvd.add(s.time_s, std::filesystem::path("snapshots") / vtp.filename());
    pvd.write(out / "frames.pvd");
    ++frame;
    worst_overlap = std::max(worst_overlap, a.max_overlap_rel);
  };

  std::fprintf(stderr, "%s: %d particles, J = %g T, %llu steps of %g s (critical dt %.3g s), output in %s\n",
               name(scene), Config::particles, c.polarization_T, static_cast<unsigned long long>(steps),
               c.time_step_s, sim.critical_time_step_s(), out.c_str());
  const auto wall_start = std::chrono::steady_clock::now();
  try {
    sim.run(steps, every(snapshot_every, record), Progress{steps});
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "\n%s: stopped: %s\n", name(scene), e.what());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::printf("%s: %llu steps in %.1f s (%.1f us/step); largest overlap %.1f%% of a diameter; %llu warnings\n",
              name(scene), static_cast<unsigned long long>(steps), wall, 1e6 * wall / static_cast<double>(steps),
              100.0 * worst_overlap, static_cast<unsigned long long>(warnings));
  // The detector's stiffness holds the worst overlap at the threshold under its current load; the
  // allowed time step scales as 1/sqrt(k) (the Simulation's safety factor included).
  const auto& event = sim.forces().template get<6>().last_event();
  if (event.overlap_fraction > c.max_overlap_warning) {
    const double k_needed = event.stiffness_needed_N_m;
    std::printf("runaway overlap: %.1f%% of a diameter (particles %lld, %lld at t = %.3g s, local field %.3g A/m); "
                "to hold overlaps at %.0f%% use --contact-stiffness %.3g (N/m) --time-step %.3g (s)\n",
                100.0 * event.overlap_fraction, static_cast<long long>(event.id_i), static_cast<long long>(event.id_j),
                event.time_s, event.local_field_A_m, 100.0 * c.max_overlap_warning, k_needed,
                sim.allowed_time_step_s() * std::sqrt(c.contact_stiffness_N_m / k_needed));
  }
  std::printf("results: %s/timeseries.csv, %s/snapshots/ (XYZ for OVITO, %s/frames.pvd for ParaView), %s/manifest.json\n",
              out.c_str(), out.c_str(), out.c_str(), out.c_str());
  std::printf("pictures: /usr/bin/python3 examples/plot_paper.py %s\n", out.c_str());
  return 0;
}

inline int main(int argc, char** argv, Scene scene) {
  Config config;
  if (const int status = parse(argc, argv, scene, config); status >= 0) return status;
  try {
    if (scene == Scene::shear_flow) {
      return run(scene, config,
                 fluid::CouetteFlow{{.wall_speed_m_s = config.wall_speed_m_s, .z_lower_m = 0.0, .z_upper_m = Config::cell_m}});
    }
    return run(scene, config, fluid::StillFluid{});
  } catch (const mrfluid::InvalidArgument& e) {
    std::fprintf(stderr, "%s: error: %s\n", name(scene), e.what());
    return 2;
  }
}

}  // namespace paper
