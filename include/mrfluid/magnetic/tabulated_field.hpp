#pragma once
/// \file tabulated_field.hpp
/// An applied field given on a uniform grid of nodes and interpolated: a field map (from a
/// finite-element solver or a measurement) or a cached copy of a source that is expensive to
/// evaluate (`TabulatedField::sample`, e.g. of `CuboidMagnets`). A FieldSource
/// (field_source.hpp).
///
/// Interpolation (tricubic Lagrange): along each axis the cubic through the four nodes around
/// x (nodes i-1 .. i+2 for x in cell [x_i, x_i+1]; in the first and last cells the four nodes
/// nearest the edge of the grid), the tensor product of the three axes (64 nodes):
///
///     H(x) = sum_{a,b,c} w_a(u_x) w_b(u_y) w_c(u_z) H_abc,   u = (x - x_first) / h per axis,
///     w_0 = -(u-1)(u-2)(u-3)/6, w_1 = u(u-2)(u-3)/2, w_2 = -u(u-1)(u-3)/2, w_3 = u(u-1)(u-2)/6,
///
/// and grad H is the derivative of the same polynomial (dw/du / h along its axis).
/// - Exact (to round-off) for a field that is a polynomial of degree <= 3 along each axis.
/// - For a smooth field the error is O(h^4) in H and O(h^3) in grad H (h: the node spacing, the
///   knob; tests/magnetic/test_tabulated_field.cpp measures the orders on the paper's magnets,
///   docs/magnetics.md the error against the speed).
/// - H is continuous across cell faces (both sides interpolate the same nodes on the face);
///   grad H jumps there by O(h^3), and its curl and antisymmetric part are O(h^3), not zero.
/// - Outside the grid there is no extrapolation: a point outside [first node, last node] (or a
///   non-finite one) is an InvalidArgument that names the point and the grid's extent.
/// - A map of H outside matter: B = mu0 H (flux_density's default).
///
/// Memory: 24 bytes per node (H as three doubles); `sample` refuses a spacing that would give more
/// than 1e8 nodes. Units: positions and spacing [m], H [A/m],
/// grad H [A/m^2].

#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/field_source.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

/// A uniform grid of nodes: node (i, j, k) at first_node_m + (i h_x, j h_y, k h_z).
struct FieldGrid {
  Vec3 first_node_m = Vec3::Zero();              ///< the node (0, 0, 0) [m], finite
  Vec3 spacing_m = Vec3::Ones();                 ///< h per axis [m], > 0
  std::array<std::size_t, 3> nodes = {4, 4, 4};  ///< nodes per axis, >= 4 (one cubic)

  [[nodiscard]] std::size_t node_count() const noexcept { return nodes[0] * nodes[1] * nodes[2]; }
  /// The nodes along axis 0, 1 or 2.
  [[nodiscard]] std::size_t nodes_along(int axis) const noexcept {
    return nodes[static_cast<std::size_t>(axis)];
  }
  /// The last node [m].
  [[nodiscard]] Vec3 last_node_m() const noexcept {
    Vec3 last = first_node_m;
    for (int k = 0; k < 3; ++k) last[k] += spacing_m[k] * static_cast<double>(nodes_along(k) - 1);
    return last;
  }
  /// The position of node (i, j, k) [m].
  [[nodiscard]] Vec3 node_m(std::size_t i, std::size_t j, std::size_t k) const noexcept {
    return first_node_m + Vec3(spacing_m[0] * static_cast<double>(i),
                               spacing_m[1] * static_cast<double>(j),
                               spacing_m[2] * static_cast<double>(k));
  }
  /// The storage index of node (i, j, k): z fastest.
  [[nodiscard]] std::size_t index(std::size_t i, std::size_t j, std::size_t k) const noexcept {
    return (i * nodes[1] + j) * nodes[2] + k;
  }
};

class TabulatedField {
 public:
  /// A field map: `field_A_m` [A/m] holds H at every node of `grid`, in FieldGrid::index order
  /// (z fastest). Throws InvalidArgument naming the offending member or node.
  TabulatedField(const FieldGrid& grid, std::vector<Vec3> field_A_m)
      : grid_(grid), field_(std::move(field_A_m)) {
    require_finite_vector("FieldGrid first_node_m [m]", grid.first_node_m);
    for (int k = 0; k < 3; ++k) {
      const std::string axis = std::to_string(k);
      require_positive("FieldGrid spacing_m[" + axis + "] [m]", grid.spacing_m[k]);
      if (grid.nodes_along(k) < 4) {
        throw InvalidArgument("FieldGrid nodes[" + axis + "]", std::to_string(grid.nodes_along(k)),
                              "at least 4 (the four nodes of one cubic)");
      }
      inverse_spacing_[k] = 1.0 / grid.spacing_m[k];
    }
    if (field_.size() != grid.node_count()) {
      throw InvalidArgument("TabulatedField field_A_m size", std::to_string(field_.size()),
                            "the grid's node count " + std::to_string(grid.node_count()));
    }
    for (std::size_t n = 0; n < field_.size(); ++n) {
      if (!field_[n].allFinite()) {
        require_finite_vector("TabulatedField field_A_m[" + std::to_string(n) + "] [A/m]",
                              field_[n]);
      }
    }
  }

