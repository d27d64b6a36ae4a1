// CSV time series, the paper's timeseries columns, extended XYZ and VTK frames: written to a
// temporary folder, parsed back here and compared field by field.
#include "io_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/io/csv.hpp>
#include <mrfluid/io/files.hpp>
#include <mrfluid/io/timeseries.hpp>
#include <mrfluid/io/vtk.hpp>
#include <mrfluid/io/xyz.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <vector>

using namespace io_test;
using mrfluid::Index;
using mrfluid::Vec3;
namespace io = mrfluid::io;

namespace {
double number(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  REQUIRE_MESSAGE(end == s.c_str() + s.size(), "not a number: '" << s << "'");
  return v;
}
std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream s(line);
  for (std::string x; s >> x;) w.push_back(x);
  return w;
}
/// key=value pairs of an extended XYZ comment line; values may be double-quoted.
std::map<std::string, std::string> key_values(const std::string& line) {
  std::map<std::string, std::string> kv;
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && line[k] == ' ') ++k;
    const std::size_t eq = line.find('=', k);
    if (eq == std::string::npos) break;
    const std::string key = line.substr(k, eq - k);
    std::size_t end;
    std::string value;
    if (line[eq + 1] == '"') {
      end = line.find('"', eq + 2);
      value = line.substr(eq + 2, end - eq - 2);
      ++end;
    } else {
      end = line.find(' ', eq + 1);
      if (end == std::string::npos) end = line.size();
      value = line.substr(eq + 1, end - eq - 1);
    }
    kv[key] = value;
    k = end;
  }
  return kv;
}
}  // namespace

TEST_CASE("CSV: header, rows of shortest round-trip numbers, nan, and bad input") {
  TempDir dir;
  const auto path = dir / "series.csv";
  {
    io::CsvWriter csv(path, {"time_s", "value", "count"});
    csv.write_row({0.0, 1.0 / 3.0, 3.0});
    csv.write_row({1e-7, std::numeric_limits<double>::quiet_NaN(), -2.0});
    CHECK(csv.rows_written() == 2);
    CHECK_THROWS_WITH_AS(csv.write_row({1.0, 2.0}), doctest::Contains("the number of columns, 3"),
                         mrfluid::InvalidArgument);
  }
  const auto lines = lines_of(read_text(path));
  REQUIRE(lines.size() == 3);
  CHECK(lines[0] == "time_s,value,count");
  const auto row1 = split(lines[1], ',');
  REQUIRE(row1.size() == 3);
  CHECK(number(row1[0]) == 0.0);
  CHECK(number(row1[1]) == 1.0 / 3.0);  // exact round trip
  CHECK(row1[2] == "3");
  const auto row2 = split(lines[2], ',');
  CHECK(number(row2[0]) == 1e-7);
  CHECK(std::isnan(number(row2[1])));
  CHECK(number(row2[2]) == -2.0);
  CHECK_THROWS_AS(io::CsvWriter(dir / "a.csv", {"a", "b,c"}), mrfluid::InvalidArgument);
  CHECK_THROWS_AS(io::CsvWriter(dir / "a.csv", {"a", "a"}), mrfluid::InvalidArgument);
  CHECK_THROWS_AS(io::CsvWriter(dir / "a.csv", {}), mrfluid::InvalidArgument);
  CHECK_THROWS_WITH_AS(io::CsvWriter(dir / "missing" / "a.csv", {"a"}), doctest::Contains("missing"), io::FileError);
}

TEST_CASE("CSV append: continues a file with the same header, cuts a partial row, refuses other columns") {
  TempDir dir;
  const auto path = dir / "series.csv";
  { io::CsvWriter(path, {"t", "x"}).write_row({1.0, 2.0}); }
  {
    std::ofstream crash(path, std::ios::app);
    crash << "2,5";  // a row cut short by a crash
  }
  { io::CsvWriter(path, {"t", "x"}, io::CsvWriter::Mode::append).write_row({3.0, 4.0}); }
  CHECK(read_text(path) == "t,x\n1,2\n3,4\n");
  CHECK_THROWS_WITH_AS(io::CsvWriter(path, {"t", "y"}, io::CsvWriter::Mode::append),
                       doctest::Contains("found 't,x', expected 't,y'"), io::FileError);
  // Appending to a file that does not exist yet starts it with the header.
  { io::CsvWriter(dir / "new.csv", {"t"}, io::CsvWriter::Mode::append).write_row({1.5}); }
  CHECK(read_text(dir / "new.csv") == "t\n1.5\n");
}

