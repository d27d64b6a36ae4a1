#pragma once
/// \file chains.hpp
/// Chain structure of the contact graph: alignment of the bonds with the field axis z, their tilt
/// towards the shear direction +x, and the clusters that span the gap between the two z walls.
/// Tsujimoto et al. (2025) describe chains "aligned along the z-axis" (§3.2) that "tilt toward the
/// flow direction" under shear (§3.3); these are the numbers behind those words.
///
/// Definitions as implemented (docs/analysis.md), with n = r_ij / |r_ij| the unit bond vector:
///   z_alignment = mean over bonds of |n_z|   (1: all along z; 0.5: isotropic; 0: all in the xy plane)
///   near-vertical bond: angle to the z axis <= max_tilt_deg (default 45), i.e. |n_z| >= cos(max_tilt)
///   tilt of a bond = atan2(s n_x, s n_z) in degrees, s = sign(n_z) (the bond oriented upwards):
///       the angle from +z towards +x of the bond's projection on the xz plane, in (-90, 90);
///       positive when the upper particle is further along +x (a chain leaning with +x shear)
///   tilt_deg = mean tilt over the near-vertical bonds
///   Both are NaN when there is no bond to average (no contact / no near-vertical bond).
/// Wall touch: particle i touches the lower wall at z_lo when (z_i - R_i) - z_lo < f 2 R_i, the
/// upper wall at z_hi when z_hi - (z_i + R_i) < f 2 R_i (f = 0.08 by default, the paper's contact
/// rule applied to a particle and a wall); a spanning cluster has a particle touching each wall.

#include "mrfluid/analysis/clusters.hpp"
#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace mrfluid::analysis {

/// Orientation statistics of a set of contact bonds.
struct BondOrientation {
  Index n_bonds = 0;            ///< bonds averaged for z_alignment
  double z_alignment = std::numeric_limits<double>::quiet_NaN();  ///< mean |cos(angle to z)|
  Index n_near_vertical = 0;    ///< bonds within max_tilt_deg of z, averaged for tilt_deg
  double tilt_deg = std::numeric_limits<double>::quiet_NaN();     ///< mean tilt towards +x [deg]
};

/// z_alignment and tilt_deg of `bonds` (see the file comment). Bonds of zero length are skipped.
/// \param max_tilt_deg in [0, 90): bonds further from z than this are left out of tilt_deg [deg]
[[nodiscard]] inline BondOrientation bond_orientation(std::span<const ContactBond> bonds,
                                                      double max_tilt_deg = 45.0) {
  if (!(max_tilt_deg >= 0.0 && max_tilt_deg < 90.0)) {
    throw InvalidArgument("bond_orientation max_tilt_deg", mrfluid::detail::format_value(max_tilt_deg),
                          "an angle in [0, 90) degrees");
  }
  constexpr double degree = constants::pi / 180.0;
  const double min_abs_cos = std::cos(max_tilt_deg * degree);
  double sum_abs_cos = 0.0;
  double sum_tilt_deg = 0.0;
  BondOrientation result;
  for (const ContactBond& b : bonds) {
    const double length = b.separation_m.norm();
    if (!(length > 0.0)) continue;
    const Vec3 n = b.separation_m / length;
    const double abs_cos = std::abs(n.z());
    sum_abs_cos += abs_cos;
    ++result.n_bonds;
    if (abs_cos >= min_abs_cos && abs_cos > 0.0) {
      const double up = n.z() > 0.0 ? 1.0 : -1.0;  // orient the bond upwards
      sum_tilt_deg += std::atan2(up * n.x(), up * n.z()) / degree;
      ++result.n_near_vertical;
    }
  }
  if (result.n_bonds > 0) result.z_alignment = sum_abs_cos / static_cast<double>(result.n_bonds);
  if (result.n_near_vertical > 0) {
    result.tilt_deg = sum_tilt_deg / static_cast<double>(result.n_near_vertical);
  }
  return result;
}

