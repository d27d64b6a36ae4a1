// Run manifest (JSON parsed back with an independent parser), the version header against
// CMakeLists.txt, and atomic checkpoints (round trip, the previous file surviving a failed
// write, clear errors for missing, foreign, truncated and corrupted files).
#include "io_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/contact/spring_dashpot_law.hpp>
#include <mrfluid/core/interaction.hpp>
#include <mrfluid/core/serialization.hpp>
#include <mrfluid/fluid/history_force.hpp>
#include <mrfluid/integrate/pair_store.hpp>
#include <mrfluid/magnetic/near_field_update_parameters.hpp>
#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/io/manifest.hpp>
#include <mrfluid/io/version.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>
#include <regex>
#include <string>
#include <vector>

#if __has_include(<nlohmann/json.hpp>)
#include <nlohmann/json.hpp>
#define MRFLUID_TEST_HAVE_JSON 1
#endif

using namespace io_test;
using mrfluid::Vec3;
namespace io = mrfluid::io;

TEST_CASE("version.hpp matches the project version in CMakeLists.txt") {
  const auto cmake = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "CMakeLists.txt";
  const std::string text = read_text(cmake);
  REQUIRE_MESSAGE(!text.empty(), "cannot read " << cmake);
  std::smatch m;
  REQUIRE(std::regex_search(text, m, std::regex(R"(project\s*\(\s*mrfluid\s+VERSION\s+([0-9]+\.[0-9]+\.[0-9]+))")));
  CHECK(m[1].str() == MRFLUID_VERSION);
  CHECK(mrfluid::library_version == m[1].str());
  CHECK(std::to_string(MRFLUID_VERSION_MAJOR) + "." + std::to_string(MRFLUID_VERSION_MINOR) + "." +
            std::to_string(MRFLUID_VERSION_PATCH) == MRFLUID_VERSION);
}

TEST_CASE("JSON string escaping follows RFC 8259") {
  CHECK(io::json_quote("plain") == "\"plain\"");
  CHECK(io::json_quote("a\"b\\c") == "\"a\\\"b\\\\c\"");
  CHECK(io::json_quote("line\nbreak\ttab\r") == "\"line\\nbreak\\ttab\\r\"");
  CHECK(io::json_quote(std::string("\x01\x1f", 2)) == "\"\\u0001\\u001f\"");
  CHECK(io::json_quote("\xc2\xb5m") == "\"\xc2\xb5m\"");  // UTF-8 passes through
}

TEST_CASE("run manifest: every parameter, seed, version and revision, parsed back") {
  TempDir dir;
  io::RunManifest manifest;
  manifest.seed(18446744073709551615ULL).source_revision("v0.1.0-3-g3f2c1e0-dirty");
  manifest.set("scene", "paper_chain_formation")
      .set("polarization_T", 0.3)
      .set("duration_s", 1e-2)
      .set("particles", 362)
      .set("steps", std::uint64_t{100000})
      .set("offset", -7)
      .set("shear", false)
      .set("domain_hi_m", Vec3(1e-4, 1e-4, 1e-4))
      .set("weights", std::vector<double>{0.25, 1.0 / 3.0})
      .set("undefined", std::numeric_limits<double>::quiet_NaN())
      .set("note \"quoted\"\n", std::string("tab\there \\ \x01 \xc2\xb5m"));
  CHECK_THROWS_WITH_AS(manifest.set("particles", 1), doctest::Contains("'particles'"), mrfluid::InvalidArgument);
  CHECK_THROWS_AS(manifest.set("", 1), mrfluid::InvalidArgument);
  manifest.write(dir / "manifest.json");
  const std::string text = read_text(dir / "manifest.json");
  CHECK(text == manifest.to_json());
#ifdef MRFLUID_TEST_HAVE_JSON
  const auto j = nlohmann::json::parse(text);  // an independent parser
  CHECK(j.at("format") == "mrfluid run manifest");
  CHECK(j.at("library") == "mrfluid");
  CHECK(j.at("library_version") == MRFLUID_VERSION);
  CHECK(j.at("source_revision") == "v0.1.0-3-g3f2c1e0-dirty");
  CHECK(j.at("seed").get<std::uint64_t>() == 18446744073709551615ULL);
  const auto& p = j.at("parameters");
  CHECK(p.size() == 11);
  CHECK(p.at("scene") == "paper_chain_formation");
  CHECK(p.at("polarization_T").get<double>() == 0.3);
  CHECK(p.at("duration_s").get<double>() == 1e-2);
  CHECK(p.at("particles").get<int>() == 362);
  CHECK(p.at("steps").get<std::uint64_t>() == 100000);
  CHECK(p.at("offset").get<int>() == -7);
  CHECK(p.at("shear") == false);
  CHECK(p.at("domain_hi_m") == nlohmann::json::array({1e-4, 1e-4, 1e-4}));
  CHECK(p.at("weights").at(1).get<double>() == 1.0 / 3.0);
  CHECK(p.at("undefined").is_null());
  CHECK(p.at("note \"quoted\"\n") == "tab\there \\ \x01 \xc2\xb5m");
  // Insertion order is kept in the text.
  CHECK(text.find("\"scene\"") < text.find("\"polarization_T\""));
  CHECK(text.find("\"polarization_T\"") < text.find("\"weights\""));
#else
  MESSAGE("nlohmann/json.hpp not found: checking the text only");
  CHECK(text.find("\"polarization_T\": 0.3") != std::string::npos);
#endif
  // Without seed and revision both are null; no parameters is an empty object.
  const std::string bare = io::RunManifest{}.to_json();
  CHECK(bare.find("\"seed\": null") != std::string::npos);
  CHECK(bare.find("\"source_revision\": null") != std::string::npos);
#ifdef MRFLUID_TEST_HAVE_JSON
  CHECK(nlohmann::json::parse(bare).at("parameters").empty());
#endif
}

