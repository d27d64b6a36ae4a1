#pragma once
// Checkpoints of the paper scenes (--checkpoint-interval, --resume): the Simulation's own
// save/load (integrate/simulation.hpp: particles, pair and wall histories, Verlet list, held slow
// forces and the magnetic solver's warm start, time) and what the program itself carries across
// a restart (frames written, their times, the worst overlap, the warning count), in one file
// written atomically (io/checkpoint.hpp: temporary file, then rename), so a kill mid-write leaves
// the previous checkpoint in place. The physics flags are stored too: a checkpoint resumes only
// with the same scene, seed and physics (--duration, --output and the intervals may change).
#include "paper_physics.hpp"

#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/io/files.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace paper {

using namespace mrfluid;

/// What the program carries across a restart, besides the Simulation.
struct RunProgress {
  std::uint64_t frames = 0;          ///< snapshots written so far
  std::vector<double> frame_times_s; ///< their times (for frames.pvd)
  double worst_overlap = 0.0;        ///< largest overlap / diameter seen at a snapshot
  std::uint64_t warnings = 0;        ///< warnings received so far
};

/// The values that must match for a checkpoint to continue a run, by flag name.
inline std::vector<std::pair<std::string, double>> physics_key(Scene scene, const Config& c) {
  return {{"scene", scene == Scene::chain_formation ? 0.0 : 1.0},
          {"--seed", static_cast<double>(c.seed)},
          {"--polarization", c.polarization_T},
          {"--time-step", c.time_step_s},
          {"--contact-stiffness", c.contact_stiffness_N_m},
          {"--magnetic-interval", static_cast<double>(c.magnetic_interval)},
          {"--near-field-reach", c.near_field_reach_m},
          {"--near-field-sweeps", static_cast<double>(c.near_field_sweeps)},
          {"--near-field-far-interval", static_cast<double>(far_field_interval(c))},
          {"--near-field-far-forces", far_forces(c) ? 1.0 : 0.0},
          {"--near-field-far-motion", far_motion(c) ? 1.0 : 0.0},
          {"--magnetic-extrapolation", c.magnetic_extrapolation ? 1.0 : 0.0},
          {"--overlap-warning", c.max_overlap_warning},
          {"--stop-on-runaway", c.stop_on_runaway ? 1.0 : 0.0},
          {"--wall-speed", scene == Scene::shear_flow ? c.wall_speed_m_s : 0.0},
          {"particles", static_cast<double>(Config::particles)}};
}

namespace detail {
inline void write_text(OutArchive& out, const std::string& text) {
  out.write(std::vector<char>(text.begin(), text.end()));
}
inline std::string read_text(InArchive& in) {
  std::vector<char> chars;
  in.read(chars);
  return {chars.begin(), chars.end()};
}
}  // namespace detail

/// Writes the run to `path` atomically (FileError naming the path on failure; the previous
/// checkpoint then stays as it was).
template <class Sim>
void save_run(const std::filesystem::path& path, const Sim& sim, Scene scene, const Config& c,
              const RunProgress& progress) {
  OutArchive out;
  const auto key = physics_key(scene, c);
  out.write(static_cast<std::uint64_t>(key.size()));
  for (const auto& [flag, value] : key) {
    detail::write_text(out, flag);
    out.write(value);
  }
  sim.save(out);
  out.write(progress.frames);
  out.write(progress.frame_times_s);
  out.write(progress.worst_overlap);
  out.write(progress.warnings);
  io::write_checkpoint(path, out);
}

/// Restores a run saved by save_run into `sim` (built from the same flags). FileError when the
/// file is not a sound checkpoint; InvalidArgument naming --resume and the first flag whose value
/// differs from the one the checkpoint was written with.
/// Reads the physics values at the start of a checkpoint's payload and checks them against `c`.
inline void check_physics_key(InArchive& in, const std::filesystem::path& path, Scene scene, const Config& c) {
  std::uint64_t n = 0;
  in.read(n);
  const auto key = physics_key(scene, c);
  if (n != key.size()) {
    throw InvalidArgument("--resume", path.string(),
                          "a checkpoint of this program (it stores " + std::to_string(n) +
                              " physics values, this program " + std::to_string(key.size()) + ")");
  }
  for (const auto& [flag, value] : key) {
    const std::string saved_flag = detail::read_text(in);
    double saved = 0.0;
    in.read(saved);
    if (saved_flag != flag || saved != value) {
      throw InvalidArgument("--resume", path.string(),
                            "a checkpoint written with the same " + flag + " (it has " +
                                (saved_flag == flag ? mrfluid::detail::format_value(saved) : "'" + saved_flag + "'") +
                                ", this run " + mrfluid::detail::format_value(value) + ")");
    }
  }
}

/// Checks, before anything is built or written, that `path` is a checkpoint this run can resume.
inline void check_resumable(const std::filesystem::path& path, Scene scene, const Config& c) {
  const io::CheckpointFile file = io::read_checkpoint(path);
  InArchive in(file.payload);
  check_physics_key(in, path, scene, c);
}

template <class Sim>
RunProgress load_run(const std::filesystem::path& path, Sim& sim, Scene scene, const Config& c) {
  const io::CheckpointFile file = io::read_checkpoint(path);
  InArchive in(file.payload);
  check_physics_key(in, path, scene, c);
  sim.load(in);
  RunProgress progress;
  in.read(progress.frames);
  in.read(progress.frame_times_s);
  in.read(progress.worst_overlap);
  in.read(progress.warnings);
  if (!in.at_end()) {
    throw InvalidArgument("--resume", path.string(), "a checkpoint of this program's layout (trailing bytes)");
  }
  return progress;
}

/// Keeps the header and the first `rows` rows of a CSV file (rows a killed run wrote after its
/// last checkpoint go; they are written again, identically, as the resumed run reaches them).
inline void keep_csv_rows(const std::filesystem::path& path, std::uint64_t rows) {
  std::string content;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw io::FileError(path, "cannot read the time series to resume");
    content.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::size_t end = 0;
  for (std::uint64_t line = 0; line <= rows; ++line) {  // the header, then `rows` rows
    const std::size_t next = content.find('\n', end);
    if (next == std::string::npos) {
      throw io::FileError(path, "the time series is shorter than its checkpoint",
                          std::to_string(line) + " complete lines, expected " + std::to_string(rows + 1));
    }
    end = next + 1;
  }
  io::write_file_atomically(path, std::string_view(content).substr(0, end));
}

}  // namespace paper