/// The z positions of the two walls [m].
struct WallPositions {
  double lower_z_m = 0.0;
  double upper_z_m = 0.0;

  /// The walls at the bounded z extent of `domain` (its lower and upper z faces).
  [[nodiscard]] static WallPositions from_domain(const Domain& domain) noexcept {
    return WallPositions{domain.lo().z(), domain.hi().z()};
  }
  /// Throws InvalidArgument unless both are finite and lower_z_m < upper_z_m.
  void validate() const {
    require_finite("WallPositions::lower_z_m", lower_z_m);
    require_finite("WallPositions::upper_z_m", upper_z_m);
    if (!(upper_z_m > lower_z_m)) {
      throw InvalidArgument("WallPositions::upper_z_m", mrfluid::detail::format_value(upper_z_m),
                            "a value > lower_z_m = " + mrfluid::detail::format_value(lower_z_m));
    }
  }
};

/// Which particles touch which wall, by storage index (1 = touches, 0 = not).
struct WallTouch {
  std::vector<std::uint8_t> lower;
  std::vector<std::uint8_t> upper;
};

/// The wall-touch rule of the file comment for every particle.
/// \param gap_fraction f in [0, 1]: touch when the surface gap < f x the particle's diameter
[[nodiscard]] inline WallTouch wall_touch(const Particles& particles, const WallPositions& walls,
                                          double gap_fraction = paper_contact_gap_fraction) {
  walls.validate();
  validate_gap_fraction("wall_touch gap_fraction", gap_fraction);
  const auto x = particles.position();
  const auto r = particles.radius();
  WallTouch touch;
  touch.lower.assign(particles.size(), 0);
  touch.upper.assign(particles.size(), 0);
  for (Index i = 0; i < particles.size(); ++i) {
    const double threshold = gap_fraction * 2.0 * r[i];
    touch.lower[i] = (x[i].z() - r[i]) - walls.lower_z_m < threshold ? 1 : 0;
    touch.upper[i] = walls.upper_z_m - (x[i].z() + r[i]) < threshold ? 1 : 0;
  }
  return touch;
}

/// Number of clusters with at least one particle touching each wall.
[[nodiscard]] inline Index spanning_clusters(const Particles& particles, const Clusters& clusters,
                                             const WallPositions& walls,
                                             double gap_fraction = paper_contact_gap_fraction) {
  if (clusters.cluster_of_particle.size() != particles.size()) {
    throw InvalidArgument("spanning_clusters clusters.cluster_of_particle.size()",
                          std::to_string(clusters.cluster_of_particle.size()),
                          "the number of particles, " + std::to_string(particles.size()));
  }
  const WallTouch touch = wall_touch(particles, walls, gap_fraction);
  std::vector<std::uint8_t> reaches_lower(clusters.n_clusters(), 0);
  std::vector<std::uint8_t> reaches_upper(clusters.n_clusters(), 0);
  for (Index i = 0; i < particles.size(); ++i) {
    const std::int32_t c = clusters.cluster_of_particle[i];
    if (c < 0) continue;
    const auto k = static_cast<std::size_t>(c);
    if (k >= clusters.n_clusters()) {
      throw InvalidArgument("spanning_clusters cluster id of particle index " + std::to_string(i),
                            std::to_string(c),
                            "-1 or an id below n_clusters = " + std::to_string(clusters.n_clusters()));
    }
    reaches_lower[k] = static_cast<std::uint8_t>(reaches_lower[k] | touch.lower[i]);
    reaches_upper[k] = static_cast<std::uint8_t>(reaches_upper[k] | touch.upper[i]);
  }
  Index spanning = 0;
  for (std::size_t k = 0; k < clusters.n_clusters(); ++k) {
    if (reaches_lower[k] != 0 && reaches_upper[k] != 0) ++spanning;
  }
  return spanning;
}

}  // namespace mrfluid::analysis
