#pragma once
/// \file history_force.hpp
/// The Basset-Boussinesq history force (paper Eq. 6, third term; off by default in the paper and
/// here: a scene names `BassetHistory` to include it), for a sphere of radius a [m] in fluid of
/// density rho_f [kg/m^3] and viscosity mu [Pa s], slip w = v - u along the particle's path:
///   F_H(t) = -c_H int_0^t (dw/ds) (t - s)^(-1/2) ds,   c_H = 6 a^2 sqrt(pi rho_f mu) [kg/s^(1/2)]
/// (Basset 1888; Maxey & Riley 1983; = 6 pi mu a^2 / sqrt(pi nu) of Eq. 6). The slip is taken as
/// steady before the first evaluation (no impulsive-start term).
///
/// Discretisation, with bounded memory and cost per particle (after van Hinsberg, ten Thije
/// Boonkkamp & Clercx, J. Comput. Phys. 230, 1465, 2011: an exact window plus exponential tail):
/// - Nodes: w_k at t_k = (k - 1/2) dt, taken at each force evaluation t = k dt from the half-step
///   velocity (the velocity Verlet kick leaves v at t_k) and u at the midpoint of the drift;
///   w is linear between nodes, so dw/ds is the constant Delta w_k / dt on interval k.
/// - Window (the newest W intervals, ages m = 0..W-1), kernel integrated exactly:
///   int_{interval m} (t - s)^(-1/2) ds = 2 sqrt(dt) [sqrt(m + 3/2) - sqrt(m + 1/2)].
/// - Tail (ages m >= W, tau >= T = (W + 1/2) dt): the kernel is replaced by M exponentials
///   (history_kernel.hpp), each a relaxation mode updated exactly per step when an interval
///   leaves the window: memory W + M vectors per particle, whatever the run length.
/// - The newest half interval [t_k, t] is implicit: with dw/ds ~ (w_(k+1) - w_k) / dt it
///   contributes -m_H (dv/dt - du/dt|_path), m_H = c_H sqrt(2 dt), and m_H goes to the inertia
///   through the `added_mass` hook (treated explicitly, like added mass, it would go unstable
///   once m_H exceeds the particle's mass; a 1 um iron sphere at dt = 1e-7 s has m_H ~ m_p).
///   With the weights positive and decreasing the scheme is stable for any mass ratio and dt.
/// Error O(dt^(3/2)) (the kernel's singularity) plus the tail's kernel error (about 1e-4
/// relative for the defaults). docs/fluid.md gives the measured errors against the closed form.
///
/// Parameters: time_step_s, the simulation's dt [s] (required: m_H and the weights depend on it;
/// a run whose dt differs stops with an error flag), tail_horizon_windows, the largest age of
/// history, in windows T, that the tail represents to its stated accuracy (default 1e5; beyond
/// it the tail underestimates the kernel smoothly). Template: the flow, W (window intervals,
/// >= 1) and M (tail modes, >= 2), fixed at compile time so the per-particle state is a plain,
/// checkpointable struct (saved with the Simulation's particle states).

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/fluid/flow.hpp"
#include "mrfluid/fluid/fluid_properties.hpp"
#include "mrfluid/fluid/history_kernel.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace mrfluid::fluid {

/// N zero vectors (Eigen leaves a default-constructed Vec3 uninitialised).
template <std::size_t N>
[[nodiscard]] std::array<Vec3, N> zero_vector_array() noexcept {
  std::array<Vec3, N> a;
  for (auto& v : a) v.setZero();
  return a;
}

/// Per-particle memory of the history force: W - 1 window increments, M tail modes.
template <std::size_t Window, std::size_t Tail>
struct BassetHistoryState {
  static constexpr std::size_t ring_size = Window > 1 ? Window - 1 : 1;
  std::array<Vec3, ring_size> window_increment_m_s = zero_vector_array<ring_size>();  ///< Delta w
  std::array<Vec3, Tail> tail_mode_m_s15 = zero_vector_array<Tail>();  ///< tail modes [m s^-3/2]
  Vec3 committed_slip_m_s = Vec3::Zero();    ///< w at the newest committed node
  Vec3 provisional_slip_m_s = Vec3::Zero();  ///< w at the node of the latest evaluation
  std::uint64_t provisional_step = 0;        ///< step of that evaluation
  std::uint32_t ring_head = 0;               ///< oldest window increment
  std::uint32_t started = 0;                 ///< 1 once the first node is set
};

