#pragma once
// Helpers shared by the neighbour tests: random polydisperse configurations, pair sets in a
// normalized form, and an independent brute-force reference that tries every periodic image
// explicitly instead of using Domain::minimum_image.
#include <mrfluid/core/domain.hpp>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/search.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <utility>
#include <vector>

namespace neighbour_test {

using mrfluid::Domain;
using mrfluid::Particles;
using mrfluid::Vec3;
using PairSet = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

inline constexpr double iron_density_kg_m3 = 7874.0;

inline Particles make_particles(const std::vector<Vec3>& x, const std::vector<double>& r) {
  Particles p;
  for (std::size_t k = 0; k < x.size(); ++k) {
    mrfluid::ParticleSpec s;
    s.position_m = x[k];
    s.radius_m = r[k];
    s.density_kg_m3 = iron_density_kg_m3;
    p.add(s);
  }
  return p;
}

/// Radii uniform in [r_min, 5 r_min] (a 5x polydispersity), centres uniform in the box; on
/// periodic axes some centres sit exactly on the lower or upper face.
inline Particles random_particles(std::size_t n, const Domain& d, double r_min, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec3> x(n);
  std::vector<double> r(n);
  for (std::size_t k = 0; k < n; ++k) {
    r[k] = r_min * (1.0 + 4.0 * unit(rng));
    for (int a = 0; a < 3; ++a) x[k][a] = d.lo()[a] + unit(rng) * d.length()[a];
    if (k % 11 == 3) x[k][k % 3] = d.lo()[static_cast<int>(k % 3)];  // on a lower face
    if (k % 13 == 5) x[k][k % 3] = d.hi()[static_cast<int>(k % 3)];  // on an upper face
  }
  return make_particles(x, r);
}

/// Pairs as sorted (min, max) index pairs; duplicates kept so callers can detect them.
inline PairSet normalized(std::span<const mrfluid::neighbour::Pair> pairs) {
  PairSet out;
  out.reserve(pairs.size());
  for (const auto& p : pairs) out.emplace_back(std::min(p.i, p.j), std::max(p.i, p.j));
  std::sort(out.begin(), out.end());
  return out;
}

inline bool has_duplicates(const PairSet& sorted) {
  return std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
}

inline bool has_self_pair(std::span<const mrfluid::neighbour::Pair> pairs) {
  return std::any_of(pairs.begin(), pairs.end(), [](const auto& p) { return p.i == p.j; });
}

inline bool contains(const PairSet& sorted, std::pair<std::uint32_t, std::uint32_t> pair) {
  return std::binary_search(sorted.begin(), sorted.end(), pair);
}

inline bool includes(const PairSet& big, const PairSet& small) {
  return std::includes(big.begin(), big.end(), small.begin(), small.end());
}

/// Independent reference: for each pair, the shortest separation over the images -1, 0, +1 of
/// every periodic axis (valid for the centres inside the box that these tests use).
inline PairSet brute_force_images(const Particles& p, const Domain& d, double gap_m) {
  PairSet out;
  const auto x = p.position();
  const auto r = p.radius();
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      double shortest_sq = INFINITY;
      for (int sx = -1; sx <= 1; ++sx) {
        for (int sy = -1; sy <= 1; ++sy) {
          for (int sz = -1; sz <= 1; ++sz) {
            const std::array<int, 3> shift{sx, sy, sz};
            Vec3 s = x[j] - x[i];
            bool allowed = true;
            for (int a = 0; a < 3; ++a) {
              if (shift[static_cast<std::size_t>(a)] != 0 && !d.periodic(a)) allowed = false;
              s[a] += shift[static_cast<std::size_t>(a)] * d.length()[a];
            }
            if (allowed) shortest_sq = std::min(shortest_sq, s.squaredNorm());
          }
        }
      }
      const double reach = r[i] + r[j] + gap_m;
      if (shortest_sq < reach * reach) out.emplace_back(i, j);
    }
  }
  return out;
}

/// Every pair within surface gap `gap` [m] (minimum image), by AllPairs, normalized.
inline PairSet in_range(const Particles& p, const Domain& d, double gap) {
  mrfluid::neighbour::AllPairs all;
  all.update(p, d, gap);
  return normalized(all.pairs());
}

}  // namespace neighbour_test
