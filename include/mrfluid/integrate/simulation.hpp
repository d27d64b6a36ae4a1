#pragma once
/// \file simulation.hpp
/// The Simulation ties a particle state and a domain to a stepper, a neighbour search and a
/// compile-time force set. It owns the one pair loop and the one particle loop of the library;
/// policies own only arithmetic.
///
///   using Physics = Forces<contact::LinearSpringDashpot, contact::PlaneWalls>;
///   Simulation<VelocityVerlet, neighbour::VerletList, Physics> sim{particles, box, physics, options};
///   sim.run(10000, every(100, observer));

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/diagnostics.hpp"
#include "mrfluid/core/energy.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/integrate/coefficient_inputs.hpp"
#include "mrfluid/integrate/divergence.hpp"
#include "mrfluid/integrate/force_passes.hpp"
#include "mrfluid/integrate/forces.hpp"
#include "mrfluid/integrate/observer.hpp"
#include "mrfluid/integrate/pair_store.hpp"
#include "mrfluid/integrate/relaxation.hpp"
#include "mrfluid/integrate/slow_field_hold.hpp"
#include "mrfluid/integrate/particle_store.hpp"
#include "mrfluid/integrate/velocity_verlet.hpp"
#include "mrfluid/neighbour/search.hpp"
#include "mrfluid/neighbour/spatial_order.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace mrfluid {

/// A fast field policy that reads the slow field policy Q's state (Simulation::follow_slow_policies;
/// NearFieldUpdate takes the MutualDipoles' Sum).
template <class P, class Q>
concept FollowsSlow = requires(P& p, Q& q) { p.follow_slow(q); };

namespace detail {
/// p.follow_slow(q) as a call that depends on both types: written in place inside the
/// Simulation's generic lambda, where p's type is already fixed, clang 14 looks the member up
/// (and fails for every other policy) even in a discarded `if constexpr` branch.
template <class P, class Q>
  requires FollowsSlow<P, Q>
void follow_slow(P& p, Q& q) {
  p.follow_slow(q);
}
}  // namespace detail

/// Marks a field policy as slow for multiple time stepping (SimulationOptions::slow_interval_steps):
/// `Forces<..., Slow<magnetic::MutualDipoles<...>>>`. Everything else is P's own.
template <class P>
struct Slow : P {
  using P::P;
  explicit Slow(P policy) : P(std::move(policy)) {}
  static constexpr TimeScale time_scale = TimeScale::slow;
};

/// What to do when the time step exceeds the stability estimate.
enum class TimeStepCheck : std::uint8_t { error, warn, ignore };

struct SimulationOptions {
  double time_step_s = 0.0;  ///< dt [s], required
  /// dt may be at most this fraction of the smallest policy stability limit (each policy reports
  /// the dt at which its explicit part goes unstable, e.g. 2/omega for a spring).
  double time_step_safety = 0.25;
  TimeStepCheck on_unstable_time_step = TimeStepCheck::error;
  /// Extra surface-gap range [m] the neighbour list must cover beyond what the pair policies
  /// need, e.g. for cluster analysis of near-contacts by observers.
  double extra_neighbour_gap_m = 0.0;
  /// Multiple time stepping: field policies declaring `time_scale = TimeScale::slow` (or wrapped
  /// in Slow<P>) are evaluated every this many steps and their forces held in between (>= 1).
  std::uint64_t slow_interval_steps = 1;
  /// Between slow evaluations, extrapolate their forces and torques along the line through the
  /// last two evaluations instead of holding them (integrate/slow_field_hold.hpp). Fast policies
  /// that correct part of the slow forces read the fraction from StepContext::slow_extrapolation.
  bool extrapolate_slow_forces = false;
  /// Tally the linear drag's work in the energy ledger at every kick (EnergyLedger::drag_work_J).
  /// The tally is more than half of a kick's arithmetic, ~15% of a contact-only step
  /// (docs/performance.md); a run that does not read the ledger's drag work may turn it off. The
  /// trajectory is the same either way; off, energy() reports drag_work_J as NaN (unknown) in a
  /// force set with drag, so that total_J() cannot pass for closed.
  bool tally_drag_work = true;
  /// Sort the particles for locality every this many steps (0: never): before the evaluation
  /// of every step that is a multiple of it, the storage order becomes neighbour::cell_order on
  /// cells of the neighbour range (Simulation::reorder). Ids travel with the particles; outputs
  /// by slot change order. Pays at large N once the particles have mixed (docs/performance.md,
  /// target 3; LAMMPS's `atom_modify sort` does the same). With slow field policies, a multiple
  /// of slow_interval_steps, so that the slow policies refresh right after each sort.
  std::uint64_t sort_interval_steps = 0;
  /// The order of the pair loop, which is the order in which each particle's pair forces add
  /// up (integrate/pair_store.hpp): by ids (a reorder leaves the trajectory bit for bit), or by
  /// storage slots (the loop follows memory whatever the ids: with random ids and a sort, 1.7x
  /// faster at 1e6 particles; a reorder changes the sums in their rounding).
  PairOrder pair_order = PairOrder::ids;
  WarningSink warnings{};  ///< receives warnings (dt, flags raised as warnings); empty: dropped
};

