// Bad flags and scene-file keys of the paper programs (issue 6's flags, issue 8): each bad value
// (negative, zero, NaN, infinity, text where a number belongs, a fraction where an integer
// belongs, an unknown flag or key, an unwritable output folder, a checkpoint of another run) is
// exit status 2 with one line naming the flag, the value and the valid range, and nothing is
// written. Calls the programs' own parsing (examples/paper_scene.hpp), the code path of main().
#include <doctest/doctest.h>

#include "../io/io_test_support.hpp"

#include "../../examples/paper_scene.hpp"

#include <fstream>
#include <string>
#include <vector>

namespace {

struct Outcome {
  int status;
  std::string message;
  paper::RunConfig config;
};

Outcome parse(paper::Scene scene, std::vector<std::string> args) {
  args.insert(args.begin(), "paper_test");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  paper::RunConfig c;
  paper::ParseOutcome o = paper::parse_arguments(static_cast<int>(argv.size()), argv.data(), scene, c);
  if (o.status < 0) o = paper::prepare_output(scene, c);
  return {o.status, o.message, c};
}

struct BadFlag {
  std::vector<std::string> args;
  std::vector<std::string> message_contains;  ///< the flag, the value, the range
};

void check_bad_flags(paper::Scene scene, const std::vector<BadFlag>& table) {
  for (const auto& row : table) {
    std::string joined;
    for (const auto& a : row.args) joined += a + " ";
    CAPTURE(joined);
    const Outcome o = parse(scene, row.args);
    CAPTURE(o.message);
    CHECK(o.status == 2);
    CHECK(o.message.find('\n') == std::string::npos);  // one line
    CHECK(o.message.rfind(paper::name(scene), 0) == 0);
    for (const auto& part : row.message_contains) CHECK(o.message.find(part) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("paper flags: every bad value is exit status 2 with a line naming flag, value and range") {
  io_test::TempDir dir;
  const std::string out = (dir / "never").string();
  auto with_output = [&](std::vector<std::string> args) {
    args.push_back("--output");
    args.push_back(out);
    return args;
  };
  const std::vector<BadFlag> table{
      {with_output({"--duration", "-1"}), {"--duration", "-1", "> 0"}},
      {with_output({"--duration", "0"}), {"--duration", "0", "> 0"}},
      {with_output({"--duration", "nan"}), {"--duration", "'nan'", "expected a number"}},
      {with_output({"--duration", "inf"}), {"--duration", "'inf'", "expected a number"}},
      {with_output({"--duration", "ten"}), {"--duration", "'ten'", "expected a number"}},
      {with_output({"--duration", "1e-3x"}), {"--duration", "'1e-3x'", "expected a number"}},
      {{"--output", out, "--duration"}, {"--duration", "missing"}},
      {with_output({"--polarization", "-0.1"}), {"--polarization", "-0.1", ">= 0 and <= 2"}},
      {with_output({"--polarization", "5"}), {"--polarization", "5", ">= 0 and <= 2"}},
      {with_output({"--seed", "-1"}), {"--seed", "'-1'", "a whole number >= 0"}},
      {with_output({"--seed", "2.5"}), {"--seed", "'2.5'", "a whole number >= 0"}},
      {with_output({"--seed", "one"}), {"--seed", "'one'", "a whole number"}},
      {with_output({"--snapshot-interval", "0"}), {"--snapshot-interval", "0", "> 0"}},
      {with_output({"--snapshot-interval", "1", "--duration", "0.5"}), {"--snapshot-interval", "1", "<= --duration (0.5)"}},
      {with_output({"--threads", "0"}), {"--threads", "0", ">= 1 and <= 1024"}},
      {with_output({"--threads", "2.5"}), {"--threads", "'2.5'", "a whole number >= 1"}},
      {with_output({"--magnetic-interval", "0"}), {"--magnetic-interval", "0", ">= 1"}},
      {with_output({"--near-field-reach", "-1"}), {"--near-field-reach", "-1", ">= 0 and <= 0.0001"}},
      {with_output({"--near-field-reach", "1"}), {"--near-field-reach", "1", ">= 0 and <= 0.0001"}},
      {with_output({"--near-field-sweeps", "17"}), {"--near-field-sweeps", "17", ">= 0 and <= 16"}},
      {with_output({"--near-field-sweeps", "2.5"}), {"--near-field-sweeps", "'2.5'", "a whole number >= 0"}},
      {with_output({"--near-field-far-interval", "-8"}), {"--near-field-far-interval", "'-8'", "-1 (automatic) or a whole number >= 0"}},
      {with_output({"--magnetic-extrapolation=maybe"}), {"--magnetic-extrapolation", "maybe", "true or false"}},
      {with_output({"--contact-stiffness", "-3"}), {"--contact-stiffness", "-3", "> 0"}},
      {with_output({"--contact-stiffness", "NaN"}), {"--contact-stiffness", "'NaN'", "expected a number"}},
      {with_output({"--time-step", "0"}), {"--time-step", "0", "> 0"}},
      {with_output({"--time-step", "1e-3"}), {"--time-step", "0.001", "<= --snapshot-interval (0.0001)"}},
      {with_output({"--overlap-warning", "0"}), {"--overlap-warning", "0", "> 0 and <= 1"}},
      {with_output({"--overlap-warning", "1.5"}), {"--overlap-warning", "1.5", "> 0 and <= 1"}},
      {with_output({"--checkpoint-interval", "-1"}), {"--checkpoint-interval", "-1", ">= 0"}},
      {with_output({"--checkpoint-interval", "1e-9"}), {"--checkpoint-interval", "1e-09", ">= --time-step"}},
      {with_output({"--no-such-flag", "3"}), {"--no-such-flag", "unknown flag"}},
      {with_output({"stray"}), {"stray", "unknown flag or stray value"}},
      {with_output({"--resume", (dir / "absent.mrfl").string()}), {"--resume", "absent.mrfl", "cannot open"}},
      {{"--output", "/proc/mrfluid-cannot-create"}, {"--output", "/proc/mrfluid-cannot-create", "cannot create"}},
  };
  check_bad_flags(paper::Scene::chain_formation, table);
  check_bad_flags(paper::Scene::shear_flow, {{with_output({"--wall-speed", "nan"}), {"--wall-speed", "'nan'"}},
                                             {with_output({"--wall-speed", "1000"}), {"--wall-speed", "1000", "<= 100"}}});
  // --wall-speed belongs to the shear scene only.
  check_bad_flags(paper::Scene::chain_formation, {{with_output({"--wall-speed", "0.1"}), {"--wall-speed"}}});
  // Nothing was written: the output folder of the bad runs was never created.
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("paper flags: an output path that is a file, and good flags that are taken as given") {
  io_test::TempDir dir;
  { std::ofstream(dir / "a_file") << "x"; }
  const Outcome file = parse(paper::Scene::chain_formation, {"--output", (dir / "a_file").string()});
  CHECK(file.status == 2);
  CHECK(file.message.find("--output") != std::string::npos);
  CHECK(file.message.find("not a folder") != std::string::npos);
  const Outcome good = parse(paper::Scene::shear_flow, {"--output", (dir / "ok").string(), "--duration", "2e-3", "--seed",
                                                        "18446744073709551615", "--wall-speed", "-0.05", "--threads", "4"});
  CHECK(good.status == -1);
  CHECK(good.config.duration_s == 2e-3);
  CHECK(good.config.seed == 18446744073709551615ULL);
  CHECK(good.config.wall_speed_m_s == -0.05);
  CHECK(good.config.threads == 4);
  CHECK(good.config.magnetic_extrapolation);  // the default
  const Outcome held = parse(paper::Scene::chain_formation, {"--output", (dir / "ok").string(), "--no-magnetic-extrapolation"});
  CHECK(held.status == -1);
  CHECK_FALSE(held.config.magnetic_extrapolation);
  CHECK(good.config.near_field_far_motion);  // the default
  CHECK(good.config.near_field_far_forces);
  CHECK(paper::far_forces(good.config));
  const Outcome no_forces = parse(paper::Scene::chain_formation, {"--output", (dir / "ok").string(), "--no-near-field-far-forces"});
  CHECK(no_forces.status == -1);
  CHECK_FALSE(no_forces.config.near_field_far_forces);
  CHECK_FALSE(paper::far_forces(no_forces.config));
  const Outcome no_motion = parse(paper::Scene::chain_formation, {"--output", (dir / "ok").string(), "--no-near-field-far-motion"});
  CHECK(no_motion.status == -1);
  CHECK_FALSE(no_motion.config.near_field_far_motion);
  CHECK(paper::far_motion(good.config));
  paper::Config no_far = good.config;
  no_far.near_field_far_interval = 0;
  CHECK_FALSE(paper::far_motion(no_far));  // only with the far field
  CHECK_FALSE(paper::far_forces(no_far));
  paper::Config short_interval = good.config;
  short_interval.magnetic_interval = 20;
  CHECK_FALSE(paper::far_motion(short_interval));  // and from K = 40 on
  CHECK(std::filesystem::is_directory(dir / "ok"));
  CHECK(dir.entries().size() == 2);  // a_file and ok; the write probe is gone
  const Outcome help = parse(paper::Scene::chain_formation, {"--help"});
  CHECK(help.status == 0);
  CHECK(help.message.find("--checkpoint-interval") != std::string::npos);
}

TEST_CASE("paper scene file: bad values and unknown keys are named; a good file sets the flags") {
  io_test::TempDir dir;
  auto scene_file = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string out = (dir / "never").string();
  const std::vector<BadFlag> table{
      {{"--scene", scene_file("text.toml", "duration = \"ten\"\n"), "--output", out}, {"--duration", "'ten'", "expected a number"}},
      {{"--scene", scene_file("negative.toml", "duration = -1e-3\n"), "--output", out}, {"--duration", "-1e-3", "> 0"}},
      {{"--scene", scene_file("nan.toml", "polarization = nan\n"), "--output", out}, {"--polarization", "'nan'"}},
      {{"--scene", scene_file("fraction.toml", "seed = 1.5\n"), "--output", out}, {"--seed", "'1.5'", "a whole number"}},
      {{"--scene", scene_file("unknown.toml", "viscosity = 0.02\n"), "--output", out},
       {"--scene", "unknown key 'viscosity'", "valid keys"}},
      {{"--scene", scene_file("section.toml", "[physics]\nduration = 1e-3\n"), "--output", out},
       {"--scene", "unknown section '[physics]'"}},
      {{"--scene", (dir / "absent.toml").string(), "--output", out}, {"--scene", "absent.toml", "not readable"}},
  };
  check_bad_flags(paper::Scene::chain_formation, table);
  CHECK_FALSE(std::filesystem::exists(out));
  const std::string good = scene_file("good.toml",
                                      "# a scene\npolarization = 0.5\nduration = 2e-3\nseed = 7\n"
                                      "contact-stiffness = 300\ntime-step = 1e-8\nmagnetic-extrapolation = false\n");
  const Outcome o = parse(paper::Scene::chain_formation, {"--scene", good, "--output", (dir / "run").string()});
  CHECK(o.status == -1);
  CHECK(o.config.polarization_T == 0.5);
  CHECK(o.config.duration_s == 2e-3);
  CHECK(o.config.seed == 7);
  CHECK(o.config.contact_stiffness_N_m == 300.0);
  CHECK(o.config.time_step_s == 1e-8);
  CHECK_FALSE(o.config.magnetic_extrapolation);
  // A flag given on the command line wins over the file.
  CHECK(parse(paper::Scene::chain_formation, {"--scene", good, "--seed", "9", "--output", (dir / "run").string()}).config.seed == 9);
}