template <BackgroundFlow Flow = StillFluid, std::size_t WindowSteps = 16, std::size_t TailTerms = 24>
class BassetHistory {
  static_assert(WindowSteps >= 1, "mrfluid: BassetHistory needs a window of at least one step");

 public:
  struct Parameters {
    double time_step_s = 0.0;            ///< the simulation's dt [s], required
    double tail_horizon_windows = 1e5;   ///< largest age represented accurately, in windows T
  };
  using particle_state_type = BassetHistoryState<WindowSteps, TailTerms>;
  static constexpr std::size_t window_steps = WindowSteps;
  static constexpr std::size_t tail_terms = TailTerms;

  BassetHistory(const FluidProperties& fluid, const Parameters& p, Flow flow = Flow{})
      : fluid_(fluid), p_(p), flow_(std::move(flow)) {
    fluid_.validate();
    require_positive("BassetHistory::time_step_s", p.time_step_s);
    kernel_ = inverse_sqrt_kernel<TailTerms>(p.tail_horizon_windows);  // validates the horizon
    const double dt = p.time_step_s;
    for (std::size_t m = 0; m < WindowSteps; ++m) {
      const double age = static_cast<double>(m);
      window_weight_[m] = 2.0 * (std::sqrt(age + 1.5) - std::sqrt(age + 0.5)) / std::sqrt(dt);
    }
    const double window = window_time_s();
    for (std::size_t i = 0; i < TailTerms; ++i) {
      const double rate = kernel_.rate[i] / window;  // [1/s]
      const double decay_per_step = rate * dt;
      tail_decay_[i] = std::exp(-decay_per_step);
      // a_i int_{T}^{T + dt} exp(-rate tau) dtau / dt, a_i = alpha_i / sqrt(T)
      tail_inject_[i] = kernel_.weight[i] / std::sqrt(window) * std::exp(-kernel_.rate[i]) *
                        (-std::expm1(-decay_per_step) / decay_per_step);
    }
    sqrt_2dt_ = std::sqrt(2.0 * dt);
  }

  [[nodiscard]] const FluidProperties& fluid() const noexcept { return fluid_; }
  [[nodiscard]] const Parameters& parameters() const noexcept { return p_; }
  [[nodiscard]] const Flow& flow() const noexcept { return flow_; }
  /// T = (W + 1/2) dt [s]: ages beyond it are carried by the tail.
  [[nodiscard]] double window_time_s() const noexcept {
    return (static_cast<double>(WindowSteps) + 0.5) * p_.time_step_s;
  }
  /// The tail's kernel in units of T (tests measure its error against tau^(-1/2)).
  [[nodiscard]] const ExponentialKernel<TailTerms>& tail_kernel() const noexcept { return kernel_; }
  /// c_H = 6 a^2 sqrt(pi rho_f mu) [kg s^-1/2].
  [[nodiscard]] double history_coefficient(double radius_m) const noexcept {
    return 6.0 * radius_m * radius_m * std::sqrt(constants::pi * fluid_.density_kg_m3 * fluid_.viscosity_Pa_s);
  }

  /// m_H = c_H sqrt(2 dt) [kg], the implicit newest half interval.
  [[nodiscard]] double added_mass(const Particles& particles, Index i) const noexcept {
    return history_coefficient(particles.radius()[i]) * sqrt_2dt_;
  }

