#pragma once
// The command-line programs of the paper scenes (paper_physics.hpp holds their physics): flags
// and scene file, outputs (<output>/timeseries.csv, snapshots in extended XYZ and VTK,
// manifest.json), a progress line.
#include "paper_checkpoint.hpp"
#include "paper_physics.hpp"
#include "paper_stress.hpp"

#include <mrfluid/analysis/analysis.hpp>
#include <mrfluid/core/parallel.hpp>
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

/// Like number_in, for flags that take a whole number: "2.5", "1e3" or "-1" are refused.
inline CLI::Validator integer_in(double lo, double hi) {
  const CLI::Validator range = number_in(lo, hi);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
          return "expected a whole number >= " + mrfluid::detail::format_value(lo) + " and <= " +
                 mrfluid::detail::format_value(hi) + ", got '" + text + "'";
        }
        std::string copy = text;
        return range(copy);
      },
      "INTEGER");
}

/// The text with its line breaks replaced by spaces (CLI11's messages may span lines).
inline std::string one_line(std::string text) {
  for (char& ch : text) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

inline const char* name(Scene s) { return s == Scene::chain_formation ? "paper_chain_formation" : "paper_shear_flow"; }

/// The paper's Config and what only the command-line programs need: checkpoints.
struct RunConfig : Config {
  double checkpoint_interval_s = 0.0;  ///< simulated time between checkpoints [s]; 0: none
  std::string resume;                  ///< checkpoint to continue from; empty: a fresh run
};

/// Checks between flags that each passed on their own. CLI::ValidationError naming the flag.
inline void check_consistency(const RunConfig& c) {
  if (c.snapshot_interval_s > c.duration_s) {
    throw CLI::ValidationError("--snapshot-interval", mrfluid::detail::format_value(c.snapshot_interval_s) +
                                                          " is invalid: expected a value <= --duration (" +
                                                          mrfluid::detail::format_value(c.duration_s) + ")");
  }
  if (c.time_step_s > c.snapshot_interval_s) {
    throw CLI::ValidationError("--time-step", mrfluid::detail::format_value(c.time_step_s) +
                                                  " is invalid: expected a value <= --snapshot-interval (" +
                                                  mrfluid::detail::format_value(c.snapshot_interval_s) + ")");
  }
  if (c.checkpoint_interval_s != 0.0 && c.checkpoint_interval_s < c.time_step_s) {
    throw CLI::ValidationError("--checkpoint-interval",
                               mrfluid::detail::format_value(c.checkpoint_interval_s) +
                                   " is invalid: expected 0 (no checkpoints) or a value >= --time-step (" +
                                   mrfluid::detail::format_value(c.time_step_s) + ")");
  }
}

/// The outcome of parsing the command line: an exit status to return at once (0 after --help,
/// 2 after a bad flag or scene-file key) with the text to print, or status -1 to go on.
struct ParseOutcome {
  int status = -1;
  std::string message;  ///< the help text (status 0) or the one-line error (status 2)
};

/// Parses flags (and an optional scene file with the same keys) into `c` and checks every value,
/// without touching the file system beyond reading the scene file (the output folder is checked
/// by prepare_output). Never throws for bad input: a bad flag is status 2 with a one-line
/// message naming the flag, its value and the valid range.
inline ParseOutcome parse_arguments(int argc, const char* const* argv, Scene scene, RunConfig& c) {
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
  app.add_option("--output", c.output, "output folder (default ./out/<scene>, or the folder of --resume)");
  app.add_option("--seed", c.seed, "seed of the random initial placement (an integer >= 0)")
      ->check(integer_in(0.0, 1.8e19))->capture_default_str();
  app.add_option("--snapshot-interval", c.snapshot_interval_s, "time between snapshots [s]")
      ->check(positive)->capture_default_str();
  app.add_option("--threads", c.threads,
                 parallel::enabled() ? "OpenMP threads of the force, field and solve loops (docs/parallel.md)"
                                     : "threads (this build has no OpenMP: 1 only)")
      ->check(integer_in(1, parallel::enabled() ? 1024 : 1))->capture_default_str();
  app.add_option("--magnetic-interval", c.magnetic_interval,
                 "steps between magnetic solves, forces held in between (1: every step)")
      ->check(integer_in(1, 1e6))->capture_default_str();
  app.add_option("--contact-stiffness", c.contact_stiffness_N_m, "k_n = k_s [N/m] (Table 1: 3.0)")
      ->check(positive)->capture_default_str();
  app.add_option("--time-step", c.time_step_s, "dt [s] (Table 1: 1e-7)")
      ->check(positive)->capture_default_str();
  app.add_option("--overlap-warning", c.max_overlap_warning,
                 "runaway-overlap warning threshold, overlap / diameter (0.1: 10%)")
      ->check(number_in(0.0, 1.0, true))->capture_default_str();
  app.add_flag("--stop-on-runaway", c.stop_on_runaway,
               "stop with an error (instead of warnings) when the overlap exceeds --overlap-warning");
  app.add_option("--checkpoint-interval", c.checkpoint_interval_s,
                 "simulated time between checkpoints <output>/checkpoint.mrfl [s] (0: none)")
      ->check(number_in(0.0, 1e300))->capture_default_str();
  app.add_option("--resume", c.resume,
                 "continue the run saved in this checkpoint (same physics flags; --duration may grow)");
  if (scene == Scene::shear_flow) {
    app.add_option("--wall-speed", c.wall_speed_m_s, "upper wall speed along +x [m/s] (§3.3: 0.1)")
        ->check(number_in(-100.0, 100.0))->capture_default_str();
  }
  try {
    app.parse(argc, argv);
    check_consistency(c);
    if (c.output.empty()) {
      const std::filesystem::path resume_folder = std::filesystem::path(c.resume).parent_path();
      c.output = !c.resume.empty() ? (resume_folder.empty() ? std::string(".") : resume_folder.string())
                                   : (std::filesystem::path("out") / name(scene)).string();
    }
  } catch (const CLI::CallForHelp&) {
    return {0, app.help()};
  } catch (const CLI::ConfigError& e) {
    // CLI11 says "INI was not able to parse <key>" for a key no flag has.
    std::string what = one_line(e.what());
    const std::string unknown = "INI was not able to parse ";
    if (what.rfind(unknown, 0) == 0) {
      what = "unknown key '" + what.substr(unknown.size()) +
             "' (valid keys: the long flag names without '--', e.g. duration = 0.001)";
    }
    return {2, std::string(name(scene)) + ": error: --scene: " + what};
  } catch (const CLI::ExtrasError& e) {
    return {2, std::string(name(scene)) + ": error: unknown flag or stray value: " + one_line(e.what()) +
                   " (--help lists the flags)"};
  } catch (const CLI::FileError& e) {
    return {2, std::string(name(scene)) + ": error: --scene: " + one_line(e.what())};
  } catch (const CLI::ParseError& e) {
    return {2, std::string(name(scene)) + ": error: " + one_line(e.what())};
  }
  return {};
}

/// Checks that --resume names a checkpoint of this run, then creates the output folder and checks
/// that it can be written. Status 2 and a one-line message naming the flag when either fails;
/// nothing is written on failure.
inline ParseOutcome prepare_output(Scene scene, const RunConfig& c) {
  if (!c.resume.empty()) {  // before the output folder is touched
    try {
      check_resumable(c.resume, scene, c);
    } catch (const mrfluid::InvalidArgument& e) {
      return {2, std::string(name(scene)) + ": error: " + one_line(e.what())};
    } catch (const mrfluid::Error& e) {
      return {2, std::string(name(scene)) + ": error: --resume: " + one_line(e.what())};
    }
  }
  try {
    io::ensure_writable_directory(c.output);
  } catch (const mrfluid::Error& e) {
    return {2, std::string(name(scene)) + ": error: --output: " + one_line(e.what())};
  }
  return {};
}

/// parse_arguments then prepare_output, printing the message (help on stdout, errors on stderr).
/// Returns an exit status to return at once (0 after --help, 2 after a bad flag), or -1 to go on.
inline int parse(int argc, char** argv, Scene scene, RunConfig& c) {
  ParseOutcome outcome = parse_arguments(argc, argv, scene, c);
  if (outcome.status < 0) outcome = prepare_output(scene, c);
  if (outcome.status == 0) std::fputs(outcome.message.c_str(), stdout);
  if (outcome.status > 0) std::fprintf(stderr, "%s\n", outcome.message.c_str());
  return outcome.status;
}

/// A progress line on stderr about every two seconds: simulated time, steps per second, ETA.
class Progress {
 public:
  /// `first_step`: the step the run starts from (a resumed run's), for the rate.
  explicit Progress(std::uint64_t total_steps, std::uint64_t first_step = 0)
      : total_(total_steps), first_(first_step), start_(clock::now()), last_(start_) {}
  void operator()(const Snapshot& s) {
    const auto now = clock::now();
    if (now - last_ < std::chrono::seconds(2) && s.step != total_) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(s.step - std::min(s.step, first_)) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - s.step) / rate : 0.0;
    std::fprintf(stderr, "\r  t = %7.3f ms  step %llu/%llu  %7.0f steps/s  ETA %5.0f s ", 1e3 * s.time_s,
                 static_cast<unsigned long long>(s.step), static_cast<unsigned long long>(total_), rate, eta);
    if (s.step == total_) std::fprintf(stderr, "\n");
  }

 private:
  using clock = std::chrono::steady_clock;
  std::uint64_t total_, first_;
  clock::time_point start_, last_;
};