template <class Stepper, class Search, class ForceSet>
class Simulation;

template <class Stepper, class Search, class... Policies>
  requires neighbour::NeighbourSearch<Search>
class Simulation<Stepper, Search, Forces<Policies...>> {
  static_assert(((time_scale_of<Policies>() == TimeScale::fast || FieldForce<Policies>) && ...),
                "mrfluid::Simulation: only field policies may be slow (time_scale = "
                "TimeScale::slow); pair and body policies are evaluated every step");

 public:
  using ForceSet = Forces<Policies...>;

  Simulation(Particles particles, Domain domain, ForceSet forces, SimulationOptions options,
             Search search = Search{})
      : particles_(std::move(particles)),
        domain_(std::move(domain)),
        forces_(std::move(forces)),
        options_(std::move(options)),
        search_(std::move(search)) {
    particles_.validate(domain_);
    require_in_range("SimulationOptions::time_step_safety", options_.time_step_safety, 1e-6, 1.0);
    require_non_negative("SimulationOptions::extra_neighbour_gap_m", options_.extra_neighbour_gap_m);
    if (options_.slow_interval_steps < 1) {
      throw InvalidArgument("SimulationOptions::slow_interval_steps", "0", "an integer >= 1");
    }
    if (any_slow_field && options_.sort_interval_steps % options_.slow_interval_steps != 0) {
      throw InvalidArgument("SimulationOptions::sort_interval_steps", std::to_string(options_.sort_interval_steps),
                            "0 or a multiple of slow_interval_steps (" +
                                std::to_string(options_.slow_interval_steps) +
                                "), so that the slow field policies refresh right after a sort");
    }
    for (Index i = 0; i < particles_.size(); ++i) domain_.wrap(particles_.position()[i], particles_.image()[i]);
    particle_states_.resize(particles_.size());
    pair_store_.set_order(options_.pair_order);
    set_time_step(options_.time_step_s);
    evaluate(/*initial=*/true);
  }

  // ---- state -------------------------------------------------------------------------------
  [[nodiscard]] const Particles& particles() const noexcept { return particles_; }
  [[nodiscard]] const Domain& domain() const noexcept { return domain_; }
  [[nodiscard]] ForceSet& forces() noexcept { return forces_; }
  [[nodiscard]] const ForceSet& forces() const noexcept { return forces_; }
  [[nodiscard]] const Search& search() const noexcept { return search_; }
  [[nodiscard]] double time_s() const noexcept { return time_s_; }
  [[nodiscard]] std::uint64_t step_count() const noexcept { return step_; }
  [[nodiscard]] double time_step_s() const noexcept { return dt_s_; }
  [[nodiscard]] std::span<const PairRecord> pairs() const noexcept { return pair_store_.records(); }
  /// Per-pair states of policy I, parallel to pairs().
  template <std::size_t I>
  [[nodiscard]] const auto& pair_states() const noexcept { return pair_store_.template states<I>(); }
  /// Per-particle states of policy I, by particle index.
  template <std::size_t I>
  [[nodiscard]] const auto& particle_states() const noexcept { return particle_states_.template states<I>(); }
  /// The linear drag the integrator applied to particle i at the last evaluation.
  [[nodiscard]] LinearDrag linear_drag(Index i) const {
    return drag_.empty() ? LinearDrag{} : drag_[i];
  }

