// libFuzzer target: the paper programs' scene file (CLI11's TOML/INI config reading, exactly as
// `paper_chain_formation --scene <file>` and `paper_shear_flow --scene <file>` parse it, through
// examples/paper_scene.hpp's parse_arguments). Whatever the bytes, parsing must return (no crash,
// no sanitizer report, no exception escaping), a refusal must be exit status 2 with one line,
// and an accepted file must give a configuration whose every value is in its valid range.
//
//   cmake -S . -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ && cmake --build build/fuzz --target fuzz_scene_file
//   build/fuzz/tests/fuzz/fuzz_scene_file -max_total_time=30 tests/fuzz/corpus
#include "../../examples/paper_scene.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <unistd.h>

namespace {

void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "fuzz_scene_file: accepted configuration violates: %s\n", what);
    std::abort();
  }
}

void check_accepted(const paper::RunConfig& c, paper::Scene scene) {
  require(std::isfinite(c.polarization_T) && c.polarization_T >= 0 && c.polarization_T <= 2, "polarization in [0, 2]");
  require(std::isfinite(c.duration_s) && c.duration_s > 0, "duration > 0");
  require(std::isfinite(c.snapshot_interval_s) && c.snapshot_interval_s > 0 && c.snapshot_interval_s <= c.duration_s,
          "0 < snapshot interval <= duration");
  require(std::isfinite(c.time_step_s) && c.time_step_s > 0 && c.time_step_s <= c.snapshot_interval_s,
          "0 < time step <= snapshot interval");
  require(std::isfinite(c.contact_stiffness_N_m) && c.contact_stiffness_N_m > 0, "stiffness > 0");
  require(c.threads >= 1 && c.threads <= 1024, "threads in [1, 1024]");
  require(c.magnetic_interval >= 1, "magnetic interval >= 1");
  require(std::isfinite(c.near_field_reach_m) && c.near_field_reach_m >= 0 && c.near_field_reach_m <= paper::Config::cell_m,
          "near-field reach in [0, cell]");
  require(c.near_field_sweeps >= 0 && c.near_field_sweeps <= 16, "near-field sweeps in [0, 16]");
  require(c.near_field_far_interval >= -1 && c.near_field_far_interval <= 1000000, "near-field far interval in [-1, 1e6]");
  require(std::isfinite(c.max_overlap_warning) && c.max_overlap_warning > 0 && c.max_overlap_warning <= 1,
          "overlap warning in (0, 1]");
  require(std::isfinite(c.checkpoint_interval_s) && c.checkpoint_interval_s >= 0, "checkpoint interval >= 0");
  require(scene == paper::Scene::chain_formation || (std::isfinite(c.wall_speed_m_s) && std::abs(c.wall_speed_m_s) <= 100),
          "wall speed in [-100, 100]");
  require(!c.output.empty(), "an output folder");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/mrfluid-fuzz-scene-" + std::to_string(::getpid()) + ".toml";
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  for (const paper::Scene scene : {paper::Scene::chain_formation, paper::Scene::shear_flow}) {
    paper::RunConfig c;
    const char* argv[] = {"fuzz_scene_file", "--scene", path.c_str()};
    const paper::ParseOutcome o = paper::parse_arguments(3, argv, scene, c);
    if (o.status == -1) {
      check_accepted(c, scene);
    } else {
      require(o.status == 2, "a refusal is exit status 2");
      require(o.message.find('\n') == std::string::npos, "a refusal is one line");
      require(o.message.rfind(paper::name(scene), 0) == 0, "a refusal names the program");
    }
  }
  return 0;
}
