#pragma once
/// \file particles.hpp
/// The particle state as a structure of arrays.
///
/// One contiguous array per quantity (positions, velocities, ..., radii, masses), so that force
/// kernels stream through memory and vectorize. Polydisperse: every particle has its own radius,
/// mass, moment of inertia and permeability. A particle's *id* is permanent; its *index* is the
/// storage slot and may change when particles are reordered (see reorder()).

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"

#include <algorithm>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mrfluid {

namespace detail {
/// values[k] <- values[order[k]] (new slot k holds what slot order[k] held), as
/// Particles::reorder moves the particles. An array of another size than `order` (empty: not
/// yet set; or of another length, e.g. three values per particle) is left alone: it is
/// recomputed before it is read. `order` is a permutation (Particles::reorder checks it).
template <class Vector>
void permute_slots(Vector& values, std::span<const Index> order) {
  if (values.size() != order.size()) return;
  Vector copy(values.size());
  for (Index k = 0; k < order.size(); ++k) copy[k] = std::move(values[order[k]]);
  values = std::move(copy);
}
}  // namespace detail

/// Everything needed to add one sphere. Give either density_kg_m3 or mass_kg (mass wins if > 0).
struct ParticleSpec {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_m_s = Vec3::Zero();
  Vec3 angular_velocity_rad_s = Vec3::Zero();
  double radius_m = 0.0;
  double density_kg_m3 = 0.0;
  double mass_kg = 0.0;
  double relative_permeability = 1.0;  ///< mu_r >= 1 (1: non-magnetic)
};

class Particles {
 public:
  Particles() = default;

  /// Adds a sphere; validates it and returns its index. Its id is the next unused id.
  Index add(const ParticleSpec& spec) {
    const std::string who = "particle " + std::to_string(next_id_) + " ";
    require_finite_vector(who + "position_m", spec.position_m);
    require_finite_vector(who + "velocity_m_s", spec.velocity_m_s);
    require_finite_vector(who + "angular_velocity_rad_s", spec.angular_velocity_rad_s);
    require_positive(who + "radius_m", spec.radius_m);
    const double volume = 4.0 / 3.0 * constants::pi * spec.radius_m * spec.radius_m * spec.radius_m;
    double mass = spec.mass_kg;
    if (mass == 0.0) {
      require_positive(who + "density_kg_m3 (or mass_kg)", spec.density_kg_m3);
      mass = spec.density_kg_m3 * volume;
    }
    require_positive(who + "mass_kg", mass);
    require_finite(who + "relative_permeability", spec.relative_permeability);
    if (!(spec.relative_permeability >= 1.0)) {
      throw InvalidArgument(who + "relative_permeability",
                            detail::format_value(spec.relative_permeability),
                            "a number >= 1 (linear para- or ferromagnetic material)");
    }
    position_.push_back(spec.position_m);
    velocity_.push_back(spec.velocity_m_s);
    angular_velocity_.push_back(spec.angular_velocity_rad_s);
    force_.push_back(Vec3::Zero());
    torque_.push_back(Vec3::Zero());
    magnetic_moment_.push_back(Vec3::Zero());
    radius_.push_back(spec.radius_m);
    max_radius_m_ = std::max(max_radius_m_, spec.radius_m);
    mass_.push_back(mass);
    inertia_.push_back(0.4 * mass * spec.radius_m * spec.radius_m);  // solid sphere, 2/5 m r^2
    relative_permeability_.push_back(spec.relative_permeability);
    id_.push_back(next_id_++);
    image_.push_back(ImageCount::Zero());
    return position_.size() - 1;
  }

  [[nodiscard]] Index size() const noexcept { return position_.size(); }
  [[nodiscard]] bool empty() const noexcept { return position_.empty(); }

  // Per-particle arrays. Mutable spans let integrators and tests write values but never resize.
  std::span<Vec3> position() noexcept { return position_; }                ///< [m], wrapped
  std::span<Vec3> velocity() noexcept { return velocity_; }                ///< [m/s]
  std::span<Vec3> angular_velocity() noexcept { return angular_velocity_; }  ///< [rad/s]
  std::span<Vec3> force() noexcept { return force_; }                      ///< [N]
  std::span<Vec3> torque() noexcept { return torque_; }                    ///< [N m]
  std::span<Vec3> magnetic_moment() noexcept { return magnetic_moment_; }  ///< [A m^2]
  std::span<ImageCount> image() noexcept { return image_; }
  [[nodiscard]] std::span<const Vec3> position() const noexcept { return position_; }
  [[nodiscard]] std::span<const Vec3> velocity() const noexcept { return velocity_; }
  [[nodiscard]] std::span<const Vec3> angular_velocity() const noexcept { return angular_velocity_; }
  [[nodiscard]] std::span<const Vec3> force() const noexcept { return force_; }
  [[nodiscard]] std::span<const Vec3> torque() const noexcept { return torque_; }
  [[nodiscard]] std::span<const Vec3> magnetic_moment() const noexcept { return magnetic_moment_; }
  [[nodiscard]] std::span<const ImageCount> image() const noexcept { return image_; }
  [[nodiscard]] std::span<const double> radius() const noexcept { return radius_; }   ///< [m]
  [[nodiscard]] std::span<const double> mass() const noexcept { return mass_; }       ///< [kg]
  [[nodiscard]] std::span<const double> inertia() const noexcept { return inertia_; }  ///< [kg m^2]
  [[nodiscard]] std::span<const double> relative_permeability() const noexcept {
    return relative_permeability_;
  }
  [[nodiscard]] std::span<const ParticleId> id() const noexcept { return id_; }

