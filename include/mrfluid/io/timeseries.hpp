#pragma once
/// \file timeseries.hpp
/// The paper scenes' `timeseries.csv` (issue 6; docs/output_formats.md): one row per snapshot,
/// these columns first, in this order, then any extra columns the caller names.
///
/// | column                      | unit | meaning |
/// |-----------------------------|------|---------|
/// | time_s                      | s    | simulated time |
/// | n_clusters                  | -    | clusters of >= 2 particles in contact (Figs. 4, 8) |
/// | mean_cluster_size           | -    | particles in clusters / n_clusters, 0 if none (Figs. 5, 9) |
/// | mean_speed_m_s              | m/s  | mean |v| over all particles (Fig. 6) |
/// | z_alignment                 | -    | mean |cos| of bond angle to z (1 along z, 0.5 random); nan without bonds |
/// | tilt_deg                    | deg  | mean tilt towards +x of bonds within 45 deg of z; nan without such bonds |
/// | spanning_clusters           | -    | clusters touching both walls |
/// | wall_shear_stress_Pa        | Pa   | x force of the particles on the upper wall / wall area |
/// | lower_wall_shear_stress_Pa  | Pa   | the same on the lower wall |
/// | stress_xz_Pa                | Pa   | xz component of the total stress (analysis/stress.hpp) |
/// | max_overlap_rel             | -    | largest overlap / diameter |

#include "mrfluid/analysis/snapshot_analysis.hpp"
#include "mrfluid/io/csv.hpp"

#include <array>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mrfluid::io {

/// The paper's time-series columns, in order.
inline constexpr std::array<std::string_view, 11> paper_timeseries_columns{
    "time_s",          "n_clusters",       "mean_cluster_size",
    "mean_speed_m_s",  "z_alignment",      "tilt_deg",
    "spanning_clusters", "wall_shear_stress_Pa", "lower_wall_shear_stress_Pa",
    "stress_xz_Pa",    "max_overlap_rel"};

/// One row of the paper's columns.
struct PaperTimeseriesRow {
  double time_s = 0.0;
  double n_clusters = 0.0;
  double mean_cluster_size = 0.0;
  double mean_speed_m_s = 0.0;
  double z_alignment = 0.0;
  double tilt_deg = 0.0;
  double spanning_clusters = 0.0;
  double wall_shear_stress_Pa = 0.0;
  double lower_wall_shear_stress_Pa = 0.0;
  double stress_xz_Pa = 0.0;
  double max_overlap_rel = 0.0;

  /// The structural columns from a snapshot analysis; the stress columns from the caller [Pa].
  [[nodiscard]] static PaperTimeseriesRow from(const analysis::SnapshotAnalysis& a, double time_s,
                                               double wall_shear_stress_Pa,
                                               double lower_wall_shear_stress_Pa,
                                               double stress_xz_Pa) {
    return PaperTimeseriesRow{time_s,
                              static_cast<double>(a.clusters.n_clusters()),
                              a.clusters.mean_cluster_size(),
                              a.mean_speed_m_s,
                              a.orientation.z_alignment,
                              a.orientation.tilt_deg,
                              static_cast<double>(a.spanning_clusters),
                              wall_shear_stress_Pa,
                              lower_wall_shear_stress_Pa,
                              stress_xz_Pa,
                              a.max_overlap_rel};
  }
  /// The values in the order of paper_timeseries_columns.
  [[nodiscard]] std::array<double, 11> values() const noexcept {
    return {time_s, n_clusters, mean_cluster_size, mean_speed_m_s, z_alignment, tilt_deg,
            spanning_clusters, wall_shear_stress_Pa, lower_wall_shear_stress_Pa, stress_xz_Pa,
            max_overlap_rel};
  }
};

/// A CsvWriter with the paper's columns first and `extra_columns` after them.
class PaperTimeseriesWriter {
 public:
  explicit PaperTimeseriesWriter(std::filesystem::path path,
                                 std::vector<std::string> extra_columns = {},
                                 CsvWriter::Mode mode = CsvWriter::Mode::truncate)
      : n_extra_(extra_columns.size()), csv_(std::move(path), all_columns(extra_columns), mode) {}

  /// Writes one row; extra.size() must equal the number of extra columns.
  void write(const PaperTimeseriesRow& row, std::span<const double> extra = {}) {
    if (extra.size() != n_extra_) {
      throw InvalidArgument("PaperTimeseriesWriter::write extra.size()", std::to_string(extra.size()),
                            "the number of extra columns, " + std::to_string(n_extra_));
    }
    std::vector<double> values;
    values.reserve(paper_timeseries_columns.size() + extra.size());
    for (const double v : row.values()) values.push_back(v);
    values.insert(values.end(), extra.begin(), extra.end());
    csv_.write_row(values);
  }
  [[nodiscard]] const CsvWriter& csv() const noexcept { return csv_; }

 private:
  static std::vector<std::string> all_columns(const std::vector<std::string>& extra) {
    std::vector<std::string> columns(paper_timeseries_columns.begin(), paper_timeseries_columns.end());
    columns.insert(columns.end(), extra.begin(), extra.end());
    return columns;
  }
  std::size_t n_extra_;
  CsvWriter csv_;
};

}  // namespace mrfluid::io
