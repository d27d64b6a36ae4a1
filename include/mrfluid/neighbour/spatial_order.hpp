#pragma once
/// \file spatial_order.hpp
/// Storage orders in which particles that are close in space are close in memory: each
/// particle's cell on a grid of edge `cell_m` [m], the cells in Morton order (`morton_order`,
/// the Z-order curve: the bits of the three cell coordinates interleaved, z y x from the most
/// significant end of each triple) or in row-major order (`cell_order`, CellList's own), ties in
/// storage order. The pair loops read both particles of a pair; in either order the partners of
/// a particle mostly lie in a few cache lines (docs/neighbour.md, "Storage order";
/// docs/performance.md, target 3). The helpers are in `neighbour::morton`, not in a `detail`
/// namespace, which would hide mrfluid::detail from this folder's headers.
///
/// Use one on the particles before a Simulation is built, or on a running one, which moves its
/// per-slot state (contact histories, drag, the magnetic policies' caches) along:
///
///     particles.reorder(neighbour::cell_order(particles, domain, 2 * max_radius + skin));
///     sim.reorder(neighbour::cell_order(sim.particles(), sim.domain(), 2 * max_radius + skin));
///
/// SimulationOptions::sort_interval_steps does the second every that many steps. Ids travel
/// with their particles (Particles::reorder), so outputs keyed by id are unchanged.
///
/// A grid of more than 2^21 cells along an axis would not fit the 63-bit key: cells are then
/// enlarged along that axis to fit (the order stays local, only coarser). Centres outside the
/// domain's bounds (none in a valid state) are clamped into its first or last cell.

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace mrfluid::neighbour {

namespace morton {

/// The low 21 bits of v spread to every third bit: bit b of v goes to bit 3 b.
[[nodiscard]] constexpr std::uint64_t spread_bits_by_three(std::uint64_t v) noexcept {
  v &= 0x1fffffULL;
  v = (v | (v << 32)) & 0x1f00000000ffffULL;
  v = (v | (v << 16)) & 0x1f0000ff0000ffULL;
  v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}

/// The Morton key of cell (x, y, z), each coordinate < 2^21: x in bits 0, 3, 6, ..., y in bits
/// 1, 4, ..., z in bits 2, 5, ...
[[nodiscard]] constexpr std::uint64_t key(std::uint64_t x, std::uint64_t y, std::uint64_t z) noexcept {
  return spread_bits_by_three(x) | (spread_bits_by_three(y) << 1) | (spread_bits_by_three(z) << 2);
}

inline constexpr std::uint64_t cells_per_axis = std::uint64_t{1} << 21;

/// The particles' cells on a grid of edge `cell_m` [m] over `domain` (at most 2^21 cells per
/// axis; a centre outside the bounds, or not finite, clamped into a boundary cell), and the
/// grid's cell counts; passes each particle's cell coordinates to `key_of` and returns the order
/// that sorts the particles by that key, ties in storage order.
template <class KeyOf>
std::vector<Index> order_by_cell_key(const Particles& particles, const Domain& domain, double cell_m,
                                     const char* caller, KeyOf key_of) {
  require_positive(std::string(caller) + " cell_m [m]", cell_m);
  const Vec3 lo = domain.lo();
  const Vec3 length = domain.length();
  std::array<double, 3> cells_per_m{};
  std::array<std::uint64_t, 3> counts{};
  for (int k = 0; k < 3; ++k) {
    if (!(std::isfinite(length[k]) && length[k] > 0.0)) {
      throw InvalidArgument(std::string(caller) + " domain length [m] along axis " + std::to_string(k),
                            mrfluid::detail::format_value(length[k]),
                            "a finite length > 0 (the grid spans the domain)");
    }
    const double cells = std::min(std::ceil(length[k] / cell_m), static_cast<double>(morton::cells_per_axis));
    cells_per_m[static_cast<std::size_t>(k)] = cells / length[k];
    counts[static_cast<std::size_t>(k)] = static_cast<std::uint64_t>(cells);
  }
  const auto x = particles.position();
  const Index n = particles.size();
  std::vector<std::uint64_t> key(n);
  for (Index i = 0; i < n; ++i) {
    std::array<std::uint64_t, 3> cell{};
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::size_t>(k);
      const double c = std::floor((x[i][k] - lo[k]) * cells_per_m[a]);
      cell[a] = c > 0.0 ? std::min(static_cast<std::uint64_t>(std::min(c, 4.0e18)), counts[a] - 1) : 0;
    }
    key[i] = key_of(cell, counts);
  }
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return key[a] < key[b]; });
  return order;
}

}  // namespace morton

/// The order (new slot k holds the particle now in slot order[k], as Particles::reorder takes
/// it) that sorts the particles by the Morton key of their cell of edge `cell_m` [m] > 0 in
/// `domain`, ties kept in storage order. O(N log N), deterministic.
[[nodiscard]] inline std::vector<Index> morton_order(const Particles& particles, const Domain& domain, double cell_m) {
  return morton::order_by_cell_key(particles, domain, cell_m, "morton_order",
                                   [](const std::array<std::uint64_t, 3>& c, const std::array<std::uint64_t, 3>&) {
                                     return morton::key(c[0], c[1], c[2]);
                                   });
}

/// The same with the cells in row-major order, x fastest (the order in which CellList bins
/// particles and emits pairs: x + n_x (y + n_y z)).
[[nodiscard]] inline std::vector<Index> cell_order(const Particles& particles, const Domain& domain, double cell_m) {
  return morton::order_by_cell_key(particles, domain, cell_m, "cell_order",
                                   [](const std::array<std::uint64_t, 3>& c, const std::array<std::uint64_t, 3>& n) {
                                     return c[0] + n[0] * (c[1] + n[1] * c[2]);
                                   });
}

}  // namespace mrfluid::neighbour