  /// Samples `source` on the nodes spanning [lo_m, hi_m] (each axis hi > lo) at most
  /// `spacing_m` [m] apart: per axis ceil((hi - lo) / spacing) + 1 nodes, at least 4, spaced
  /// evenly from lo to hi. The grid must cover every point the field is asked at (the wrapped
  /// positions: the domain's box).
  template <FieldSource S>
  [[nodiscard]] static TabulatedField sample(const S& source, const Vec3& lo_m, const Vec3& hi_m,
                                             double spacing_m) {
    require_finite_vector("TabulatedField::sample lo_m [m]", lo_m);
    require_finite_vector("TabulatedField::sample hi_m [m]", hi_m);
    require_positive("TabulatedField::sample spacing_m [m]", spacing_m);
    FieldGrid grid;
    grid.first_node_m = lo_m;
    double total_nodes = 1.0;
    for (int k = 0; k < 3; ++k) {
      const double extent = hi_m[k] - lo_m[k];
      if (!(extent > 0.0)) {
        throw InvalidArgument(
            "TabulatedField::sample hi_m[" + std::to_string(k) + "] [m]",
            mrfluid::detail::format_value(hi_m[k]),
            "> lo_m[" + std::to_string(k) + "] = " + mrfluid::detail::format_value(lo_m[k]));
      }
      const double cells = std::ceil(extent / spacing_m);
      total_nodes *= std::max(4.0, cells + 1.0);
      if (!(total_nodes <= kMaxSampledNodes)) {
        throw InvalidArgument("TabulatedField::sample spacing_m [m]",
                              mrfluid::detail::format_value(spacing_m),
                              "a spacing that gives at most 1e8 nodes (2.4 GB) over [lo_m, hi_m]");
      }
      grid.nodes[static_cast<std::size_t>(k)] =
          std::max<std::size_t>(4, static_cast<std::size_t>(cells) + 1);
      grid.spacing_m[k] = extent / static_cast<double>(grid.nodes_along(k) - 1);
    }
    std::vector<Vec3> field(grid.node_count());
    for (std::size_t i = 0; i < grid.nodes[0]; ++i) {
      for (std::size_t j = 0; j < grid.nodes[1]; ++j) {
        for (std::size_t k = 0; k < grid.nodes[2]; ++k)
          field[grid.index(i, j, k)] = source.H(grid.node_m(i, j, k));
      }
    }
    return TabulatedField(grid, std::move(field));
  }

  [[nodiscard]] const FieldGrid& grid() const noexcept { return grid_; }
  /// H at the nodes [A/m], in FieldGrid::index order.
  [[nodiscard]] const std::vector<Vec3>& node_field_A_m() const noexcept { return field_; }
  /// The table's size [bytes].
  [[nodiscard]] std::size_t memory_bytes() const noexcept { return field_.size() * sizeof(Vec3); }

  [[nodiscard]] Vec3 H(const Vec3& x) const { return evaluate<false>(x).H_A_m; }
  [[nodiscard]] Mat3 grad_H(const Vec3& x) const { return evaluate<true>(x).grad_H_A_m2; }
  [[nodiscard]] FieldAndGradient field_and_gradient(const Vec3& x) const {
    return evaluate<true>(x);
  }

 private:
  /// One axis: the stencil's first node and the four weights (and their derivatives d/dx).
  struct AxisStencil {
    std::size_t first = 0;
    double weight[4] = {0.0, 0.0, 0.0, 0.0};
    double slope[4] = {0.0, 0.0, 0.0, 0.0};  ///< dw/dx [1/m]
  };