  /// The forces of the slow field policies (Slow<P>) by particle index at their last refresh
  /// [N]; empty when the set has none. With extrapolate_slow_forces, the last evaluation applied
  /// these plus slow_extrapolation() times their change since the refresh before.
  [[nodiscard]] std::span<const Vec3> slow_field_force_N() const noexcept { return slow_.force_N(); }
  /// The slow field policies' force on particle i as the last evaluation applied it [N].
  [[nodiscard]] Vec3 applied_slow_force_N(Index i) const noexcept {
    return slow_.applied_force_N(i, slow_extrapolation_);
  }
  /// The extrapolation fraction f of the last evaluation (0: the slow forces were held).
  [[nodiscard]] double slow_extrapolation() const noexcept { return slow_extrapolation_; }

  /// The energy ledger now (kinetic energy measured on call).
  [[nodiscard]] const EnergyLedger& energy() const noexcept {
    measure_kinetic_energy(particles_, ledger_);
    if (ForceSet::any_linear_drag && !options_.tally_drag_work) {
      ledger_.drag_work_J = std::numeric_limits<double>::quiet_NaN();
    }
    if constexpr (ForceSet::any_added_mass) {
      // the kick integrates (m + m_added) dv/dt, so that is the kinetic energy its work goes to
      double added = 0.0;
      const auto v = particles_.velocity();
      for (Index i = 0; i < added_mass_.size() && i < v.size(); ++i) {
        added += 0.5 * added_mass_[i] * v[i].squaredNorm();
      }
      ledger_.kinetic_added_mass_J = added;
    }
    return ledger_;
  }

  /// The smallest stability limit over the policies [s] (infinity if none declares one), and the
  /// dt the safety factor then allows.
  [[nodiscard]] double critical_time_step_s() const {
    double limit = std::numeric_limits<double>::infinity();
    forces_.for_each([&](const auto& p, auto) {
      if constexpr (LimitsTimeStep<std::decay_t<decltype(p)>>) {
        limit = std::min(limit, static_cast<double>(p.max_time_step(particles_)));
      }
    });
    return limit;
  }
  [[nodiscard]] double allowed_time_step_s() const {
    return options_.time_step_safety * critical_time_step_s();
  }

  /// Sets dt [s], checked against the policies' stability limits as the options say.
  void set_time_step(double dt_s) {
    require_positive("SimulationOptions::time_step_s", dt_s);
    const double allowed = allowed_time_step_s();
    if (dt_s > allowed && options_.on_unstable_time_step != TimeStepCheck::ignore) {
      const std::string message =
          "time_step_s = " + detail::format_value(dt_s) + " s exceeds the stability estimate: dt <= " +
          detail::format_value(allowed) + " s (time_step_safety " +
          detail::format_value(options_.time_step_safety) + " x critical " +
          detail::format_value(critical_time_step_s()) + " s)";
      if (options_.on_unstable_time_step == TimeStepCheck::error) {
        throw InvalidArgument("SimulationOptions::time_step_s", detail::format_value(dt_s),
                              "<= " + detail::format_value(allowed) +
                                  " s, the stability estimate (time_step_safety x the smallest "
                                  "policy limit); set on_unstable_time_step to warn to override");
      }
      if (options_.warnings) options_.warnings(Warning{step_, time_s_, message});
    }
    dt_s_ = dt_s;
    time_offset_s_ = time_s_;
    step_at_offset_ = step_;
  }

  // ---- running -----------------------------------------------------------------------------
  void step() {
    if (options_.sort_interval_steps > 0 && (step_ + 1) % options_.sort_interval_steps == 0 && !particles_.empty()) {
      reorder(neighbour::cell_order(particles_, domain_, 2.0 * particles_.max_radius() + pair_gap() +
                                                             options_.extra_neighbour_gap_m));
    }
    Stepper{}.step(*this, dt_s_);
    ++step_;
    // t = t_offset + n dt, not a running sum, so that long runs accumulate no round-off.
    time_s_ = time_offset_s_ + static_cast<double>(step_ - step_at_offset_) * dt_s_;
    if constexpr ((HasEndStep<Policies> || ...)) {
      // After the last kick: velocities, positions and forces all belong to the new time.
      const StepContext ctx{time_s_, dt_s_, step_, &domain_, &flags_};
      flags_.clear();
      forces_.for_each([&](auto& p, auto) {
        if constexpr (HasEndStep<std::decay_t<decltype(p)>>) p.end_step(std::as_const(particles_), ctx);
      });
      report_flags(ctx);
    }
  }

  /// Advances `steps` steps, notifying observers (see observer.hpp).
  template <class... Observers>
  void run(std::uint64_t steps, Observers&&... observers) {
    if (step_ == 0) notify_all(observers...);
    for (std::uint64_t k = 0; k < steps; ++k) {
      step();
      notify_all(observers...);
    }
  }