TEST_CASE("checkpoint: an archive of particles written and read back bit for bit") {
  TempDir dir;
  const auto particles = sample_particles();
  mrfluid::OutArchive out;
  particles.save(out);
  out.write(std::uint64_t{42});
  io::write_checkpoint(dir / "state.ckpt", out);
  const io::CheckpointFile file = io::read_checkpoint(dir / "state.ckpt");
  CHECK(file.library_version == MRFLUID_VERSION);
  CHECK(file.payload == out.bytes());
  mrfluid::InArchive in(file.payload);
  mrfluid::Particles restored;
  restored.load(in);
  std::uint64_t tail = 0;
  in.read(tail);
  CHECK(tail == 42);
  CHECK(in.at_end());
  REQUIRE(restored.size() == particles.size());
  for (mrfluid::Index i = 0; i < particles.size(); ++i) {
    CHECK(restored.position()[i] == particles.position()[i]);
    CHECK(restored.magnetic_moment()[i] == particles.magnetic_moment()[i]);
    CHECK(restored.id()[i] == particles.id()[i]);
  }
  CHECK(dir.entries() == std::vector<std::string>{"state.ckpt"});  // no temporary file left
  // The header: magic, format version 1, version string, payload size.
  const std::string raw = read_text(dir / "state.ckpt");
  CHECK(raw.substr(0, 8) == "MRFLCKPT");
  CHECK(raw[8] == 1);
  CHECK(raw.size() == 8 + 4 + 4 + std::string(MRFLUID_VERSION).size() + 8 + 8 + out.bytes().size());
}

namespace {
/// The bytes a bitwise-serialized state writes when it is default-initialized in storage full
/// of `fill`: the members set by their initializers, the padding (if any) left as it was.
template <class T>
std::vector<std::byte> bytes_of_default_in(unsigned char fill) {
  alignas(T) unsigned char storage[sizeof(T)];
  std::fill(std::begin(storage), std::end(storage), fill);
  T* state = new (storage) T;  // default-initialization: padding bytes keep `fill`
  mrfluid::OutArchive out;
  out.write(*state);
  state->~T();
  return out.bytes();
}
template <class T>
void check_no_indeterminate_bytes(const char* name) {
  // The default states hold zeros (and a 1), never 0xAB or 0x5C: a byte that follows the storage's
  // old content is padding, which a checkpoint would write as it happened to be.
  const auto a = bytes_of_default_in<T>(0xAB);
  const auto b = bytes_of_default_in<T>(0x5C);
  INFO(name);
  CHECK(a.size() == sizeof(T));
  CHECK(a == b);
}
}  // namespace

TEST_CASE("checkpoint: the states written bitwise have no padding, so equal states give equal files") {
  check_no_indeterminate_bytes<mrfluid::contact::ContactHistory>("ContactHistory");
  check_no_indeterminate_bytes<mrfluid::contact::WallContacts>("WallContacts");
  check_no_indeterminate_bytes<mrfluid::PairRecord>("PairRecord");
  check_no_indeterminate_bytes<mrfluid::LinearDrag>("LinearDrag");
  check_no_indeterminate_bytes<mrfluid::magnetic::NearFieldPair>("NearFieldPair");
  check_no_indeterminate_bytes<mrfluid::fluid::BassetHistoryState<16, 24>>("BassetHistoryState");
}