  [[nodiscard]] AxisStencil axis_stencil(const Vec3& x, int k) const {
    const double t = (x[k] - grid_.first_node_m[k]) * inverse_spacing_[k];  // in cells
    const double last = static_cast<double>(grid_.nodes_along(k) - 1);
    constexpr double round_off = 1e-9;  // a point on the last node's face, up to rounding
    if (!(t >= -round_off && t <= last + round_off)) throw_outside(x);
    // Cell floor(t), its stencil from the node before it, kept inside the grid.
    const double cell = std::floor(t);
    const double first = std::min(std::max(cell - 1.0, 0.0), last - 3.0);
    AxisStencil s;
    s.first = static_cast<std::size_t>(first);
    const double u = t - first;  // in [0, 3]
    const double u0 = u, u1 = u - 1.0, u2 = u - 2.0, u3 = u - 3.0;
    s.weight[0] = -u1 * u2 * u3 / 6.0;
    s.weight[1] = u0 * u2 * u3 / 2.0;
    s.weight[2] = -u0 * u1 * u3 / 2.0;
    s.weight[3] = u0 * u1 * u2 / 6.0;
    const double h_inv = inverse_spacing_[k];
    s.slope[0] = -(u2 * u3 + u1 * u3 + u1 * u2) / 6.0 * h_inv;
    s.slope[1] = (u2 * u3 + u0 * u3 + u0 * u2) / 2.0 * h_inv;
    s.slope[2] = -(u1 * u3 + u0 * u3 + u0 * u1) / 2.0 * h_inv;
    s.slope[3] = (u1 * u2 + u0 * u2 + u0 * u1) / 6.0 * h_inv;
    return s;
  }

  /// The tensor product, on plain doubles: along z first
  /// (the four nodes of a column are contiguous), then across x and y.
  template <bool with_gradient>
  [[nodiscard]] FieldAndGradient evaluate(const Vec3& x) const {
    const AxisStencil sx = axis_stencil(x, 0), sy = axis_stencil(x, 1), sz = axis_stencil(x, 2);
    const double* nodes = flat_data(field_);
    double h[3] = {0, 0, 0}, dh_dx[3] = {0, 0, 0}, dh_dy[3] = {0, 0, 0}, dh_dz[3] = {0, 0, 0};
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        const double* column =
            nodes + 3 * grid_.index(sx.first + static_cast<std::size_t>(a),
                                    sy.first + static_cast<std::size_t>(b), sz.first);
        double along[3] = {0, 0, 0}, along_slope[3] = {0, 0, 0};
        for (int c = 0; c < 4; ++c) {
          for (int q = 0; q < 3; ++q) {
            along[q] += sz.weight[c] * column[3 * c + q];
            if constexpr (with_gradient) along_slope[q] += sz.slope[c] * column[3 * c + q];
          }
        }
        const double wxy = sx.weight[a] * sy.weight[b];
        const double sxy = sx.slope[a] * sy.weight[b], wsy = sx.weight[a] * sy.slope[b];
        for (int q = 0; q < 3; ++q) {
          h[q] += wxy * along[q];
          if constexpr (with_gradient) {
            dh_dx[q] += sxy * along[q];
            dh_dy[q] += wsy * along[q];
            dh_dz[q] += wxy * along_slope[q];
          }
        }
      }
    }
    FieldAndGradient out;
    out.H_A_m = Vec3(h[0], h[1], h[2]);
    if constexpr (with_gradient) {
      out.grad_H_A_m2 << dh_dx[0], dh_dy[0], dh_dz[0],  // G(i, j) = dH_i / dx_j
          dh_dx[1], dh_dy[1], dh_dz[1],                 //
          dh_dx[2], dh_dy[2], dh_dz[2];
    }
    return out;
  }

  [[noreturn]] void throw_outside(const Vec3& x) const {
    std::ostringstream point, extent;
    point.precision(9);
    extent.precision(9);
    point << '(' << x[0] << ", " << x[1] << ", " << x[2] << ')';
    const Vec3 last = grid_.last_node_m();
    extent << "a point of the grid [" << grid_.first_node_m[0] << ", " << last[0] << "] x ["
           << grid_.first_node_m[1] << ", " << last[1] << "] x [" << grid_.first_node_m[2] << ", "
           << last[2] << "] m (no extrapolation: sample a grid that covers the domain)";
    throw InvalidArgument("TabulatedField point x [m]", point.str(), extent.str());
  }

  static constexpr double kMaxSampledNodes = 1e8;  ///< sample's limit: 2.4 GB of H

  FieldGrid grid_;
  std::vector<Vec3> field_;
  double inverse_spacing_[3] = {1.0, 1.0, 1.0};  ///< 1 / h per axis [1/m]
};

static_assert(FieldSource<TabulatedField>);

}  // namespace mrfluid::magnetic
