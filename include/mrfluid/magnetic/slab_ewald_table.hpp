#pragma once
/// \file slab_ewald_table.hpp
/// A trilinear table of the smooth part of the 2D-periodic dipole tensor, R(d) = T_per(d) - T(d)
/// (slab_ewald.hpp), and of its gradient, over the minimum-image cell |d_x| <= L_x/2,
/// |d_y| <= L_y/2, |d_z| <= Z. What SlabEwaldSum evaluates for every pair at every step.
///
/// The lattice is symmetric under d_q -> -d_q on each axis, so only the octant d >= 0 is stored
/// and a component with index set {a, b(, c)} picks up the sign prod s_q over its indices
/// (T_xy(-d_x, d_y, d_z) = -T_xy(d), D_xyz flips with each axis). R is smooth in the closed
/// cell (the nearest singularity, the next image, is >= L/2 away), so trilinear interpolation
/// on a grid of spacing h = L / n_cells errs by about (h^2 / 8) |R''|: the measured error against
/// the direct Ewald sum is in docs/long_range_report.md. Nodes: (n_x/2 + 1)(n_y/2 + 1)(n_z + 1),
/// x fastest. Each node is one 64-byte record (one cache line) of 16 floats, the 6 tensor and the
/// 10 gradient components side by side, so a lookup of both touches 8 cache lines, and the
/// x-neighbours of a cell are adjacent lines. Floats round each value by 6e-8 of itself, far
/// below the interpolation error (~1e-3 of max |R| at L/64; the moments' error in a scene, 3e-7,
/// is the same as with doubles: docs/parallel.md); interpolation is in double.

#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/slab_ewald.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace mrfluid::magnetic {

