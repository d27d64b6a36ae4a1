#pragma once
/// \file runaway_overlap.hpp
/// Runaway-overlap detector (Magnetics II, part 1b): a small policy with an `end_step` hook
/// (core/concepts.hpp; and an empty `compute_field`, which makes it a member of a force set)
/// that watches the largest overlap of any pair against a threshold and says
/// so, with what it would take to hold it.
///
/// With the paper's soft spring (k = 3 N/m) the magnetic attraction of touching spheres outgrows
/// the spring: a touching pair has no stable static balance above a local field of about
/// 7.7e4 A/m with point dipoles (2.5e4 A/m for a long chain; docs/magnetics.md), and then the
/// overlap runs away (with point dipoles into the polarization catastrophe; with the regularised
/// kernel to a large but bounded overlap). Every `check_every_steps` steps, over the pairs in
/// contact (minimum image on periodic axes; the detector's own Verlet list of overlapping pairs
/// with a skin of a quarter of the largest radius, neighbour/verlet_list.hpp, so O(N): a few us
/// per check for N = 362, where the all-pairs loop it replaced took ~45 us):
///
///     fraction = max_ij delta_ij / (R_i + R_j),    delta_ij = R_i + R_j - |d_ij|,
///
/// and when it exceeds `overlap_fraction_threshold` it reports, for that pair:
///   - the overlap delta [m] and the fraction;
///   - the local field |H_loc| [A/m] at the pair, (|m_i|/alpha_i + |m_j|/alpha_j)/2 from the moments
///     the field policy left in Particles (exact for the linear law m = alpha H_loc, alpha =
///     4 pi a^3 beta; for a saturating law, the field that would induce the moment linearly);
///   - the magnetic attraction of the pair F = F_i . n_ij [N] (Kernel at the current distance and
///     moments; the direct pair force, a lower bound of the load on a bond inside a chain, which
///     is about zeta(3) = 1.2 times larger);
///   - the contact stiffness that would hold that force at the threshold,
///     k_needed = max(F, k delta) / (threshold (R_i + R_j)) [N/m], where k delta (the load the
///     current spring carries at a quasi-static balance, e.g. a bond inside a chain) counts when
///     the parameter contact_stiffness_N_m = k is given;
///   - the time step the contact stability estimate then requires for the pair's reduced mass
///     m* (and the contact's damping c, parameter): dt = 2 / (sqrt(k_needed/m* + (c/m*)^2) + c/m*)
///     [s] (the estimate of contact::spring_dashpot_time_step_s with the resolved timing);
///   - the pair's closing speed v = (v_i - v_j) . n_ij [m/s] and the stiffness that also stops
///     that approach within the threshold overlap delta_t = threshold (R_i + R_j), by energy:
///     k_impact = k_needed + m* max(v, 0)^2 / delta_t^2 [N/m] (when the pair crosses the threshold
///     with a spring k_now, k_needed ~ k_now and this is (1/2) k_impact delta_t^2 = (1/2) k_now
///     delta_t^2 + (1/2) m* v^2), with its time step. In strong fields the impacts of spheres
///     snapping together, not the static loads, set the overlap (docs/robustness.md, "Hard
///     cases": at 0.5 T and a 1% threshold Table 1's spring gets a static estimate of about 45
///     N/m and an impact estimate of 235-360 N/m; holding 1% of d takes 500-750 N/m); iterating
///     k <- k_impact over short windows converges in a few runs.
/// As warnings (flags, delivered to SimulationOptions::warnings, one per quantity, naming the
/// pair), once when the fraction first exceeds the threshold and again each time it grows by a
/// further `repeat_factor`; or, with `stop_on_runaway`, as a SimulationError carrying all of it
/// in one message. `last_event()` keeps the latest report.
///
/// Parameters: overlap_fraction_threshold in (0, 1] (default 0.1 of R_i + R_j);
/// stop_on_runaway (default false); check_every_steps >= 1 (default 1); repeat_factor > 1
/// (default 1.25); contact_damping_N_s_m c >= 0 [N s/m] (default 0).

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/linear_magnetization.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"
#include "mrfluid/neighbour/cell_list.hpp"
#include "mrfluid/neighbour/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <utility>