TEST_CASE("paper timeseries: exactly the issue's columns first, then extras, values in order") {
  const std::vector<std::string> expected{
      "time_s", "n_clusters", "mean_cluster_size", "mean_speed_m_s", "z_alignment", "tilt_deg",
      "spanning_clusters", "wall_shear_stress_Pa", "lower_wall_shear_stress_Pa", "stress_xz_Pa",
      "max_overlap_rel"};
  TempDir dir;
  const auto path = dir / "timeseries.csv";
  mrfluid::analysis::SnapshotAnalysis a;
  a.clusters.cluster_sizes = {3, 4};
  a.clusters.cluster_of_particle = {0, 0, 0, 1, 1, 1, 1, -1};
  a.mean_speed_m_s = 1.25e-3;
  a.orientation.z_alignment = 0.875;
  a.orientation.tilt_deg = std::numeric_limits<double>::quiet_NaN();
  a.spanning_clusters = 1;
  a.max_overlap_rel = 0.0625;
  {
    io::PaperTimeseriesWriter writer(path, {"kinetic_J"});
    writer.write(io::PaperTimeseriesRow::from(a, 5e-3, -12.5, 11.0, 20.5), std::vector<double>{1e-15});
    CHECK_THROWS_AS(writer.write(io::PaperTimeseriesRow{}), mrfluid::InvalidArgument);  // extra missing
  }
  const auto lines = lines_of(read_text(path));
  REQUIRE(lines.size() == 2);
  auto header = split(lines[0], ',');
  REQUIRE(header.size() == 12);
  CHECK(std::vector<std::string>(header.begin(), header.begin() + 11) == expected);
  CHECK(header[11] == "kinetic_J");
  const auto v = split(lines[1], ',');
  REQUIRE(v.size() == 12);
  const std::vector<double> want{5e-3, 2, 3.5, 1.25e-3, 0.875, 0, 1, -12.5, 11.0, 20.5, 0.0625, 1e-15};
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k == 5) {
      CHECK(v[k] == "nan");
    } else {
      CHECK(number(v[k]) == want[k]);
    }
  }
}

TEST_CASE("extended XYZ: count, Lattice, Origin, pbc, Properties, Time, units and every field") {
  TempDir dir;
  const auto p = sample_particles();
  const auto domain = paper_box();
  const std::vector<std::int32_t> cluster{0, 0, -1, 1, 1};
  const auto path = io::frame_path(dir.path() / "snapshots", 12, ".xyz");
  CHECK(path.filename() == "frame_000012.xyz");
  CHECK(io::frame_path(dir.path(), 1234567, ".vtp").filename() == "frame_1234567.vtp");
  io::ensure_writable_directory(dir.path() / "snapshots");
  io::write_extended_xyz(path, p, domain, cluster, io::FrameInfo{1.5e-3, 15000});
  const auto lines = lines_of(read_text(path));
  REQUIRE(lines.size() == 2 + p.size());
  CHECK(lines[0] == "5");
  const auto kv = key_values(lines[1]);
  CHECK(kv.at("Properties") == "id:I:1:radius:R:1:pos:R:3:velo:R:3:moment:R:3:cluster:I:1");
  CHECK(kv.at("pbc") == "T T F");
  const auto lattice = words(kv.at("Lattice"));
  REQUIRE(lattice.size() == 9);
  for (int k = 0; k < 9; ++k) CHECK(number(lattice[static_cast<std::size_t>(k)]) == (k % 4 == 0 ? 1e-4 : 0.0));
  for (const auto& w : words(kv.at("Origin"))) CHECK(number(w) == 0.0);
  CHECK(number(kv.at("Time")) == 1.5e-3);
  CHECK(kv.at("Step") == "15000");
  CHECK(kv.at("units") == "length:m velocity:m/s moment:A*m^2 time:s");
  for (Index i = 0; i < p.size(); ++i) {
    const auto w = words(lines[2 + i]);
    REQUIRE(w.size() == 12);
    CHECK(std::stoll(w[0]) == p.id()[i]);
    CHECK(number(w[1]) == p.radius()[i]);
    for (int k = 0; k < 3; ++k) {
      const auto c = static_cast<std::size_t>(k);
      CHECK(number(w[2 + c]) == p.position()[i][k]);
      CHECK(number(w[5 + c]) == p.velocity()[i][k]);
      CHECK(number(w[8 + c]) == p.magnetic_moment()[i][k]);
    }
    CHECK(std::stoi(w[11]) == cluster[i]);
  }
  // No cluster ids: -1 everywhere; a wrong-sized list is refused.
  const auto none = lines_of(io::extended_xyz(p, domain, {}, io::FrameInfo{}));
  for (Index i = 0; i < p.size(); ++i) CHECK(words(none[2 + i]).back() == "-1");
  CHECK_THROWS_AS((void)io::extended_xyz(p, domain, std::vector<std::int32_t>{0}, io::FrameInfo{}),
                  mrfluid::InvalidArgument);
  // The pbc flags follow the domain.
  const mrfluid::Domain closed{Vec3::Zero(), Vec3(1e-4, 2e-4, 3e-4), {false, true, false}};
  const auto kv2 = key_values(lines_of(io::extended_xyz(p, closed, {}, io::FrameInfo{}))[1]);
  CHECK(kv2.at("pbc") == "F T F");
  CHECK(number(words(kv2.at("Lattice"))[8]) == 3e-4);
  CHECK(dir.entries() == std::vector<std::string>{"snapshots"});  // nothing else left behind
}