  [[nodiscard]] BodyResult body_force(const Particles& particles, Index i, particle_state_type& s,
                                      const StepContext& ctx) const {
    const Vec3& x = particles.position()[i];
    const Vec3& v = particles.velocity()[i];
    if (ctx.dt_s == 0.0 || s.started == 0) {  // first node: the slip is taken as steady before
      s = particle_state_type{};
      s.committed_slip_m_s = slip(v, x, ctx.time_s);
      s.provisional_slip_m_s = s.committed_slip_m_s;
      s.provisional_step = ctx.step;
      s.started = 1;
      return BodyResult{};
    }
    if (std::abs(ctx.dt_s - p_.time_step_s) > 1e-9 * p_.time_step_s) {
      ctx.flag("BassetHistory::time_step_s differs from the simulation's time step, dt [s]",
               particles.id()[i], -1, ctx.dt_s, Severity::error);
      return BodyResult{};
    }
    if (ctx.step == s.provisional_step + 1) {
      commit(s);
    } else if (ctx.step != s.provisional_step) {
      ctx.flag("BassetHistory evaluated out of step sequence (it needs one evaluation per step), step",
               particles.id()[i], -1, static_cast<double>(ctx.step), Severity::error);
      return BodyResult{};
    }
    const double half = 0.5 * ctx.dt_s;
    s.provisional_slip_m_s = slip(v, Vec3(x - half * v), ctx.time_s - half);
    s.provisional_step = ctx.step;

    Vec3 sum = window_weight_[0] * (s.provisional_slip_m_s - s.committed_slip_m_s);
    if constexpr (WindowSteps > 1) {
      constexpr std::uint32_t ring = WindowSteps - 1;
      for (std::uint32_t m = 1; m < WindowSteps; ++m) {
        sum += window_weight_[m] * s.window_increment_m_s[(s.ring_head + ring - m) % ring];
      }
    }
    for (std::size_t k = 0; k < TailTerms; ++k) sum += s.tail_mode_m_s15[k];
    const double c_h = history_coefficient(particles.radius()[i]);
    BodyResult r;
    r.force_N = -c_h * sum;
    if constexpr (!is_still_v<Flow>) {
      // the fluid's share of the implicit term: +m_H du/dt along the path
      r.force_N += c_h * sqrt_2dt_ * rate_along_path(flow_, x, v, ctx.time_s);
    }
    r.dissipated_energy_J = -r.force_N.dot(v) * ctx.dt_s;
    return r;
  }

 private:
  [[nodiscard]] Vec3 slip(const Vec3& v, const Vec3& x, double t) const {
    if constexpr (is_still_v<Flow>) {
      return v;
    } else {
      return v - flow_.velocity(x, t);
    }
  }

  /// Moves the provisional interval into the window; the oldest window interval into the tail.
  void commit(particle_state_type& s) const noexcept {
    const Vec3 increment = s.provisional_slip_m_s - s.committed_slip_m_s;
    s.committed_slip_m_s = s.provisional_slip_m_s;
    Vec3 leaving = increment;
    if constexpr (WindowSteps > 1) {
      constexpr std::uint32_t ring = WindowSteps - 1;
      leaving = s.window_increment_m_s[s.ring_head];
      s.window_increment_m_s[s.ring_head] = increment;
      s.ring_head = (s.ring_head + 1) % ring;
    }
    for (std::size_t k = 0; k < TailTerms; ++k) {
      s.tail_mode_m_s15[k] = tail_decay_[k] * s.tail_mode_m_s15[k] + tail_inject_[k] * leaving;
    }
  }

  FluidProperties fluid_;
  Parameters p_;
  Flow flow_;
  ExponentialKernel<TailTerms> kernel_;
  std::array<double, WindowSteps> window_weight_{};  ///< [s^-1/2]
  std::array<double, TailTerms> tail_decay_{};
  std::array<double, TailTerms> tail_inject_{};      ///< [s^-1/2]
  double sqrt_2dt_ = 0.0;                            ///< [s^1/2]
};

}  // namespace mrfluid::fluid

namespace mrfluid {
template <std::size_t Window, std::size_t Tail>
struct bitwise_serializable<fluid::BassetHistoryState<Window, Tail>> : std::true_type {};
}  // namespace mrfluid