  /// Puts the particles in a new storage order between steps: new slot k holds the particle
  /// now in slot order[k] (Particles::reorder, which checks that `order` is a permutation;
  /// neighbour/spatial_order.hpp computes orders for locality). What the Simulation keeps per
  /// slot moves along (per-particle policy states, the drag and added mass of the last
  /// evaluation, the held slow forces); pairs keep their states by ids; policies with per-slot
  /// caches move them (ReordersWithParticles) or find the change by ids; the neighbour search
  /// rebuilds at the next step. The trajectory by id is unchanged: the pair loop runs in id
  /// order and the body, drag and kick loops per particle, so their forces repeat bit for bit;
  /// field policies that sum over particles in slot order repeat to rounding
  /// (tests/integrate/test_reorder.cpp).
  void reorder(std::span<const Index> order) {
    particles_.reorder(order);
    particle_states_.reorder(order);
    detail::permute_slots(drag_, order);
    detail::permute_slots(added_mass_, order);
    slow_.reorder(order);
    pair_store_.reindex(particles_);
    forces_.for_each([&](auto& p, auto) {
      if constexpr (ReordersWithParticles<std::decay_t<decltype(p)>>) p.reorder(order);
    });
    neighbour::search_traits<Search>::invalidate(search_);
    coefficients_current_ = false;  // recomputed in the new order at the next evaluation
    kick_.invalidate();             // its cached gains are re-read and compared slot by slot
  }

  [[nodiscard]] Snapshot snapshot() const {
    return Snapshot{particles_, domain_, pair_store_.records(), step_, time_s_, energy()};
  }

  // ---- primitives for steppers (velocity_verlet.hpp) ---------------------------------------

  /// Advances velocities and spins over h [s] with the stored forces, the added mass in the
  /// inertia and the linear drag integrated exactly: for m dv/dt = F + gamma (u - v) with F, u
  /// constant over h, v(h) = v + phi(a) (h / m) (F + gamma (u - v)), phi(a) = (1 - e^-a) / a,
  /// a = gamma h / m. Without drag phi = 1, the plain Verlet kick.
  void kick(double h) {
    ledger_.drag_work_J += kick_.kick<ForceSet::any_linear_drag>(
        particles_, drag_, added_mass_, h, detail::ForcePasses<Policies...>::min_parallel_items,
        options_.tally_drag_work);
  }

  /// Moves positions by h [s] at the current velocities and wraps them into the box. A particle
  /// whose centre leaves a bounded axis has tunnelled through a wall: a SimulationError.
  void drift(double h) {
    auto x = particles_.position();
    const auto v = std::as_const(particles_).velocity();
    auto image = particles_.image();
    // The divergence check screens in the same pass (one flag, no branch per particle) and
    // searches for the culprit only when the screen fails (divergence.hpp).
    bool sound = true;
    for (Index i = 0; i < particles_.size(); ++i) {
      x[i] += h * v[i];
      domain_.wrap(x[i], image[i]);
      const bool inside = is_finite(x[i]) && domain_.inside_bounded_extent(x[i]);
      sound = sound && inside;
    }
    time_s_ += h;
    if (!sound) detail::check_positions(particles_, domain_, step_ + 1, time_s_);
  }

  /// Evaluates every policy at the current positions (velocities as they are now).
  void compute_forces() { evaluate(/*initial=*/false); }

  // ---- checkpoints -------------------------------------------------------------------------
  void save(OutArchive& out) const {
    particles_.save(out);
    out.write(step_);
    out.write(time_s_);
    out.write(time_offset_s_);
    out.write(step_at_offset_);
    out.write(dt_s_);
    out.write(ledger_);
    pair_store_.save(out);
    particle_states_.save(out);
    out.write(drag_);
    out.write(added_mass_);
    slow_.save(out);
    out.write(slow_extrapolation_);
    forces_.for_each([&](const auto& p, auto) {
      if constexpr (Serializable<std::decay_t<decltype(p)>>) p.save(out);
    });
    if constexpr (Serializable<Search>) search_.save(out);
  }
  void load(InArchive& in) {
    kick_.invalidate();
    coefficients_current_ = false;
    particles_.load(in);
    in.read(step_);
    in.read(time_s_);
    in.read(time_offset_s_);
    in.read(step_at_offset_);
    in.read(dt_s_);
    in.read(ledger_);
    pair_store_.load(in);
    particle_states_.load(in);
    in.read(drag_);
    in.read(added_mass_);
    slow_.load(in);
    in.read(slow_extrapolation_);
    forces_.for_each([&](auto& p, auto) {
      if constexpr (Serializable<std::decay_t<decltype(p)>>) p.load(in);
    });
    if constexpr (Serializable<Search>) {
      search_.load(in);
    } else {
      neighbour::search_traits<Search>::invalidate(search_);
    }
  }

