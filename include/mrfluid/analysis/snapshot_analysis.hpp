#pragma once
/// \file snapshot_analysis.hpp
/// Everything of clusters.hpp, chains.hpp and measures.hpp for one Snapshot in one call: the
/// structural columns of the paper's time series (issue 6; docs/output_formats.md). The stress
/// columns need the caller's force split and are computed with stress.hpp.

#include "mrfluid/analysis/chains.hpp"
#include "mrfluid/analysis/clusters.hpp"
#include "mrfluid/analysis/measures.hpp"
#include "mrfluid/integrate/observer.hpp"

#include <optional>
#include <vector>

namespace mrfluid::analysis {

struct AnalysisOptions {
  /// Contact when the surface gap < this fraction of the mean diameter (§3.2: 0.08).
  double contact_gap_fraction = paper_contact_gap_fraction;
  /// A particle touches a wall when its surface gap to it < this fraction of its diameter.
  double wall_gap_fraction = paper_contact_gap_fraction;
  /// Bonds within this angle of z [deg] enter tilt_deg.
  double max_tilt_deg = 45.0;
  /// The z walls; empty: the bounded z faces of the snapshot's domain.
  std::optional<WallPositions> walls{};
  /// true: find contacts by testing all pairs (O(N^2)) instead of the snapshot's candidates.
  bool all_pairs = false;
};

struct SnapshotAnalysis {
  std::vector<ContactBond> bonds;
  Clusters clusters;
  BondOrientation orientation;
  Index spanning_clusters = 0;
  double mean_speed_m_s = 0.0;
  double max_overlap_rel = 0.0;  ///< over the contact bonds (every overlapping pair is one)
};

/// Contacts, clusters, bond orientation, spanning clusters, mean speed and largest overlap of
/// `snapshot`. With all_pairs false, see clusters.hpp on the neighbour range the list must cover.
[[nodiscard]] inline SnapshotAnalysis analyse_snapshot(const Snapshot& snapshot,
                                                       const AnalysisOptions& options = {}) {
  SnapshotAnalysis a;
  a.bonds = options.all_pairs
                ? contact_bonds_all_pairs(snapshot.particles, snapshot.domain,
                                          options.contact_gap_fraction)
                : contact_bonds(snapshot, options.contact_gap_fraction);
  a.clusters = find_clusters(snapshot.particles, a.bonds);
  a.orientation = bond_orientation(a.bonds, options.max_tilt_deg);
  a.spanning_clusters =
      spanning_clusters(snapshot.particles, a.clusters,
                        options.walls.value_or(WallPositions::from_domain(snapshot.domain)),
                        options.wall_gap_fraction);
  a.mean_speed_m_s = mean_speed_m_s(snapshot.particles);
  a.max_overlap_rel = max_overlap_rel(a.bonds);
  return a;
}

}  // namespace mrfluid::analysis