namespace mrfluid::magnetic {

/// What the detector found at its latest report.
struct OverlapEvent {
  std::uint64_t step = 0;
  double time_s = 0.0;
  ParticleId id_i = -1, id_j = -1;
  double overlap_m = 0.0;             ///< delta [m]
  double overlap_fraction = 0.0;      ///< delta / (R_i + R_j)
  double local_field_A_m = 0.0;       ///< |H_loc| at the pair [A/m]
  double magnetic_force_N = 0.0;      ///< attraction of the pair along n_ij [N]
  double stiffness_needed_N_m = 0.0;  ///< k that holds it at the threshold [N/m]
  double time_step_needed_s = 0.0;    ///< contact stability limit with that k [s]
  double approach_speed_m_s = 0.0;    ///< closing speed (v_i - v_j) . n_ij of the pair [m/s]
  /// k that also stops the approach within the threshold, stiffness_needed + m* v^2 / delta_t^2
  /// (v the closing speed, 0 if separating; delta_t the threshold overlap) [N/m]
  double impact_stiffness_needed_N_m = 0.0;
  double impact_time_step_needed_s = 0.0;  ///< contact stability limit with that k [s]
};

struct RunawayOverlapParameters {
  double overlap_fraction_threshold = 0.1;  ///< (0, 1]: of R_i + R_j
  bool stop_on_runaway = false;             ///< SimulationError instead of warnings
  std::uint64_t check_every_steps = 1;      ///< >= 1
  double repeat_factor = 1.25;              ///< > 1: warn again once the fraction grew by this
  double contact_damping_N_s_m = 0.0;       ///< c >= 0 [N s/m], for the time-step estimate
  /// k >= 0 [N/m] of the contact law now in use, 0 if unknown. Inside a chain the load on a bond
  /// exceeds the pair's own attraction; at a quasi-static balance it is k delta, so with k known
  /// the needed stiffness uses the larger of the two loads.
  double contact_stiffness_N_m = 0.0;

  void validate() const {
    require_in_range("RunawayOverlapParameters::overlap_fraction_threshold",
                     overlap_fraction_threshold, 1e-12, 1.0);
    if (check_every_steps < 1) {
      throw InvalidArgument("RunawayOverlapParameters::check_every_steps", "0", "an integer >= 1");
    }
    require_in_range("RunawayOverlapParameters::repeat_factor", repeat_factor, 1.0 + 1e-12, 1e300);
    require_in_range("RunawayOverlapParameters::contact_damping_N_s_m", contact_damping_N_s_m, 0.0,
                     1e300);
    require_in_range("RunawayOverlapParameters::contact_stiffness_N_m", contact_stiffness_N_m, 0.0,
                     1e300);
  }
};

template <DipoleKernel Kernel = VolumeAveragedDipole>
class RunawayOverlapDetector {
 public:
  using Parameters = RunawayOverlapParameters;

  RunawayOverlapDetector() : RunawayOverlapDetector(Parameters{}) {}
  explicit RunawayOverlapDetector(const Parameters& parameters, Kernel kernel = Kernel{})
      : parameters_(parameters), kernel_(std::move(kernel)) {
    parameters_.validate();
  }
  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }

  /// A field policy that adds nothing (so that it can sit in a force set); the check runs in
  /// end_step, after the step, on the end-of-step positions and the moments of that evaluation.
  void compute_field(const Particles& /*particles*/, const Domain& /*domain*/,
                     const StepContext& /*ctx*/, FieldOutput& /*out*/) const noexcept {}