 private:
  template <class... Observers>
  void notify_all(Observers&... observers) {
    if constexpr (sizeof...(Observers) > 0) {
      const Snapshot s = snapshot();
      (detail::notify(observers, s), ...);
    }
  }

  double pair_gap() const {
    double gap = 0.0;
    forces_.for_each([&](const auto& p, auto) {
      if constexpr (PairForce<std::decay_t<decltype(p)>>) {
        gap = std::max(gap, static_cast<double>(p.interaction_gap(particles_)));
      }
    });
    return gap;
  }

  /// A fast field policy that follows slow ones (a member `follow_slow(q)`; NearFieldUpdate
  /// takes the MutualDipoles' G from it) is handed, before each of its evaluations, every slow
  /// field policy that comes before it in the force set (evaluated first at a refresh).
  template <std::size_t Position, class P>
  void follow_slow_policies(P& p) {
    forces_.for_each([&](auto& q, auto index) {
      using Q = std::decay_t<decltype(q)>;
      if constexpr (decltype(index)::value < Position && FieldForce<Q> && time_scale_of<Q>() == TimeScale::slow &&
                    FollowsSlow<P, Q>) {
        detail::follow_slow(p, q);
      }
    });
  }

  void evaluate(bool initial) {
    // The initial evaluation has dt = 0: it sets forces and stored energies but advances no
    // history and dissipates nothing.
    const std::uint64_t evaluation_step = initial ? step_ : step_ + 1;
    // Slow field policies (time_scale == slow) are evaluated every slow_interval_steps-th step.
    const bool refresh_slow = initial || evaluation_step % options_.slow_interval_steps == 0;
    slow_extrapolation_ = options_.extrapolate_slow_forces && !refresh_slow
                              ? slow_.extrapolation(evaluation_step, particles_.size())
                              : 0.0;
    const StepContext ctx{time_s_, initial ? 0.0 : dt_s_, evaluation_step, &domain_, &flags_,
                          refresh_slow, slow_extrapolation_};
    flags_.clear();
    auto f = particles_.force();
    auto t = particles_.torque();
    std::fill(f.begin(), f.end(), Vec3::Zero());
    std::fill(t.begin(), t.end(), Vec3::Zero());
    double stored = 0.0;
    double dissipated = 0.0;
    double boundary = 0.0;

    if constexpr (ForceSet::any_field) {
      // Fast field policies every evaluation; slow ones on refresh steps into their own
      // arrays, whose forces are held (or extrapolated) in between.
      if constexpr (any_slow_field) {
        if (refresh_slow) {
          slow_.begin_refresh(particles_.size(), evaluation_step, options_.extrapolate_slow_forces && !initial);
        }
      }
      forces_.for_each([&](auto& p, auto index) {
        using P = std::decay_t<decltype(p)>;
        if constexpr (FieldForce<P>) {
          if constexpr (time_scale_of<P>() == TimeScale::slow) {
            if (refresh_slow) {
              FieldOutput out{slow_.force_N(), slow_.torque_Nm(), particles_.magnetic_moment(), 0.0};
              p.compute_field(std::as_const(particles_), domain_, ctx, out);
              slow_.stored_J() += out.stored_energy_J;
            }
          } else {
            follow_slow_policies<decltype(index)::value>(p);
            FieldOutput out{f, t, particles_.magnetic_moment(), 0.0};
            p.compute_field(std::as_const(particles_), domain_, ctx, out);
            stored += out.stored_energy_J;
          }
        }
      });
      if constexpr (any_slow_field) {
        slow_.add_to(f, t, slow_extrapolation_);
        stored += std::as_const(slow_).stored_J();
      }
    }
    if constexpr (ForceSet::any_pair) {
      const detail::PassEnergies e = pair_pass(ctx);
      stored += e.stored_J;
      dissipated += e.dissipated_J;
    }
    if constexpr (ForceSet::any_body) {
      const detail::PassEnergies e = passes_.body_pass(forces_, particles_, particle_states_, ctx);
      stored += e.stored_J;
      dissipated += e.dissipated_J;
      boundary += e.boundary_work_J;
    }
    // The drag and added mass, where they can have changed: those that depend on the radius
    // only (core/concepts.hpp, depends_on_radius_only_v) are computed again only when a
    // policy's coefficient_inputs() changed, and the kick keeps its coefficients from one
    // evaluation to the next. Masses and radii cannot change inside a Simulation; a reorder
    // or a restart clears coefficients_current_.
    const bool unchanged = coefficients_current_ && coefficient_inputs_.unchanged(std::as_const(forces_));
    bool coefficients_changed = !unchanged;
    if constexpr (ForceSet::any_linear_drag) {
      if (!(ForceSet::linear_drag_depends_on_radius_only && unchanged)) {
        passes_.drag_pass(forces_, particles_, ctx, drag_);
        coefficients_changed = true;
      }
    }
    if constexpr (ForceSet::any_added_mass) {
      if (!(ForceSet::added_mass_depends_on_radius_only && unchanged)) {
        passes_.added_mass_pass(forces_, particles_, added_mass_);
        coefficients_changed = true;
      }
    }
    if (!unchanged) coefficient_inputs_.remember(std::as_const(forces_));
    coefficients_current_ = true;
    if (coefficients_changed) kick_.invalidate();
    ledger_.stored_J = stored;
    ledger_.dissipated_J += dissipated;
    ledger_.boundary_work_J += boundary;
    report_flags(ctx);
    detail::check_finite_state(particles_, ctx);
  }

