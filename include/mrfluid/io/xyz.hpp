#pragma once
/// \file xyz.hpp
/// Snapshots in extended XYZ, readable by OVITO (and ASE-style readers): line 1 the number of
/// particles, line 2 the frame's key=value pairs, then one line per particle (docs/output_formats.md):
///
///   362
///   Lattice="1e-04 0 0 0 1e-04 0 0 0 1e-04" Origin="0 0 0" pbc="T T F" Properties=id:I:1:radius:R:1:pos:R:3:velo:R:3:moment:R:3:cluster:I:1 Time=0.001 Step=10000 units="length:m velocity:m/s moment:A*m^2 time:s"
///   0 5e-06 1.2e-05 3.4e-05 5e-06 0 0 0 0 0 1.5e-10 3
///
/// Lattice: the three cell vectors [m] (rows of a diagonal matrix with the box lengths); Origin:
/// the lower corner [m]; pbc: the domain's periodic flags; columns: permanent id, radius [m],
/// wrapped position [m], velocity [m/s], magnetic moment [A m^2], cluster id (-1: none). SI
/// units throughout; numbers are shortest round-trip decimals.

#include "mrfluid/analysis/clusters.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/integrate/observer.hpp"
#include "mrfluid/io/files.hpp"
#include "mrfluid/io/number_format.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace mrfluid::io {

/// When a frame was taken.
struct FrameInfo {
  double time_s = 0.0;      ///< simulated time [s]
  std::uint64_t step = 0;   ///< steps completed
};

namespace detail {
inline void append_vector(std::string& out, const Vec3& v) {
  for (int k = 0; k < 3; ++k) {
    out += ' ';
    append_number(out, v[k]);
  }
}
/// Throws InvalidArgument unless `cluster` is empty (no clusters) or has one entry per particle.
inline void require_cluster_ids(const char* who, std::span<const std::int32_t> cluster, Index n) {
  if (!cluster.empty() && cluster.size() != n) {
    throw InvalidArgument(std::string(who) + " cluster_of_particle.size()", std::to_string(cluster.size()),
                          "0 (no cluster ids) or the number of particles, " + std::to_string(n));
  }
}
}  // namespace detail

/// The extended XYZ text of one frame. `cluster_of_particle` by storage index (e.g.
/// analysis::Clusters::cluster_of_particle), or empty to write -1 for every particle.
[[nodiscard]] inline std::string extended_xyz(const Particles& particles, const Domain& domain,
                                              std::span<const std::int32_t> cluster_of_particle,
                                              const FrameInfo& frame) {
  detail::require_cluster_ids("extended_xyz", cluster_of_particle, particles.size());
  std::string s;
  s.reserve(160 * (particles.size() + 2));
  append_number(s, particles.size());
  s += "\nLattice=\"";
  const Vec3& length = domain.length();
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      if (row + col > 0) s += ' ';
      append_number(s, row == col ? length[row] : 0.0);
    }
  }
  s += "\" Origin=\"";
  for (int k = 0; k < 3; ++k) {
    if (k > 0) s += ' ';
    append_number(s, domain.lo()[k]);
  }
  s += "\" pbc=\"";
  for (int k = 0; k < 3; ++k) {
    if (k > 0) s += ' ';
    s += domain.periodic(k) ? 'T' : 'F';
  }
  s += "\" Properties=id:I:1:radius:R:1:pos:R:3:velo:R:3:moment:R:3:cluster:I:1 Time=";
  append_number(s, frame.time_s);
  s += " Step=";
  append_number(s, frame.step);
  s += " units=\"length:m velocity:m/s moment:A*m^2 time:s\"\n";
  const auto id = particles.id();
  const auto r = particles.radius();
  const auto x = particles.position();
  const auto v = particles.velocity();
  const auto m = particles.magnetic_moment();
  for (Index i = 0; i < particles.size(); ++i) {
    append_number(s, id[i]);
    s += ' ';
    append_number(s, r[i]);
    detail::append_vector(s, x[i]);
    detail::append_vector(s, v[i]);
    detail::append_vector(s, m[i]);
    s += ' ';
    append_number(s, cluster_of_particle.empty() ? std::int32_t{-1} : cluster_of_particle[i]);
    s += '\n';
  }
  return s;
}

/// Writes one frame to `path` atomically (FileError naming the path if it cannot).
inline void write_extended_xyz(const std::filesystem::path& path, const Particles& particles,
                               const Domain& domain,
                               std::span<const std::int32_t> cluster_of_particle,
                               const FrameInfo& frame) {
  write_file_atomically(path, extended_xyz(particles, domain, cluster_of_particle, frame));
}

/// Writes a Snapshot with its clusters to `path` atomically.
inline void write_extended_xyz(const std::filesystem::path& path, const Snapshot& snapshot,
                               const analysis::Clusters& clusters) {
  write_extended_xyz(path, snapshot.particles, snapshot.domain, clusters.cluster_of_particle,
                     FrameInfo{snapshot.time_s, snapshot.step});
}

}  // namespace mrfluid::io