  void end_step(const Particles& particles, const StepContext& ctx) {
    if (ctx.step % parameters_.check_every_steps != 0 || ctx.domain == nullptr) return;
    const Domain& domain = *ctx.domain;
    const auto x = particles.position();
    const auto a = particles.radius();
    double worst = 0.0;
    Index wi = 0, wj = 0;
    for (const neighbour::Pair& pair : overlapping_candidates(particles, domain)) {
      const Index i = pair.i, j = pair.j;
      const double contact = a[i] + a[j];
      const Vec3 d = domain.minimum_image(x[j] - x[i]);
      const double r_sq = d.squaredNorm();
      if (r_sq >= contact * contact) continue;
      const double fraction = 1.0 - std::sqrt(r_sq) / contact;
      if (fraction > worst) {
        worst = fraction;
        wi = i;
        wj = j;
      }
    }
    largest_fraction_ = worst;
    const double threshold = parameters_.overlap_fraction_threshold;
    if (worst <= threshold) {
      reported_fraction_ = 0.0;  // re-arm
      return;
    }
    if (reported_fraction_ > 0.0 && worst < parameters_.repeat_factor * reported_fraction_) return;
    reported_fraction_ = worst;
    event_ = describe_pair(particles, domain, wi, wj, ctx);
    if (parameters_.stop_on_runaway) throw SimulationError(ctx.step, message(event_));
    ctx.flag("runaway overlap: largest overlap / (R_i + R_j) above the detector's threshold",
             event_.id_i, event_.id_j, event_.overlap_fraction);
    ctx.flag("runaway overlap: local field |H_loc| at the pair [A/m]", event_.id_i, event_.id_j,
             event_.local_field_A_m);
    ctx.flag("runaway overlap: magnetic attraction of the pair [N]", event_.id_i, event_.id_j,
             event_.magnetic_force_N);
    ctx.flag("runaway overlap: contact stiffness that would hold it at the threshold [N/m]",
             event_.id_i, event_.id_j, event_.stiffness_needed_N_m);
    ctx.flag(
        "runaway overlap: time step the contact stability estimate requires with that "
        "stiffness [s]",
        event_.id_i, event_.id_j, event_.time_step_needed_s);
  }

  /// The latest report (all zero before the first).
  [[nodiscard]] const OverlapEvent& last_event() const noexcept { return event_; }
  /// The largest overlap / (R_i + R_j) at the latest check.
  [[nodiscard]] double largest_overlap_fraction() const noexcept { return largest_fraction_; }

  /// One sentence with everything the report holds.
  [[nodiscard]] std::string message(const OverlapEvent& e) const {
    std::ostringstream s;
    s.precision(4);
    s << "runaway overlap: particles " << e.id_i << " and " << e.id_j << " overlap by "
      << e.overlap_m << " m = " << e.overlap_fraction << " of R_i + R_j (threshold "
      << parameters_.overlap_fraction_threshold << ") at t = " << e.time_s
      << " s; local field |H| = " << e.local_field_A_m << " A/m, magnetic attraction "
      << e.magnetic_force_N << " N; a contact stiffness of " << e.stiffness_needed_N_m
      << " N/m would hold it at the threshold, and needs a time step <= " << e.time_step_needed_s
      << " s; closing at " << e.approach_speed_m_s << " m/s, a stiffness of "
      << e.impact_stiffness_needed_N_m << " N/m would also stop the approach within the threshold ("
      << "time step <= " << e.impact_time_step_needed_s << " s)";
    return s.str();
  }

  void save(OutArchive& out) const {
    out.write(reported_fraction_);
    out.write(largest_fraction_);
  }
  void load(InArchive& in) {
    in.read(reported_fraction_);
    in.read(largest_fraction_);
  }