  /// The neighbour search's update (the pair store merges states on a rebuild), then the pair
  /// loop (force_passes.hpp).
  detail::PassEnergies pair_pass(const StepContext& ctx) {
    const double gap = pair_gap() + options_.extra_neighbour_gap_m;
    if (neighbour::update_search(search_, particles_, domain_, gap, ctx.time_s)) {
      pair_store_.rebuild(neighbour::search_traits<Search>::pairs(search_), particles_);
    }
    // Each pair policy's own reach, fetched once per pass.
    std::array<double, sizeof...(Policies)> policy_gap{};
    forces_.for_each([&](const auto& p, auto index) {
      if constexpr (PairForce<std::decay_t<decltype(p)>>) policy_gap[decltype(index)::value] = p.interaction_gap(particles_);
    });
    return passes_.pair_pass(forces_, particles_, domain_, pair_store_, ctx, policy_gap, pair_gap());
  }

  void report_flags(const StepContext& ctx) {
    for (std::size_t k = 0; k < flags_.size(); ++k) {
      if (flags_[k].severity == Severity::error) {
        throw SimulationError(ctx.step, describe(flags_[k], ctx.step, ctx.time_s));
      }
    }
    if (options_.warnings) {
      for (std::size_t k = 0; k < flags_.size(); ++k) {
        options_.warnings(Warning{ctx.step, ctx.time_s, describe(flags_[k], ctx.step, ctx.time_s)});
      }
    }
  }

  static constexpr bool any_slow_field =
      ((FieldForce<Policies> && time_scale_of<Policies>() == TimeScale::slow) || ...);

  Particles particles_;
  Domain domain_;
  ForceSet forces_;
  SimulationOptions options_;
  Search search_;
  PairStore<Policies...> pair_store_;
  ParticleStore<Policies...> particle_states_;
  detail::ForcePasses<Policies...> passes_;  ///< the pair and particle loops and their scratch
  detail::SlowFieldHold slow_;  ///< the slow field policies' forces between their refreshes
  double slow_extrapolation_ = 0.0;  ///< f of the last evaluation (slow_field_hold.hpp)
  std::vector<LinearDrag> drag_;
  std::vector<double> added_mass_;
  detail::DragKick kick_;  ///< the kick and its cached gains (derived, not checkpointed)
  /// drag_ and added_mass_ are right for the particles in their present order (derived, not
  /// checkpointed); coefficient_inputs_ what the radius-only policies had when they were computed.
  bool coefficients_current_ = false;
  detail::CoefficientInputs<Policies...> coefficient_inputs_;
  FlagBuffer flags_;
  mutable EnergyLedger ledger_;
  std::uint64_t step_ = 0;
  double time_s_ = 0.0;
  double time_offset_s_ = 0.0;   ///< time at the last change of dt [s]
  std::uint64_t step_at_offset_ = 0;
  double dt_s_ = 0.0;
};

}  // namespace mrfluid