namespace {
/// The whitespace-separated content of the DataArray named `name` in a VTK XML text.
std::vector<std::string> data_array(const std::string& xml, const std::string& name, int& components) {
  const std::size_t at = xml.find("Name=\"" + name + "\"");
  REQUIRE_MESSAGE(at != std::string::npos, "no DataArray " << name);
  const std::size_t open = xml.rfind("<DataArray", at);
  const std::size_t close_tag = xml.find('>', at);
  const std::string tag = xml.substr(open, close_tag - open);
  const std::size_t nc = tag.find("NumberOfComponents=\"");
  components = nc == std::string::npos ? 1 : std::stoi(tag.substr(nc + 20));
  const std::size_t end = xml.find("</DataArray>", close_tag);
  return words(xml.substr(close_tag + 1, end - close_tag - 1));
}
std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t k = text.find(what); k != std::string::npos; k = text.find(what, k + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("VTK PolyData: points, vertices, point data and time, field by field; PVD collection") {
  TempDir dir;
  const auto p = sample_particles();
  const std::vector<std::int32_t> cluster{2, -1, 0, 1, 0};
  const auto path = dir / "frame_000003.vtp";
  io::write_vtk_polydata(path, p, cluster, io::FrameInfo{2.5e-4, 2500});
  const std::string xml = read_text(path);
  CHECK(xml.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\"", 0) == 0);
  CHECK(count(xml, "<DataArray") == count(xml, "</DataArray>"));
  CHECK(count(xml, "<DataArray") == 10);
  CHECK(xml.find("NumberOfPoints=\"5\" NumberOfVerts=\"5\"") != std::string::npos);
  int nc = 0;
  CHECK(number(data_array(xml, "TimeValue", nc).at(0)) == 2.5e-4);
  CHECK(data_array(xml, "Step", nc).at(0) == "2500");
  const auto position = data_array(xml, "position", nc);
  CHECK(nc == 3);
  const auto velocity = data_array(xml, "velocity", nc);
  CHECK(nc == 3);
  const auto moment = data_array(xml, "moment", nc);
  const auto radius = data_array(xml, "radius", nc);
  CHECK(nc == 1);
  const auto id = data_array(xml, "id", nc);
  const auto clusters = data_array(xml, "cluster", nc);
  const auto connectivity = data_array(xml, "connectivity", nc);
  const auto offsets = data_array(xml, "offsets", nc);
  REQUIRE(position.size() == 15);
  REQUIRE(velocity.size() == 15);
  REQUIRE(moment.size() == 15);
  REQUIRE(radius.size() == 5);
  REQUIRE(clusters.size() == 5);
  for (Index i = 0; i < p.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const std::size_t at = 3 * i + static_cast<std::size_t>(k);
      CHECK(number(position[at]) == p.position()[i][k]);
      CHECK(number(velocity[at]) == p.velocity()[i][k]);
      CHECK(number(moment[at]) == p.magnetic_moment()[i][k]);
    }
    CHECK(number(radius[i]) == p.radius()[i]);
    CHECK(std::stoll(id[i]) == p.id()[i]);
    CHECK(std::stoi(clusters[i]) == cluster[i]);
    CHECK(std::stoll(connectivity[i]) == static_cast<long long>(i));
    CHECK(std::stoll(offsets[i]) == static_cast<long long>(i + 1));
  }
  io::PvdCollection pvd;
  pvd.add(0.0, "frame_000000.vtp");
  pvd.add(2.5e-4, "snapshots/frame_000001.vtp");
  pvd.write(dir / "frames.pvd");
  const std::string collection = read_text(dir / "frames.pvd");
  CHECK(count(collection, "<DataSet ") == 2);
  CHECK(collection.find("timestep=\"0.00025\" group=\"\" part=\"0\" file=\"snapshots/frame_000001.vtp\"") !=
        std::string::npos);
}

TEST_CASE("output folders: created when missing, a clear FileError naming the path when impossible") {
  TempDir dir;
  io::ensure_writable_directory(dir / "a/b/c");
  CHECK(std::filesystem::is_directory(dir / "a/b/c"));
  CHECK(std::filesystem::is_empty(dir / "a/b/c"));  // the probe file is gone
  { std::ofstream(dir / "plain_file") << "x"; }
  try {
    io::ensure_writable_directory(dir / "plain_file" / "out");
    FAIL("expected a FileError");
  } catch (const io::FileError& e) {
    CHECK(std::string(e.what()).find((dir / "plain_file" / "out").string()) != std::string::npos);
    CHECK(e.path() == dir / "plain_file" / "out");
  }
  CHECK_THROWS_WITH_AS(io::ensure_writable_directory(dir / "plain_file"), doctest::Contains("not a folder"),
                       io::FileError);
  CHECK_THROWS_WITH_AS(io::write_extended_xyz(dir / "nowhere" / "f.xyz", sample_particles(), paper_box(), {},
                                              io::FrameInfo{}),
                       doctest::Contains("nowhere"), io::FileError);
}