TEST_CASE("checkpoint: the previous file survives a write that fails or is abandoned") {
  TempDir dir;
  const auto path = dir / "state.ckpt";
  const std::vector<std::byte> first{std::byte{1}, std::byte{2}, std::byte{3}};
  io::write_checkpoint(path, first);
  {
    // The protocol: bytes go to a temporary file beside the target; abandoning it (a crash or
    // an exception before commit) leaves the target untouched and removes the temporary file.
    io::AtomicFileWriter writer(path);
    CHECK(writer.temporary_path().parent_path() == path.parent_path());
    CHECK(std::filesystem::exists(writer.temporary_path()));
    writer.write(std::string(1000, 'x'));
    CHECK(io::read_checkpoint(path).payload == first);  // still the old one mid-write
  }
  CHECK(io::read_checkpoint(path).payload == first);
  CHECK(dir.entries() == std::vector<std::string>{"state.ckpt"});
  // A rename that fails (the target is a non-empty folder) is a FileError naming the path and
  // leaves no temporary file.
  std::filesystem::create_directories(dir / "blocked" / "inside");
  CHECK_THROWS_WITH_AS(io::write_checkpoint(dir / "blocked", first), doctest::Contains("blocked"), io::FileError);
  CHECK(std::filesystem::is_directory(dir / "blocked" / "inside"));
  CHECK(dir.entries().size() == 2);
  // A folder that does not exist: a FileError naming the path.
  CHECK_THROWS_WITH_AS(io::write_checkpoint(dir / "no_such_folder" / "state.ckpt", first),
                       doctest::Contains("no_such_folder"), io::FileError);
  // A successful rewrite replaces the content.
  const std::vector<std::byte> second{std::byte{9}};
  io::write_checkpoint(path, second);
  CHECK(io::read_checkpoint(path).payload == second);
}

TEST_CASE("checkpoint: missing, foreign, truncated and corrupted files are clear errors") {
  TempDir dir;
  CHECK_THROWS_WITH_AS((void)io::read_checkpoint(dir / "absent.ckpt"), doctest::Contains("cannot open"), io::FileError);
  { std::ofstream(dir / "foreign.ckpt") << "hello, this is not a checkpoint"; }
  CHECK_THROWS_WITH_AS((void)io::read_checkpoint(dir / "foreign.ckpt"), doctest::Contains("not an mrfluid checkpoint"),
                       io::FileError);
  std::vector<std::byte> payload(256);
  for (std::size_t k = 0; k < payload.size(); ++k) payload[k] = static_cast<std::byte>(k * 7);
  io::write_checkpoint(dir / "good.ckpt", payload);
  const std::string raw = read_text(dir / "good.ckpt");
  { std::ofstream(dir / "short.ckpt", std::ios::binary) << raw.substr(0, raw.size() - 10); }
  CHECK_THROWS_WITH_AS((void)io::read_checkpoint(dir / "short.ckpt"), doctest::Contains("truncated checkpoint"),
                       io::FileError);
  { std::ofstream(dir / "header_only.ckpt", std::ios::binary) << raw.substr(0, 14); }
  CHECK_THROWS_WITH_AS((void)io::read_checkpoint(dir / "header_only.ckpt"), doctest::Contains("truncated"), io::FileError);
  std::string flipped = raw;
  flipped[raw.size() - 100] = static_cast<char>(flipped[raw.size() - 100] ^ 0x10);
  { std::ofstream(dir / "flipped.ckpt", std::ios::binary) << flipped; }
  CHECK_THROWS_WITH_AS((void)io::read_checkpoint(dir / "flipped.ckpt"), doctest::Contains("corrupted checkpoint"),
                       io::FileError);
  std::string future = raw;
  future[8] = 2;
  { std::ofstream(dir / "future.ckpt", std::ios::binary) << future; }
  CHECK_THROWS_WITH_AS((void)io::read_checkpoint(dir / "future.ckpt"), doctest::Contains("format version 2"),
                       io::FileError);
  // FNV-1a reference values (Fowler-Noll-Vo test vectors): "" and "a".
  CHECK(io::fnv1a_64({}) == 0xcbf29ce484222325ULL);
  const std::byte a[1] = {std::byte{'a'}};
  CHECK(io::fnv1a_64(a) == 0xaf63dc4c8601ec8cULL);
}
