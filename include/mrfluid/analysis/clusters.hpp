#pragma once
/// \file clusters.hpp
/// Contact bonds and clusters by the rule of Tsujimoto et al. (2025), §3.2: two particles are in
/// contact when their surface gap is below 8% of the particle diameter; a cluster is a connected
/// group of at least two particles in contact (isolated particles are not clusters); the mean
/// cluster size is the number of particles in clusters divided by the number of clusters.
///
/// Definitions as implemented (docs/analysis.md):
///   r_ij   = minimum_image(x_j - x_i)                       [m]
///   d_ij   = R_i + R_j        (the mean of the two diameters) [m]
///   gap_ij = |r_ij| - d_ij    (negative while overlapping)    [m]
///   contact  <=>  gap_ij < f d_ij,   f = gap_fraction (default 0.08, the paper's value)
/// For equal spheres d_ij is the diameter, so this is exactly the paper's rule; for unequal spheres
/// it uses the mean diameter (a choice of this library, the paper has equal spheres).
/// Clusters are the connected components of the contact graph (union-find), across periodic
/// boundaries through the minimum image. Cluster ids are 0, 1, ... in increasing order of the
/// smallest particle id in each cluster, so they do not depend on the storage order.
///
/// Bonds from a Snapshot use its candidate pairs, which cover only the range the neighbour list
/// was asked for: set SimulationOptions::extra_neighbour_gap_m >= f x (largest diameter), e.g.
/// `required_neighbour_gap_m(particles)`, or near-contacts beyond the pair policies' reach are
/// missed. contact_bonds_all_pairs() is the O(N^2) reference that needs no pair list.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/integrate/observer.hpp"
#include "mrfluid/integrate/pair_store.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mrfluid::analysis {

/// The paper's contact threshold: surface gap below 8% of the diameter (§3.2).
inline constexpr double paper_contact_gap_fraction = 0.08;

/// One contact of the contact graph.
struct ContactBond {
  Index i = 0;                       ///< storage index of the first particle
  Index j = 0;                       ///< storage index of the second particle
  Vec3 separation_m = Vec3::Zero();  ///< r_ij = x_j - x_i, minimum image [m]
  double surface_gap_m = 0.0;        ///< |r_ij| - (R_i + R_j) [m], < 0 while overlapping
  double mean_diameter_m = 0.0;      ///< R_i + R_j [m]
};

/// Throws InvalidArgument unless 0 <= gap_fraction <= 1 (finite).
inline void validate_gap_fraction(const char* parameter, double gap_fraction) {
  require_in_range(parameter, gap_fraction, 0.0, 1.0);
}

/// The surface-gap range [m] a neighbour list must cover for contact_bonds(snapshot) to see every
/// contact: f x the largest diameter. Use it for SimulationOptions::extra_neighbour_gap_m.
[[nodiscard]] inline double required_neighbour_gap_m(
    const Particles& particles, double gap_fraction = paper_contact_gap_fraction) {
  validate_gap_fraction("required_neighbour_gap_m gap_fraction", gap_fraction);
  return gap_fraction * 2.0 * particles.max_radius();
}

namespace detail {
/// Appends the bond (i, j) to `bonds` if the pair is in contact.
inline void add_bond_if_contact(const Particles& p, const Domain& domain, Index i, Index j,
                                double gap_fraction, std::vector<ContactBond>& bonds) {
  const auto x = p.position();
  const auto r = p.radius();
  const Vec3 separation = domain.minimum_image(x[j] - x[i]);
  const double mean_diameter = r[i] + r[j];
  const double gap = separation.norm() - mean_diameter;
  if (gap < gap_fraction * mean_diameter) {
    bonds.push_back(ContactBond{i, j, separation, gap, mean_diameter});
  }
}
}  // namespace detail

/// The contact bonds among candidate pairs (each pair once, e.g. Snapshot::pairs), with the
/// threshold gap < gap_fraction x mean diameter. Throws InvalidArgument for a pair whose indices
/// are out of range or equal.
[[nodiscard]] inline std::vector<ContactBond> contact_bonds(
    const Particles& particles, const Domain& domain, std::span<const PairRecord> candidates,
    double gap_fraction = paper_contact_gap_fraction) {
  validate_gap_fraction("contact_bonds gap_fraction", gap_fraction);
  std::vector<ContactBond> bonds;
  const Index n = particles.size();
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const PairRecord& c = candidates[k];
    if (c.i >= n || c.j >= n || c.i == c.j) {
      throw InvalidArgument("contact_bonds candidates[" + std::to_string(k) + "]",
                            "(" + std::to_string(c.i) + ", " + std::to_string(c.j) + ")",
                            "two different storage indices below the number of particles, " +
                                std::to_string(n));
    }
    detail::add_bond_if_contact(particles, domain, c.i, c.j, gap_fraction, bonds);
  }
  return bonds;
}