 private:
  [[nodiscard]] OverlapEvent describe_pair(const Particles& particles, const Domain& domain,
                                           Index i, Index j, const StepContext& ctx) const {
    const auto a = particles.radius();
    const auto m = particles.magnetic_moment();
    const auto mu_r = particles.relative_permeability();
    const auto mass = particles.mass();
    const Vec3 d = domain.minimum_image(particles.position()[j] - particles.position()[i]);
    const double r = d.norm();
    OverlapEvent e;
    e.step = ctx.step;
    e.time_s = ctx.time_s;
    e.id_i = particles.id()[i];
    e.id_j = particles.id()[j];
    e.overlap_m = a[i] + a[j] - r;
    e.overlap_fraction = e.overlap_m / (a[i] + a[j]);
    const double alpha_i = sphere_polarizability_m3(a[i], mu_r[i]);
    const double alpha_j = sphere_polarizability_m3(a[j], mu_r[j]);
    e.local_field_A_m = 0.5 * ((alpha_i > 0.0 ? m[i].norm() / alpha_i : 0.0) +
                               (alpha_j > 0.0 ? m[j].norm() / alpha_j : 0.0));
    if (r > 0.0) {
      const Vec3 unit = d / r;
      e.magnetic_force_N =
          kernel_.coupling(r, a[i], a[j]).force_on_i(unit, r, m[i], m[j]).dot(unit);
      e.approach_speed_m_s = (particles.velocity()[i] - particles.velocity()[j]).dot(unit);
    }
    const double spring_load_N = parameters_.contact_stiffness_N_m * e.overlap_m;
    const double threshold_overlap_m = parameters_.overlap_fraction_threshold * (a[i] + a[j]);
    e.stiffness_needed_N_m =
        std::max({e.magnetic_force_N, spring_load_N, 0.0}) / threshold_overlap_m;
    const double reduced = mass[i] * mass[j] / (mass[i] + mass[j]);
    e.time_step_needed_s = contact_time_step_s(e.stiffness_needed_N_m, reduced);
    const double closing = std::max(e.approach_speed_m_s, 0.0);
    e.impact_stiffness_needed_N_m = e.stiffness_needed_N_m + reduced * closing * closing /
                                                                 (threshold_overlap_m * threshold_overlap_m);
    e.impact_time_step_needed_s = contact_time_step_s(e.impact_stiffness_needed_N_m, reduced);
    return e;
  }
  /// Every pair that may overlap: the pairs with |r_ij| < R_i + R_j + skin at the list's last
  /// build, rebuilt once a particle has moved half the skin (the skin, a quarter of the largest
  /// radius, is re-chosen when that radius changes).
  [[nodiscard]] std::span<const neighbour::Pair> overlapping_candidates(const Particles& particles,
                                                                        const Domain& domain) {
    const double skin_m = 0.25 * particles.max_radius();
    if (!(skin_m > 0.0)) return {};
    if (!candidates_ || !std::equal_to<>{}(candidate_skin_m_, skin_m)) {
      candidates_.emplace(skin_m);
      candidate_skin_m_ = skin_m;
    }
    candidates_->update(particles, domain, 0.0);
    return candidates_->pairs();
  }

  /// The contact stability estimate 2 / (sqrt(k/m* + (c/m*)^2) + c/m*) [s] (resolved timing).
  [[nodiscard]] double contact_time_step_s(double stiffness_N_m, double reduced_kg) const noexcept {
    const double damping_rate = parameters_.contact_damping_N_s_m / reduced_kg;
    const double rate = std::sqrt(stiffness_N_m / reduced_kg + damping_rate * damping_rate) + damping_rate;
    return rate > 0.0 ? 2.0 / rate : std::numeric_limits<double>::infinity();
  }

  Parameters parameters_;
  [[no_unique_address]] Kernel kernel_{};
  OverlapEvent event_;
  double reported_fraction_ = 0.0;
  double largest_fraction_ = 0.0;
  std::optional<neighbour::VerletList<neighbour::CellList>> candidates_;  ///< a cache, not state
  double candidate_skin_m_ = 0.0;  ///< [m]
};

}  // namespace mrfluid::magnetic