template <class Flow>
int run(Scene scene, const RunConfig& c, Flow flow) {
  RunProgress progress;
  std::uint64_t& warnings = progress.warnings;
  auto sink = [&](const Warning& w) {
    if (++warnings <= 5) std::fprintf(stderr, "\n%s: warning: %s\n", name(scene), w.message.c_str());
    if (warnings == 5) std::fprintf(stderr, "%s: (further warnings counted, not shown)\n", name(scene));
  };
  auto sim = make_simulation(scene, c, flow, sink);
  const std::filesystem::path out = c.output;
  const std::filesystem::path checkpoint = out / "checkpoint.mrfl";
  if (!c.resume.empty()) {
    try {
      progress = load_run(c.resume, sim, scene, c);
      keep_csv_rows(out / "timeseries.csv", progress.frames);
    } catch (const io::FileError& e) {
      std::fprintf(stderr, "%s: error: --resume: %s\n", name(scene), e.what());
      return 2;
    }
  }
  const Domain& box = sim.domain();
  const Vec3 upper_wall_velocity = upper_wall_velocity_of(scene, c);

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
      .set("critical_time_step_s", sim.critical_time_step_s())
      .set("checkpoint_interval_s", c.checkpoint_interval_s).set("resumed_from", c.resume)
      .set("resumed_at_step", sim.step_count());
  io::write_file_atomically(out / "manifest.json", manifest.to_json());

  const double area = analysis::wall_area_m2(box);
  const double shear_rate = upper_wall_velocity.x() / Config::cell_m;
  io::PaperTimeseriesWriter series(out / "timeseries.csv", {"stress_xz_contact_Pa", "stress_xz_magnetic_Pa", "stress_xz_drag_Pa",
                                                              "mean_moment_A_m2", "solver_iterations"},
                                   c.resume.empty() ? io::CsvWriter::Mode::truncate : io::CsvWriter::Mode::append);
  io::PvdCollection pvd;
  for (std::size_t k = 0; k < progress.frame_times_s.size(); ++k) {
    pvd.add(progress.frame_times_s[k], std::filesystem::path("snapshots") / io::frame_path("", k, ".vtp"));
  }
  std::uint64_t& frame = progress.frames;
  double& worst_overlap = progress.worst_overlap;
  auto record = [&](const Snapshot& s) {
    const auto a = analysis::analyse_snapshot(s);
    const auto walls = contact::PlaneWalls::force_on_walls_N(sim.template particle_states<1>());
    const auto m = s.particles.magnetic_moment();
    const StressXz stress = stress_xz(sim, s, flow, Config::viscosity_Pa_s, shear_rate);
    double mean_moment = 0.0;
    for (const Vec3& mi : m) mean_moment += mi.norm() / static_cast<double>(m.size());
    const auto row = io::PaperTimeseriesRow::from(a, s.time_s, analysis::wall_shear_stress_Pa(walls[1].x(), area),
                                                  analysis::wall_shear_stress_Pa(walls[0].x(), area), stress.total_Pa());
    const double extra[] = {stress.contact_Pa, stress.magnetic_Pa, stress.drag_Pa, mean_moment,
                            static_cast<double>(sim.forces().template get<5>().last_solve().iterations)};
    series.write(row, extra);
    io::write_extended_xyz(io::frame_path(snapshots, frame, ".xyz"), s, a.clusters);
    const auto vtp = io::frame_path(snapshots, frame, ".vtp");
    io::write_vtk_polydata(vtp, s, a.clusters);
    pvd.add(s.time_s, std::filesystem::path("snapshots") / vtp.filename());
    pvd.write(out / "frames.pvd");
    progress.frame_times_s.push_back(s.time_s);
    ++frame;
    worst_overlap = std::max(worst_overlap, a.max_overlap_rel);
  };

  std::fprintf(stderr, "%s: %d particles, J = %g T, %llu steps of %g s (critical dt %.3g s), output in %s\n",
               name(scene), Config::particles, c.polarization_T, static_cast<unsigned long long>(steps),
               c.time_step_s, sim.critical_time_step_s(), out.c_str());
  // A checkpoint after the snapshot of the same step, so that it counts that frame.
  const auto checkpoint_every = static_cast<std::uint64_t>(std::llround(c.checkpoint_interval_s / c.time_step_s));
  auto save = [&](const Snapshot& s) {
    if (checkpoint_every > 0 && s.step > 0 && s.step % checkpoint_every == 0) save_run(checkpoint, sim, scene, c, progress);
  };
  const std::uint64_t first_step = sim.step_count();
  if (first_step > 0) {
    std::fprintf(stderr, "%s: resuming %s at step %llu (t = %.6g s)\n", name(scene), c.resume.c_str(),
                 static_cast<unsigned long long>(first_step), sim.time_s());
  }
  const auto wall_start = std::chrono::steady_clock::now();
  try {
    sim.run(steps - std::min(steps, first_step), every(snapshot_every, record), save, Progress{steps, first_step});
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "\n%s: stopped: %s\n", name(scene), e.what());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::printf("%s: %llu steps in %.1f s (%.1f us/step); largest overlap %.1f%% of a diameter; %llu warnings\n",
              name(scene), static_cast<unsigned long long>(steps - std::min(steps, first_step)), wall,
              1e6 * wall / static_cast<double>(std::max<std::uint64_t>(1, steps - std::min(steps, first_step))),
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
  RunConfig config;
  if (const int status = parse(argc, argv, scene, config); status >= 0) return status;
  parallel::set_thread_count(config.threads);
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