class SlabEwaldTable {
 public:
  /// \param ewald the lattice; \param max_height_m Z >= 0, the largest |d_z| tabulated [m];
  /// \param cells_per_period n >= 2: grid spacing L / n (even n puts a node on d = L/2).
  SlabEwaldTable(const SlabEwald& ewald, double max_height_m, std::size_t cells_per_period)
      : lx_(ewald.period_x_m()), ly_(ewald.period_y_m()) {
    require_in_range("SlabEwaldTable max_height_m", max_height_m, 0.0, 1e300);
    if (cells_per_period < 2) {
      throw InvalidArgument("SlabEwaldTable cells_per_period", std::to_string(cells_per_period),
                            "an integer >= 2");
    }
    const double h = std::min(lx_, ly_) / static_cast<double>(cells_per_period);
    cells_[0] = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(0.5 * lx_ / h)));
    cells_[1] = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(0.5 * ly_ / h)));
    cells_[2] = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(max_height_m / h)));
    extent_ = {0.5 * lx_, 0.5 * ly_, std::max(max_height_m, 1e-300)};
    for (int q = 0; q < 3; ++q) {
      const auto u = static_cast<std::size_t>(q);
      spacing_[u] = extent_[u] / static_cast<double>(cells_[u]);
      inverse_spacing_[u] = 1.0 / spacing_[u];
    }
    stride_y_ = cells_[0] + 1;
    stride_z_ = stride_y_ * (cells_[1] + 1);
    const std::size_t nodes = stride_z_ * (cells_[2] + 1);
    nodes_.resize(nodes);
    for (std::size_t iz = 0; iz <= cells_[2]; ++iz) {
      const SlabEwald::HeightFactors factors = ewald.height_factors(static_cast<double>(iz) * spacing_[2]);
      for (std::size_t iy = 0; iy <= cells_[1]; ++iy) {
        for (std::size_t ix = 0; ix <= cells_[0]; ++ix) {
          const Vec3 d(static_cast<double>(ix) * spacing_[0], static_cast<double>(iy) * spacing_[1],
                       static_cast<double>(iz) * spacing_[2]);
          Mat3 t;
          TensorGradient g;
          ewald.remainder(d, factors, t, &g);
          Node& node = nodes_[ix + iy * stride_y_ + iz * stride_z_];
          const std::array<double, 6> tv{t(0, 0), t(0, 1), t(0, 2), t(1, 1), t(1, 2), t(2, 2)};
          for (std::size_t k = 0; k < 6; ++k) node.value[k] = static_cast<float>(tv[k]);
          for (std::size_t k = 0; k < 10; ++k) {
            node.value[6 + k] = static_cast<float>(g.component[k]);
          }
        }
      }
    }
  }

  [[nodiscard]] double period_x_m() const noexcept { return lx_; }
  [[nodiscard]] double period_y_m() const noexcept { return ly_; }
  [[nodiscard]] double max_height_m() const noexcept { return extent_[2]; }
  [[nodiscard]] std::size_t node_count() const noexcept { return nodes_.size(); }

  /// Both at once (one cell search, one pass over the 8 corner records).
  void tensor_and_gradient(const Vec3& d, Mat3& t, TensorGradient& g) const noexcept {
    const Cell c = locate(d);
    std::array<double, 16> v{};
    interpolate<0, 16>(c, v);
    t = tensor_from(c, v.data());
    g = gradient_from(c, v.data() + 6);
  }
  /// R(d) [1/m^3] for a minimum-image separation d (|d_z| beyond the table is clamped).
  [[nodiscard]] Mat3 tensor(const Vec3& d) const noexcept { return tensor(locate(d)); }
  /// The gradient D_abc = d_c R_ab [1/m^4] at a minimum-image separation d.
  [[nodiscard]] TensorGradient gradient(const Vec3& d) const noexcept {
    return gradient(locate(d));
  }

 private:
  struct Cell {
    std::size_t node = 0;
    std::array<double, 3> fraction{};
    std::array<double, 3> sign{};
  };

  /// One node: R_xx R_xy R_xz R_yy R_yz R_zz, then the 10 gradient components.
  struct alignas(64) Node {
    std::array<float, 16> value{};
  };

  [[nodiscard]] Mat3 tensor(const Cell& c) const noexcept {
    std::array<double, 6> v{};
    interpolate<0, 6>(c, v);
    return tensor_from(c, v.data());
  }
  [[nodiscard]] TensorGradient gradient(const Cell& c) const noexcept {
    std::array<double, 10> v{};
    interpolate<6, 10>(c, v);
    return gradient_from(c, v.data());
  }

  /// R from its 6 interpolated octant components, with the signs of the octant.
  [[nodiscard]] static Mat3 tensor_from(const Cell& c, const double* v) noexcept {
    const double sxy = c.sign[0] * c.sign[1], sxz = c.sign[0] * c.sign[2];
    const double syz = c.sign[1] * c.sign[2];
    Mat3 t;
    t << v[0], sxy * v[1], sxz * v[2], sxy * v[1], v[3], syz * v[4], sxz * v[2], syz * v[4], v[5];
    return t;
  }

  /// grad R from its 10 interpolated octant components, with the signs of the octant.
  [[nodiscard]] static TensorGradient gradient_from(const Cell& c, const double* v) noexcept {
    TensorGradient g;
    std::copy(v, v + 10, g.component.begin());
    const double sx = c.sign[0], sy = c.sign[1], sz = c.sign[2];
    // xxx xxy xxz xyy xyz xzz yyy yyz yzz zzz: the product of the signs of the indices
    const std::array<double, 10> parity{sx, sy, sz, sx, sx * sy * sz, sx, sy, sz, sy, sz};
    for (std::size_t k = 0; k < 10; ++k) g.component[k] *= parity[k];
    return g;
  }

  [[nodiscard]] Cell locate(const Vec3& d) const noexcept {
    Cell c;
    std::array<std::size_t, 3> index{};
    for (int q = 0; q < 3; ++q) {
      const auto u = static_cast<std::size_t>(q);
      c.sign[u] = d[q] < 0.0 ? -1.0 : 1.0;
      const double w = std::min(std::abs(d[q]), extent_[u]) * inverse_spacing_[u];
      const std::size_t i = std::min(static_cast<std::size_t>(w), cells_[u] - 1);
      index[u] = i;
      c.fraction[u] = w - static_cast<double>(i);
    }
    c.node = index[0] + index[1] * stride_y_ + index[2] * stride_z_;
    return c;
  }

  /// out[k] = the trilinear interpolation of node component Offset + k.
  template <std::size_t Offset, std::size_t K>
  void interpolate(const Cell& c, std::array<double, K>& out) const noexcept {
    const double fx = c.fraction[0], fy = c.fraction[1], fz = c.fraction[2];
    const std::array<double, 8> weight{(1 - fx) * (1 - fy) * (1 - fz),
                                       fx * (1 - fy) * (1 - fz),
                                       (1 - fx) * fy * (1 - fz),
                                       fx * fy * (1 - fz),
                                       (1 - fx) * (1 - fy) * fz,
                                       fx * (1 - fy) * fz,
                                       (1 - fx) * fy * fz,
                                       fx * fy * fz};
    const std::array<std::size_t, 8> node{c.node,
                                          c.node + 1,
                                          c.node + stride_y_,
                                          c.node + stride_y_ + 1,
                                          c.node + stride_z_,
                                          c.node + stride_z_ + 1,
                                          c.node + stride_z_ + stride_y_,
                                          c.node + stride_z_ + stride_y_ + 1};
    // Summed in float, as the nodes are stored: four components per SSE operation instead of
    // two, and no conversion per corner (the table's build in the dense slab sum, 12% faster).
    // The rounding (~1e-7 relative) is that of the stored nodes, far below the table's
    // interpolation error (~1e-5 at L/64).
    std::array<float, K> sum{};
    for (std::size_t corner = 0; corner < 8; ++corner) {
      const float* v = nodes_[node[corner]].value.data() + Offset;
      const auto w = static_cast<float>(weight[corner]);
      for (std::size_t k = 0; k < K; ++k) sum[k] += w * v[k];
    }
    for (std::size_t k = 0; k < K; ++k) out[k] = static_cast<double>(sum[k]);
  }

  double lx_, ly_;
  std::array<std::size_t, 3> cells_{};
  std::array<double, 3> extent_{}, spacing_{}, inverse_spacing_{};
  std::size_t stride_y_ = 0, stride_z_ = 0;
  std::vector<Node> nodes_;
};

}  // namespace mrfluid::magnetic
