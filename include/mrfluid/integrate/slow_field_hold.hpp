#pragma once
/// \file slow_field_hold.hpp
/// The forces of the slow field policies between their evaluations (multiple time stepping,
/// SimulationOptions::slow_interval_steps): held as the last refresh left them, or extrapolated
/// along the line through the last two refreshes,
///
///     F(t) = F_k + f (F_k - F_{k-1}),   f = (s - s_k) / (s_k - s_{k-1}),
///
/// s the evaluation's step and s_k, s_{k-1} the steps of the last two refreshes. A held force
/// lags by O(K dt); the extrapolated one by O((K dt)^2) where the force changes smoothly over an
/// interval (a predictor in the sense of Kolafa's extrapolated induced dipoles, J. Comput. Chem.
/// 25 (2004) 335). Until two refreshes of the same particles exist, f = 0. The stored energy is
/// held either way. Torques follow the forces.

#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace mrfluid::detail {

class SlowFieldHold {
 public:
  /// Before the slow policies refresh at evaluation step `step` for `n` particles: the arrays
  /// they add into, zeroed; with `keep_previous`, the last refresh's forces are kept for
  /// extrapolation.
  void begin_refresh(Index n, std::uint64_t step, bool keep_previous) {
    if (keep_previous && has_refresh_ && force_.size() == n) {
      std::swap(previous_force_, force_);
      std::swap(previous_torque_, torque_);
      previous_step_ = step_;
      has_previous_ = step > previous_step_;
    } else {
      has_previous_ = false;
    }
    force_.assign(n, Vec3::Zero());
    torque_.assign(n, Vec3::Zero());
    stored_J_ = 0.0;
    step_ = step;
    has_refresh_ = true;
  }
  [[nodiscard]] std::span<Vec3> force_N() noexcept { return force_; }
  [[nodiscard]] std::span<Vec3> torque_Nm() noexcept { return torque_; }
  [[nodiscard]] double& stored_J() noexcept { return stored_J_; }
  [[nodiscard]] double stored_J() const noexcept { return stored_J_; }
  /// The held forces of the last refresh [N].
  [[nodiscard]] std::span<const Vec3> force_N() const noexcept { return force_; }

  /// f at evaluation step `step` of `n` particles (0: held, no history, or the refresh itself).
  [[nodiscard]] double extrapolation(std::uint64_t step, Index n) const noexcept {
    if (!has_previous_ || step <= step_ || previous_force_.size() != n) return 0.0;
    return static_cast<double>(step - step_) / static_cast<double>(step_ - previous_step_);
  }

  /// F_k + f (F_k - F_{k-1}) of particle i [N].
  [[nodiscard]] Vec3 applied_force_N(Index i, double fraction) const noexcept {
    return fraction == 0.0 ? force_[i] : Vec3(force_[i] + fraction * (force_[i] - previous_force_[i]));
  }

  /// force += F_k + f (F_k - F_{k-1}), torque likewise.
  void add_to(std::span<Vec3> force, std::span<Vec3> torque, double fraction) const noexcept {
    const Index n = force_.size();
    if (fraction == 0.0) {
      for (Index i = 0; i < n; ++i) {
        force[i] += force_[i];
        torque[i] += torque_[i];
      }
      return;
    }
    for (Index i = 0; i < n; ++i) {
      force[i] += force_[i] + fraction * (force_[i] - previous_force_[i]);
      torque[i] += torque_[i] + fraction * (torque_[i] - previous_torque_[i]);
    }
  }

  /// The held forces move with their particles (Simulation::reorder; detail::permute_slots).
  void reorder(std::span<const Index> order) {
    permute_slots(force_, order);
    permute_slots(torque_, order);
    permute_slots(previous_force_, order);
    permute_slots(previous_torque_, order);
  }

  void save(OutArchive& out) const {
    out.write(force_);
    out.write(torque_);
    out.write(stored_J_);
    out.write(previous_force_);
    out.write(previous_torque_);
    out.write(step_);
    out.write(previous_step_);
    out.write(has_refresh_);
    out.write(has_previous_);
  }
  void load(InArchive& in) {
    in.read(force_);
    in.read(torque_);
    in.read(stored_J_);
    in.read(previous_force_);
    in.read(previous_torque_);
    in.read(step_);
    in.read(previous_step_);
    in.read(has_refresh_);
    in.read(has_previous_);
  }

 private:
  std::vector<Vec3> force_, torque_;                    ///< of the last refresh [N], [N m]
  std::vector<Vec3> previous_force_, previous_torque_;  ///< of the refresh before [N], [N m]
  double stored_J_ = 0.0;                               ///< the slow policies' energy [J]
  std::uint64_t step_ = 0, previous_step_ = 0;          ///< evaluation steps of the two refreshes
  bool has_refresh_ = false, has_previous_ = false;
};

}  // namespace mrfluid::detail
