#pragma once
/// \file cell_list.hpp
/// Linked cells: the box is cut into a grid of cells whose edge is at least the largest
/// centre-to-centre reach, 2 R_max + gap_m, so that any pair within R_i + R_j + gap_m <= 2 R_max +
/// gap_m lies in the same cell or in adjacent cells. Particles are binned by a counting sort
/// (no per-particle allocation once the buffers have grown), then every cell is paired with its
/// distinct neighbour cells of higher index and with itself.
///
/// - Polydisperse: the edge comes from the largest radius; each candidate is then tested against
///   its own reach R_i + R_j + gap_m, exactly as AllPairs does (same expression, bit for bit).
/// - Periodic axes: cell coordinates wrap cyclically; separations use the minimum image.
///   Bounded axes: the cells span [lo, hi]; a centre on a face (or, by round-off, just past it)
///   is clamped into the first or last cell.
/// - Exact for any cell count. With 1 or 2 cells along a periodic axis the offsets -1, 0, +1 name
///   the same cell more than once; the per-axis neighbour coordinates are de-duplicated, and each
///   unordered pair of cells is visited once (from its lower index), so no pair is missed or
///   visited twice.
/// - The edge carries a relative margin of 1e-10 over the reach so that round-off in binning a
///   centre that lies exactly on a cell face can never separate a pair by two cells.
/// - The number of cells is capped (at most max(64, 4 N)): in a dilute or huge box the cells are
///   enlarged instead of allocating a grid far larger than the particle count.
/// - Deterministic: pairs come out in cell order, then storage order, with i < j.
/// - The stencil (each cell's distinct neighbour cells of higher index) is a flat list kept
///   while the grid and the periodicity stay the same; a rebuild then only bins and walks it.
///
/// `update` rebuilds on every call and returns true; `invalidate` has nothing to do. For a list
/// reused over many steps, wrap it in VerletList (verlet_list.hpp).

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/neighbour/search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mrfluid::neighbour {

class CellList {
 public:
  /// Rebuilds the list of pairs with |r_ij| < R_i + R_j + gap_m (minimum image). gap_m [m] >= 0.
  /// Always returns true.
  bool update(const Particles& p, const Domain& d, double gap_m) {
    require_non_negative("CellList::update gap_m", gap_m);
    if (p.size() >= std::numeric_limits<std::uint32_t>::max()) {
      throw InvalidArgument("CellList particle count", std::to_string(p.size()),
                            "fewer than 2^32 - 1 particles (pairs are stored as 32-bit indices)");
    }
    pairs_.clear();
    size_grid(d, 2.0 * p.max_radius() + gap_m, p.size());
    bin(p, d);
    if (p.size() >= 2) visit(d, gap_m);
    return true;
  }

  [[nodiscard]] std::span<const Pair> pairs() const noexcept { return pairs_; }
  void invalidate() noexcept {}

  /// Cells along x, y, z at the last update.
  [[nodiscard]] std::array<std::size_t, 3> cell_counts() const noexcept { return counts_; }
  /// Cell edge along an axis at the last update [m]; >= 2 R_max + gap_m.
  [[nodiscard]] double cell_edge_m(int axis) const noexcept {
    return edge_[static_cast<std::size_t>(axis)];
  }

 private:
  /// Relative margin of the cell edge over the reach, larger than any binning round-off.
  static constexpr double edge_margin = 1e-10;
  /// Most cells along one axis, whatever the box.
  static constexpr double max_cells_per_axis = 1 << 20;

  void size_grid(const Domain& d, double reach_m, std::size_t particle_count) {
    const double max_cells = std::max(64.0, 4.0 * static_cast<double>(particle_count));
    // Fewer than two particles: one cell holds them all.
    double edge_min = particle_count < 2 ? d.length().maxCoeff() : reach_m * (1.0 + edge_margin);
    for (;;) {
      double total = 1.0;
      for (std::size_t k = 0; k < 3; ++k) {
        const double fit = std::floor(d.length()[static_cast<int>(k)] / edge_min);
        const double count = std::clamp(fit, 1.0, max_cells_per_axis);
        counts_[k] = static_cast<std::size_t>(count);
        total *= count;
      }
      if (total <= max_cells) break;
      edge_min *= std::max(std::cbrt(total / max_cells), 1.05);  // enlarge the cells
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const int axis = static_cast<int>(k);
      edge_[k] = d.length()[axis] / static_cast<double>(counts_[k]);
      inverse_edge_[k] = static_cast<double>(counts_[k]) / d.length()[axis];
    }
    if (counts_ != stencil_counts_ || d.periodicity() != stencil_periodicity_) build_stencil(d);
  }

  /// The distinct neighbour coordinates of coordinate c along axis k, ascending; returns how
  /// many (at most three; fewer on a bounded face or with one or two periodic cells).
  std::size_t near_coordinates(const Domain& d, std::size_t k, std::size_t c,
                               std::array<std::size_t, 3>& found) const {
    const std::size_t n = counts_[k];
    std::size_t m = 0;
    for (int offset = -1; offset <= 1; ++offset) {
      const auto shifted = static_cast<std::int64_t>(c) + offset;
      std::int64_t target = shifted;
      if (d.periodic(static_cast<int>(k))) {
        const auto period = static_cast<std::int64_t>(n);
        target = ((shifted % period) + period) % period;
      } else if (shifted < 0 || shifted >= static_cast<std::int64_t>(n)) {
        continue;
      }
      const auto t = static_cast<std::size_t>(target);
      if (std::find(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(m), t) ==
          found.begin() + static_cast<std::ptrdiff_t>(m)) {
        found[m++] = t;
      }
    }
    for (std::size_t pass = 0; pass + 1 < m; ++pass) {  // sort (at most three entries)
      for (std::size_t q = 0; q + 1 < m; ++q) {
        if (found[q] > found[q + 1]) std::swap(found[q], found[q + 1]);
      }
    }
    return m;
  }

  /// For every cell a, its distinct neighbour cells b > a (each unordered pair of cells once,
  /// from the lower), ascending, as one flat list: kept until the grid or the periodicity
  /// changes, so that a rebuild walks a list instead of three nested stencil loops.
  void build_stencil(const Domain& d) {
    const std::size_t nx = counts_[0], ny = counts_[1], nz = counts_[2];
    upper_start_.assign(1, 0);
    upper_cells_.clear();
    std::array<std::array<std::size_t, 3>, 3> near{};
    std::array<std::size_t, 3> near_count{};
    for (std::size_t cz = 0; cz < nz; ++cz) {
      near_count[2] = near_coordinates(d, 2, cz, near[2]);
      for (std::size_t cy = 0; cy < ny; ++cy) {
        near_count[1] = near_coordinates(d, 1, cy, near[1]);
        for (std::size_t cx = 0; cx < nx; ++cx) {
          near_count[0] = near_coordinates(d, 0, cx, near[0]);
          const std::size_t a = cx + nx * (cy + ny * cz);
          for (std::size_t qz = 0; qz < near_count[2]; ++qz) {
            for (std::size_t qy = 0; qy < near_count[1]; ++qy) {
              for (std::size_t qx = 0; qx < near_count[0]; ++qx) {
                const std::size_t b = near[0][qx] + nx * (near[1][qy] + ny * near[2][qz]);
                if (b > a) upper_cells_.push_back(static_cast<std::uint32_t>(b));
              }
            }
          }
          upper_start_.push_back(static_cast<std::uint32_t>(upper_cells_.size()));
        }
      }
    }
    stencil_counts_ = counts_;
    stencil_periodicity_ = d.periodicity();
  }

  /// The cell coordinate of a position component along axis k.
  [[nodiscard]] std::size_t coordinate(const Domain& d, std::size_t k, double x) const noexcept {
    const int axis = static_cast<int>(k);
    const double n = static_cast<double>(counts_[k]);
    double c = std::floor((x - d.lo()[axis]) * inverse_edge_[k]);
    if (d.periodic(axis)) c -= n * std::floor(c / n);  // cyclic: any image lands in [0, n)
    return static_cast<std::size_t>(std::clamp(c, 0.0, n - 1.0));
  }

  /// Counting sort of the particles into cells; copies positions and radii in cell order.
  void bin(const Particles& p, const Domain& d) {
    const std::size_t cells = counts_[0] * counts_[1] * counts_[2];
    const auto x = p.position();
    const auto r = p.radius();
    const auto id = p.id();
    const std::size_t n = p.size();
    cell_of_.resize(n);
    cell_start_.assign(cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (!is_finite(x[i])) {
        require_finite_vector("CellList: particle " + std::to_string(id[i]) + " position_m", x[i]);
      }
      const std::size_t cell = coordinate(d, 0, x[i][0]) +
                               counts_[0] * (coordinate(d, 1, x[i][1]) +
                                             counts_[1] * coordinate(d, 2, x[i][2]));
      cell_of_[i] = cell;
      ++cell_start_[cell + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    sorted_index_.resize(n);
    sorted_position_.resize(n);
    sorted_radius_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t slot = fill_[cell_of_[i]]++;
      sorted_index_[slot] = static_cast<std::uint32_t>(i);
      sorted_position_[slot] = x[i];
      sorted_radius_[slot] = r[i];
    }
  }

  /// Tests slot s against slot t (cell order) and records the pair if within reach.
  void test(const Domain& d, double gap_m, std::uint32_t s, std::uint32_t t) {
    const std::uint32_t i = sorted_index_[s];
    const std::uint32_t j = sorted_index_[t];
    // The same expression as AllPairs, bit for bit: x_j - x_i with i the lower storage index.
    const double reach = sorted_radius_[s] + sorted_radius_[t] + gap_m;
    const Vec3 separation = i < j ? Vec3(sorted_position_[t] - sorted_position_[s])
                                  : Vec3(sorted_position_[s] - sorted_position_[t]);
    if (d.minimum_image(separation).squaredNorm() < reach * reach) {
      pairs_.push_back(i < j ? Pair{i, j} : Pair{j, i});
    }
  }

  void visit(const Domain& d, double gap_m) {
    const std::size_t cells = counts_[0] * counts_[1] * counts_[2];
    for (std::size_t a = 0; a < cells; ++a) {
      const std::uint32_t a_begin = cell_start_[a];
      const std::uint32_t a_end = cell_start_[a + 1];
      if (a_begin == a_end) continue;
      for (std::uint32_t s = a_begin; s < a_end; ++s) {
        for (std::uint32_t t = s + 1; t < a_end; ++t) test(d, gap_m, s, t);
      }
      for (std::uint32_t q = upper_start_[a]; q < upper_start_[a + 1]; ++q) {
        const std::uint32_t b = upper_cells_[q];
        const std::uint32_t b_begin = cell_start_[b];
        const std::uint32_t b_end = cell_start_[b + 1];
        for (std::uint32_t s = a_begin; s < a_end; ++s) {
          for (std::uint32_t t = b_begin; t < b_end; ++t) test(d, gap_m, s, t);
        }
      }
    }
  }

  std::vector<Pair> pairs_;
  std::array<std::size_t, 3> counts_{1, 1, 1};
  std::array<double, 3> edge_{};
  std::array<double, 3> inverse_edge_{};
  std::vector<std::uint32_t> upper_start_;  ///< cell a's neighbours b > a: upper_cells_[start[a], start[a+1])
  std::vector<std::uint32_t> upper_cells_;
  std::array<std::size_t, 3> stencil_counts_{0, 0, 0};  ///< the grid upper_* were built for
  std::array<bool, 3> stencil_periodicity_{};
  std::vector<std::size_t> cell_of_;
  std::vector<std::uint32_t> cell_start_;  ///< first slot of each cell; size cells + 1
  std::vector<std::uint32_t> fill_;
  std::vector<std::uint32_t> sorted_index_;
  std::vector<Vec3> sorted_position_;
  std::vector<double> sorted_radius_;
};

static_assert(NeighbourSearch<CellList>);

}  // namespace mrfluid::neighbour
