#pragma once
/// \file measures.hpp
/// Scalar summaries of a state: the mean particle speed (Fig. 6 of Tsujimoto et al. 2025, "the
/// average velocity of particles") and the largest relative overlap, a check on whether the
/// contact spring holds against the magnetic attraction.
///
///   mean_speed_m_s  = (1/N) sum_i |v_i|                    [m/s], 0 for no particle
///   max_overlap_rel = max over pairs of (R_i + R_j - |r_ij|) / (R_i + R_j), 0 when none overlaps
/// (for equal spheres R_i + R_j is the diameter; for unequal ones the mean diameter).

#include "mrfluid/analysis/clusters.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/integrate/pair_store.hpp"

#include <algorithm>
#include <span>
#include <string>

namespace mrfluid::analysis {

/// Mean |v| over all particles [m/s]; 0 when there is none.
[[nodiscard]] inline double mean_speed_m_s(const Particles& particles) noexcept {
  if (particles.empty()) return 0.0;
  double sum = 0.0;
  for (const Vec3& v : particles.velocity()) sum += v.norm();
  return sum / static_cast<double>(particles.size());
}

/// The largest overlap over the mean diameter among contact bonds; 0 when none overlaps.
[[nodiscard]] inline double max_overlap_rel(std::span<const ContactBond> bonds) noexcept {
  double largest = 0.0;
  for (const ContactBond& b : bonds) largest = std::max(largest, -b.surface_gap_m / b.mean_diameter_m);
  return largest;
}

/// The largest overlap over the mean diameter among candidate pairs (e.g. Snapshot::pairs), with
/// the minimum-image separation; 0 when none overlaps. Throws InvalidArgument for a pair whose
/// indices are out of range.
[[nodiscard]] inline double max_overlap_rel(const Particles& particles, const Domain& domain,
                                            std::span<const PairRecord> pairs) {
  const auto x = particles.position();
  const auto r = particles.radius();
  double largest = 0.0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const PairRecord& p = pairs[k];
    if (p.i >= particles.size() || p.j >= particles.size()) {
      throw InvalidArgument("max_overlap_rel pairs[" + std::to_string(k) + "]",
                            "(" + std::to_string(p.i) + ", " + std::to_string(p.j) + ")",
                            "storage indices below the number of particles, " +
                                std::to_string(particles.size()));
    }
    const double mean_diameter = r[p.i] + r[p.j];
    const double overlap = mean_diameter - domain.minimum_image(x[p.j] - x[p.i]).norm();
    largest = std::max(largest, overlap / mean_diameter);
  }
  return largest;
}

}  // namespace mrfluid::analysis
