#pragma once
/// \file slab_ewald_lattice.hpp
/// One slab cell's lattice for SlabEwaldSum (slab_ewald_sum.hpp): the smooth rest
/// R = T_per - T of the 2D-periodic dipole tensor at a minimum-image separation d, from the
/// trilinear table (slab_ewald_table.hpp) or the direct Ewald sum (slab_ewald.hpp), its
/// gradient grad R, the self images' tensor R(0) = sum'_n T(n), and the minimum image on the two
/// periodic axes. The lattice (the Ewald sum, its table and R(0)) is built once per cell and held
/// by a shared pointer, so copies of a Sum share the table (4.5 MB at the paper's cell).

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/slab_ewald.hpp"
#include "mrfluid/magnetic/slab_ewald_table.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"

#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <utility>

namespace mrfluid::magnetic {

class SlabEwaldLattice {
 public:
  /// Builds the lattice of `domain`'s cell (periods L_x, L_y; the table covers
  /// |d_z| <= L_z), unless the one held has the same periods exactly and a height >= L_z.
  /// `tolerance`: the Ewald sums' relative truncation; `table_cells_per_period`: 0 for the
  /// direct sum per call, else the table's cells per period. Throws InvalidArgument (from
  /// SlabEwald) for a period ratio the Ewald sum does not cover.
  void ensure(const Domain& domain, double tolerance, Index table_cells_per_period) {
    const Vec3 l = domain.length();
    period_x_ = l.x();
    period_y_ = l.y();
    inverse_period_x_ = 1.0 / period_x_;
    inverse_period_y_ = 1.0 / period_y_;
    if (data_ && std::equal_to<>{}(data_->ewald.period_x_m(), l.x()) &&
        std::equal_to<>{}(data_->ewald.period_y_m(), l.y()) && data_->height_m >= l.z()) {
      return;
    }
    auto data = std::make_shared<Data>(Data{SlabEwald(l.x(), l.y(), tolerance), std::nullopt, l.z(), Mat3::Zero()});
    if (table_cells_per_period > 0) data->table.emplace(data->ewald, l.z(), table_cells_per_period);
    data->ewald.remainder(Vec3::Zero(), data->self, nullptr);
    data_ = std::move(data);
  }
  [[nodiscard]] bool ready() const noexcept { return static_cast<bool>(data_); }

  /// R(d) [1/m^3] (and grad R [1/m^4] into `gradient` when not null) at a minimum-image
  /// separation d (valid when `ready`).
  void smooth(const Vec3& d, Mat3& tensor, TensorGradient* gradient) const noexcept {
    if (data_->table) {
      if (gradient != nullptr) {
        data_->table->tensor_and_gradient(d, tensor, *gradient);
      } else {
        tensor = data_->table->tensor(d);
      }
    } else {
      data_->ewald.remainder(d, tensor, gradient);
    }
  }
  /// grad R(d) [1/m^4] at a minimum-image separation d (valid when `ready`).
  [[nodiscard]] TensorGradient smooth_gradient(const Vec3& d) const noexcept {
    if (data_->table) return data_->table->gradient(d);
    Mat3 t;
    TensorGradient g;
    data_->ewald.remainder(d, t, &g);
    return g;
  }
  /// R(0) = sum'_n T(n) [1/m^3], a particle's own images (zero before `ensure`).
  [[nodiscard]] Mat3 self() const noexcept { return data_ ? data_->self : Mat3::Zero(); }

  /// The minimum image of x_j - x_i [m] on the two periodic axes (z as it is).
  [[nodiscard]] Vec3 separation(const Vec3& xi, const Vec3& xj) const noexcept {
    Vec3 d = xj - xi;
    d.x() -= period_x_ * std::nearbyint(d.x() * inverse_period_x_);
    d.y() -= period_y_ * std::nearbyint(d.y() * inverse_period_y_);
    return d;
  }

 private:
  struct Data {
    SlabEwald ewald;
    std::optional<SlabEwaldTable> table;
    double height_m = 0.0;  ///< the largest |d_z| the table covers [m]
    Mat3 self = Mat3::Zero();
  };
  std::shared_ptr<const Data> data_;
  double period_x_ = 1.0, period_y_ = 1.0, inverse_period_x_ = 1.0, inverse_period_y_ = 1.0;  ///< [m], [1/m]
};

}  // namespace mrfluid::magnetic
