#pragma once
/// \file vtk.hpp
/// Snapshots as VTK XML PolyData (.vtp, ASCII) for ParaView, and a .pvd collection that gives
/// ParaView each frame's simulated time (docs/output_formats.md). One vertex per particle at its
/// wrapped position [m]; point data: id (Int64), radius [m], velocity [m/s], moment [A m^2]
/// (3 components each) and cluster (Int32, -1: none); field data TimeValue [s] and Step.
/// In ParaView: open the .pvd, apply a Glyph filter of type Sphere (its source has diameter 1)
/// scaled by the array radius with scale factor 2, and colour by cluster.

#include "mrfluid/analysis/clusters.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/integrate/observer.hpp"
#include "mrfluid/io/files.hpp"
#include "mrfluid/io/number_format.hpp"
#include "mrfluid/io/xyz.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mrfluid::io {

namespace detail {
inline void open_data_array(std::string& s, std::string_view type, std::string_view name, int components) {
  s += "        <DataArray type=\"";
  s += type;
  s += "\" Name=\"";
  s += name;
  s += "\" NumberOfComponents=\"";
  append_number(s, components);
  s += "\" format=\"ascii\">\n";
}
inline void close_data_array(std::string& s) { s += "\n        </DataArray>\n"; }
inline void append_vectors(std::string& s, std::span<const Vec3> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) s += '\n';
    append_number(s, values[i].x());
    s += ' ';
    append_number(s, values[i].y());
    s += ' ';
    append_number(s, values[i].z());
  }
}
template <class T>
void append_scalars(std::string& s, std::span<const T> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) s += ' ';
    append_number(s, values[i]);
  }
}
/// Escapes the five XML special characters of an attribute value.
inline std::string xml_escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}
}  // namespace detail

/// The .vtp text of one frame (cluster ids by storage index, or empty for -1 everywhere).
[[nodiscard]] inline std::string vtk_polydata(const Particles& particles,
                                              std::span<const std::int32_t> cluster_of_particle,
                                              const FrameInfo& frame) {
  detail::require_cluster_ids("vtk_polydata", cluster_of_particle, particles.size());
  const Index n = particles.size();
  std::string s;
  s.reserve(200 * (n + 4));
  s += "<?xml version=\"1.0\"?>\n"
       "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
       "  <PolyData>\n"
       "    <FieldData>\n"
       "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">";
  append_number(s, frame.time_s);
  s += "</DataArray>\n"
       "      <DataArray type=\"UInt64\" Name=\"Step\" NumberOfTuples=\"1\" format=\"ascii\">";
  append_number(s, frame.step);
  s += "</DataArray>\n    </FieldData>\n    <Piece NumberOfPoints=\"";
  append_number(s, n);
  s += "\" NumberOfVerts=\"";
  append_number(s, n);
  s += "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
       "      <PointData Scalars=\"cluster\" Vectors=\"velocity\">\n";
  detail::open_data_array(s, "Int64", "id", 1);
  detail::append_scalars(s, particles.id());
  detail::close_data_array(s);
  detail::open_data_array(s, "Float64", "radius", 1);
  detail::append_scalars(s, particles.radius());
  detail::close_data_array(s);
  detail::open_data_array(s, "Float64", "velocity", 3);
  detail::append_vectors(s, particles.velocity());
  detail::close_data_array(s);
  detail::open_data_array(s, "Float64", "moment", 3);
  detail::append_vectors(s, particles.magnetic_moment());
  detail::close_data_array(s);
  detail::open_data_array(s, "Int32", "cluster", 1);
  if (cluster_of_particle.empty()) {
    const std::vector<std::int32_t> none(n, -1);
    detail::append_scalars(s, std::span<const std::int32_t>(none));
  } else {
    detail::append_scalars(s, cluster_of_particle);
  }
  detail::close_data_array(s);
  s += "      </PointData>\n      <Points>\n";
  detail::open_data_array(s, "Float64", "position", 3);
  detail::append_vectors(s, particles.position());
  detail::close_data_array(s);
  s += "      </Points>\n      <Verts>\n";
  std::vector<std::int64_t> connectivity(n);
  std::vector<std::int64_t> offsets(n);
  for (Index i = 0; i < n; ++i) {
    connectivity[i] = static_cast<std::int64_t>(i);
    offsets[i] = static_cast<std::int64_t>(i + 1);
  }
  detail::open_data_array(s, "Int64", "connectivity", 1);
  detail::append_scalars(s, std::span<const std::int64_t>(connectivity));
  detail::close_data_array(s);
  detail::open_data_array(s, "Int64", "offsets", 1);
  detail::append_scalars(s, std::span<const std::int64_t>(offsets));
  detail::close_data_array(s);
  s += "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return s;
}

/// Writes one .vtp frame to `path` atomically.
inline void write_vtk_polydata(const std::filesystem::path& path, const Particles& particles,
                               std::span<const std::int32_t> cluster_of_particle,
                               const FrameInfo& frame) {
  write_file_atomically(path, vtk_polydata(particles, cluster_of_particle, frame));
}

/// Writes a Snapshot with its clusters as one .vtp frame to `path` atomically.
inline void write_vtk_polydata(const std::filesystem::path& path, const Snapshot& snapshot,
                               const analysis::Clusters& clusters) {
  write_vtk_polydata(path, snapshot.particles, clusters.cluster_of_particle,
                     FrameInfo{snapshot.time_s, snapshot.step});
}

/// A ParaView collection (.pvd) listing frames with their times. add() then write() after each
/// frame rewrites the whole (small) file atomically, so it is always complete.
class PvdCollection {
 public:
  /// Adds a frame: its time [s] and its file name relative to the .pvd file's folder.
  void add(double time_s, std::filesystem::path relative_file) {
    frames_.emplace_back(time_s, std::move(relative_file));
  }
  [[nodiscard]] std::size_t size() const noexcept { return frames_.size(); }

  [[nodiscard]] std::string text() const {
    std::string s =
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        "  <Collection>\n";
    for (const auto& [time, file] : frames_) {
      s += "    <DataSet timestep=\"";
      append_number(s, time);
      s += "\" group=\"\" part=\"0\" file=\"";
      s += detail::xml_escape(file.generic_string());
      s += "\"/>\n";
    }
    s += "  </Collection>\n</VTKFile>\n";
    return s;
  }
  void write(const std::filesystem::path& path) const { write_file_atomically(path, text()); }

 private:
  std::vector<std::pair<double, std::filesystem::path>> frames_;
};

}  // namespace mrfluid::io
