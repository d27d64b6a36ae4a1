#pragma once
// Shared helpers for the io tests: a temporary folder removed afterwards, whole-file reads, and
// a small particle set with every field distinct.
#include <mrfluid/core/domain.hpp>
#include <mrfluid/core/particles.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace io_test {

/// A fresh folder under the system's temporary directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::random_device seed;
    path_ = std::filesystem::temp_directory_path() /
            ("mrfluid-io-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
             std::to_string(seed()));
    std::filesystem::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  /// Names of the entries in the folder.
  [[nodiscard]] std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) names.push_back(e.path().filename().string());
    return names;
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

inline std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream s(text);
  while (std::getline(s, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

/// Five particles in the paper's cell with distinct radii, velocities and moments.
inline mrfluid::Particles sample_particles() {
  mrfluid::Particles p;
  for (int k = 0; k < 5; ++k) {
    mrfluid::ParticleSpec s;
    s.position_m = mrfluid::Vec3(1.1e-5 * (k + 1), 2.3e-5 + 1e-6 * k, 9.7e-5 - 1.3e-5 * k);
    s.velocity_m_s = mrfluid::Vec3(1e-3 * k, -2.5e-4 * k, 1.0 / 3.0 * 1e-3);
    s.radius_m = 5e-6 * (1.0 + 0.1 * k);
    s.density_kg_m3 = 7870.0;
    p.add(s);
    p.magnetic_moment()[static_cast<mrfluid::Index>(k)] = mrfluid::Vec3(1e-13 * k, -2e-14, 3.3e-12 + k * 1e-13);
  }
  return p;
}

inline mrfluid::Domain paper_box() {
  return mrfluid::Domain{mrfluid::Vec3::Zero(), mrfluid::Vec3::Constant(1e-4), {true, true, false}};
}

}  // namespace io_test