  /// The largest radius [m] (0 when empty); neighbour cells are sized from it. Kept as the
  /// particles are added (radii change no other way), since the force passes ask for it every
  /// step and a scan of the radii was ~5% of a contact-only step.
  [[nodiscard]] double max_radius() const noexcept { return max_radius_m_; }

  /// Unwrapped (continuous) position of particle i [m].
  [[nodiscard]] Vec3 unwrapped_position(Index i, const Domain& domain) const noexcept {
    return domain.unwrap(position_[i], image_[i]);
  }

  /// Throws InvalidArgument naming the first particle outside the bounded extent of `domain`
  /// (its centre beyond a wall), wider than the domain along a bounded axis (a box thinner than
  /// its diameter: it would press on both walls at once), or with a non-finite state.
  void validate(const Domain& domain) const {
    for (Index i = 0; i < size(); ++i) {
      const std::string who = "particle " + std::to_string(id_[i]) + " ";
      require_finite_vector(who + "position_m", position_[i]);
      require_finite_vector(who + "velocity_m_s", velocity_[i]);
      require_finite_vector(who + "angular_velocity_rad_s", angular_velocity_[i]);
      for (int k = 0; k < 3; ++k) {
        if (!domain.periodic(k) && 2.0 * radius_[i] > domain.length()[k]) {
          throw InvalidArgument(who + "radius_m", detail::format_value(radius_[i]),
                                "a diameter <= the domain's length along bounded axis " +
                                    std::to_string(k) + ", " + detail::format_value(domain.length()[k]) +
                                    " m (a box thinner than one diameter)");
        }
      }
      if (!domain.inside_bounded_extent(position_[i])) {
        std::string range = "inside the bounded extent of the domain:";
        for (int k = 0; k < 3; ++k) {
          if (!domain.periodic(k)) {
            range += " axis " + std::to_string(k) + " in [" + detail::format_value(domain.lo()[k]) +
                     ", " + detail::format_value(domain.hi()[k]) + "]";
          }
        }
        const Vec3& x = position_[i];
        throw InvalidArgument(who + "position_m",
                              "(" + detail::format_value(x[0]) + ", " + detail::format_value(x[1]) +
                                  ", " + detail::format_value(x[2]) + ")",
                              range);
      }
    }
  }

  /// Reorders storage: new slot k holds the particle that was in slot order[k]. Ids travel with
  /// their particles. Anything indexed by slot (pair lists, per-particle policy state) must be
  /// rebuilt or permuted by its owner afterwards.
  void reorder(std::span<const Index> order) {
    if (order.size() != size()) {
      throw InvalidArgument("Particles::reorder order.size()", std::to_string(order.size()),
                            "the number of particles, " + std::to_string(size()));
    }
    std::vector<bool> seen(size(), false);
    for (const Index k : order) {
      if (k >= size() || seen[k]) {
        throw InvalidArgument("Particles::reorder order", std::to_string(k),
                              "a permutation of 0.." + std::to_string(size() - 1));
      }
      seen[k] = true;
    }
    auto permute = [&](auto& v) { detail::permute_slots(v, order); };
    permute(position_); permute(velocity_); permute(angular_velocity_); permute(force_);
    permute(torque_); permute(magnetic_moment_); permute(radius_); permute(mass_);
    permute(inertia_); permute(relative_permeability_); permute(id_); permute(image_);
  }

  /// Checkpoint hook (core/serialization.hpp): the whole state, bit for bit.
  void save(OutArchive& out) const {
    out.write(position_); out.write(velocity_); out.write(angular_velocity_); out.write(force_);
    out.write(torque_); out.write(magnetic_moment_); out.write(radius_); out.write(mass_);
    out.write(inertia_); out.write(relative_permeability_); out.write(id_); out.write(image_);
    out.write(next_id_);
  }
  void load(InArchive& in) {
    in.read(position_); in.read(velocity_); in.read(angular_velocity_); in.read(force_);
    in.read(torque_); in.read(magnetic_moment_); in.read(radius_); in.read(mass_);
    in.read(inertia_); in.read(relative_permeability_); in.read(id_); in.read(image_);
    in.read(next_id_);
    max_radius_m_ = radius_.empty() ? 0.0 : *std::max_element(radius_.begin(), radius_.end());
  }

 private:
  std::vector<Vec3> position_, velocity_, angular_velocity_, force_, torque_, magnetic_moment_;
  std::vector<double> radius_, mass_, inertia_, relative_permeability_;
  std::vector<ParticleId> id_;
  std::vector<ImageCount> image_;
  ParticleId next_id_ = 0;
  double max_radius_m_ = 0.0;  ///< the largest of radius_ [m] (derived, not saved)
};

}  // namespace mrfluid