/// The contact bonds among a Snapshot's candidate pairs (see the note on the neighbour range).
[[nodiscard]] inline std::vector<ContactBond> contact_bonds(
    const Snapshot& snapshot, double gap_fraction = paper_contact_gap_fraction) {
  return contact_bonds(snapshot.particles, snapshot.domain, snapshot.pairs, gap_fraction);
}

/// The contact bonds found by testing every pair, O(N^2): the reference for tests and small runs.
[[nodiscard]] inline std::vector<ContactBond> contact_bonds_all_pairs(
    const Particles& particles, const Domain& domain,
    double gap_fraction = paper_contact_gap_fraction) {
  validate_gap_fraction("contact_bonds_all_pairs gap_fraction", gap_fraction);
  std::vector<ContactBond> bonds;
  for (Index i = 0; i < particles.size(); ++i) {
    for (Index j = i + 1; j < particles.size(); ++j) {
      detail::add_bond_if_contact(particles, domain, i, j, gap_fraction, bonds);
    }
  }
  return bonds;
}

/// The clusters of a contact graph.
struct Clusters {
  /// Cluster id of each particle, by storage index; -1 for a particle in no cluster.
  std::vector<std::int32_t> cluster_of_particle;
  /// Number of particles in each cluster, by cluster id (every entry >= 2).
  std::vector<Index> cluster_sizes;

  [[nodiscard]] Index n_clusters() const noexcept { return cluster_sizes.size(); }
  /// Particles that belong to a cluster.
  [[nodiscard]] Index particles_in_clusters() const noexcept {
    return std::accumulate(cluster_sizes.begin(), cluster_sizes.end(), Index{0});
  }
  /// Particles in clusters / number of clusters (Figs. 5 and 9); 0 when there is no cluster.
  [[nodiscard]] double mean_cluster_size() const noexcept {
    return cluster_sizes.empty() ? 0.0
                                 : static_cast<double>(particles_in_clusters()) /
                                       static_cast<double>(cluster_sizes.size());
  }
  /// The largest cluster's size (0 when there is no cluster).
  [[nodiscard]] Index largest_cluster_size() const noexcept {
    return cluster_sizes.empty() ? 0 : *std::max_element(cluster_sizes.begin(), cluster_sizes.end());
  }
};

namespace detail {
/// Union-find with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(Index n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), Index{0});
  }
  Index find(Index a) noexcept {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  void unite(Index a, Index b) noexcept {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }
  [[nodiscard]] Index size_of_root(Index root) const noexcept { return size_[root]; }

 private:
  std::vector<Index> parent_;
  std::vector<Index> size_;
};
}  // namespace detail

/// Clusters (connected groups of >= 2 particles) of the contact graph `bonds` over particles
/// with permanent ids `ids` (by storage index). Ids order the clusters (see the file comment).
[[nodiscard]] inline Clusters find_clusters(std::span<const ParticleId> ids,
                                            std::span<const ContactBond> bonds) {
  const Index n = ids.size();
  detail::DisjointSets sets(n);
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const ContactBond& b = bonds[k];
    if (b.i >= n || b.j >= n) {
      throw InvalidArgument("find_clusters bonds[" + std::to_string(k) + "]",
                            "(" + std::to_string(b.i) + ", " + std::to_string(b.j) + ")",
                            "storage indices below the number of particles, " + std::to_string(n));
    }
    sets.unite(b.i, b.j);
  }
  // Visit particles in increasing id, numbering each new multi-particle root on first sight.
  std::vector<Index> by_id(n);
  std::iota(by_id.begin(), by_id.end(), Index{0});
  std::sort(by_id.begin(), by_id.end(), [&](Index a, Index b) { return ids[a] < ids[b]; });
  Clusters result;
  result.cluster_of_particle.assign(n, -1);
  std::vector<std::int32_t> cluster_of_root(n, -1);
  for (const Index i : by_id) {
    const Index root = sets.find(i);
    if (sets.size_of_root(root) < 2) continue;
    if (cluster_of_root[root] < 0) {
      cluster_of_root[root] = static_cast<std::int32_t>(result.cluster_sizes.size());
      result.cluster_sizes.push_back(sets.size_of_root(root));
    }
    result.cluster_of_particle[i] = cluster_of_root[root];
  }
  return result;
}

/// Clusters of the contact graph `bonds` over `particles`.
[[nodiscard]] inline Clusters find_clusters(const Particles& particles,
                                            std::span<const ContactBond> bonds) {
  return find_clusters(particles.id(), bonds);
}

}  // namespace mrfluid::analysis
