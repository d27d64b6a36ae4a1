#pragma once
/// \file relaxation.hpp
/// The exact drag kick of the Simulation (integrate/simulation.hpp): over a time h a velocity
/// obeying m dv/dt = F + gamma (u - v) with constant F, gamma and u changes by
///   v(h) - v(0) = phi(a) (h / m) (F + gamma (u - v(0))),   phi(a) = (1 - e^{-a}) / a,   a = gamma h / m,
/// which is the explicit kick for a -> 0 and the terminal velocity for a -> infinity; the same
/// for the spin with the rotational drag and the moment of inertia.

#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"

#include <cmath>
#include <cstddef>
#include <functional>
#include <span>
#include <utility>
#include <vector>

namespace mrfluid::detail {

/// The Taylor series of phi(a) = (1 - e^{-a}) / a, sum_n c_n x^n with x = -a, c_n = 1 / (n + 1)!,
/// through n = 12, for 0 <= a < 1/4 (dimensionless). That covers the paper scene's drag (a ~ 0.01
/// translational, 0.04 rotational per half step); the truncation error a^13 / 14! is below
/// 2e-19, under the rounding of the expm1 form, and it costs a dozen multiply-adds instead of a
/// library call. They are grouped in Estrin's scheme (pairs, then pairs of pairs in x^2, x^4,
/// x^8) so that the dependency chain is four deep instead of twelve. No branch: loops over
/// particles vectorize.
[[nodiscard]] inline double relaxation_series(double a) noexcept {
  const double x = -a;
  const double x2 = x * x;
  const double x4 = x2 * x2;
  const double x8 = x4 * x4;
  const double p01 = 1.0 + x * 0.5;
  const double p23 = 1.0 / 6.0 + x * (1.0 / 24.0);
  const double p45 = 1.0 / 120.0 + x * (1.0 / 720.0);
  const double p67 = 1.0 / 5040.0 + x * (1.0 / 40320.0);
  const double p89 = 1.0 / 362880.0 + x * (1.0 / 3628800.0);
  const double p1011 = 1.0 / 39916800.0 + x * (1.0 / 479001600.0);
  const double p12 = 1.0 / 6227020800.0;
  const double q0 = p01 + x2 * p23;
  const double q1 = p45 + x2 * p67;
  const double q2 = p89 + x2 * p1011;
  return (q0 + x4 * q1) + x8 * (q2 + x4 * p12);
}

/// Where relaxation_series stops being exact to rounding.
inline constexpr double relaxation_series_limit = 0.25;

/// phi(a) = (1 - e^{-a}) / a for a >= 0 (dimensionless): the series below 1/4, else
/// -expm1(-a) / a (no cancellation at any a).
[[nodiscard]] inline double relaxation_factor(double a) noexcept {
  return a < relaxation_series_limit ? relaxation_series(a) : -std::expm1(-a) / a;
}

/// The kick of all particles over a half step h, written per degree of freedom (translation,
/// rotation) as
///   v' = decay v + gain F + drive,   decay = 1 - phi(a) a,  gain = phi(a) h / m_eff,
///   drive = gain gamma u,
/// which is v + gain (F + gamma (u - v)) regrouped. The coefficients depend only on the drag and
/// added mass of the last evaluation and on h, so they are cached: the two half kicks around an
/// evaluation share one computation (the divisions and phi). `invalidate()` after every
/// evaluation that recomputed the drag or the added mass, and after a reorder or restart; a
/// drag that depends on the radius only (a Stokes drag in a still fluid) then keeps its
/// coefficients for the whole run. The cache is derived state, not checkpointed.
///
/// The drag's work over a kick is the kinetic energy change less the work of F at the mean
/// velocity, m_eff (v' - v) . (v + v') / 2 - h F . (v + v') / 2: exactly what the kick took out
/// of the kinetic energy beyond F's share (it agrees with gamma (u - v_mid) . v_mid h to first
/// order in a).
///
/// The arrays are one per coefficient (structure of arrays) and the loops run over raw
/// pointers, so that the compiler keeps everything in registers and vectorizes the updates and
/// the gains. The re-read of the drag, from its 64-byte records, stays scalar
/// (benchmarks/vectorization_report.py; docs/performance.md, "Vectorization").
class DragKick {
 public:
  void invalidate() noexcept { valid_ = false; }

  /// Advances velocities and spins over h [s] with the particles' forces and torques, the added
  /// mass (empty: none) in the inertia and, when WithDrag, the linear drag integrated exactly.
  /// Returns the drag's work [J] when `tally_work`, else 0 (the tally is more than half of the
  /// kick's arithmetic). Per particle, so split over the threads in static blocks (from
  /// `min_parallel_items` particles up); the work is summed per block, the blocks in order.
  template <bool WithDrag>
  double kick(Particles& particles, std::span<const LinearDrag> drag, std::span<const double> added_mass,
              double h, std::size_t min_parallel_items, bool tally_work = true) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as flat arrays of doubles");
    const Index n = particles.size();
    // The inputs are re-read after every evaluation; the gains recomputed only where they
    // changed (in blocks: a constant Stokes drag never recomputes them).
    const bool reread = !valid_;
    const bool recompute = translation_.gain.size() != n || std::not_equal_to<>{}(h, h_s_);  // exact
    if (recompute) {
      translation_.resize(n);
      rotation_.resize(n);
    }
    auto velocity = particles.velocity();
    auto angular_velocity = particles.angular_velocity();
    const auto force = std::as_const(particles).force();
    const auto torque = std::as_const(particles).torque();
    double* v = flat_data(velocity);
    double* w = flat_data(angular_velocity);
    const double* f = flat_data(force);
    const double* t = flat_data(torque);
    const int threads = parallel::threads_for(n, min_parallel_items);
    const double work = parallel::for_blocks(n, threads, partial_, [&](Index begin, Index end, int) {
      if (reread || recompute) refresh_range<WithDrag>(particles, drag, added_mass, h, begin, end, recompute);
      if constexpr (WithDrag) {
        if (!tally_work) {
          advance_untallied(translation_, v, f, begin, end);
          advance_untallied(rotation_, w, t, begin, end);
          return 0.0;
        }
        return advance(translation_, v, f, h, begin, end) + advance(rotation_, w, t, h, begin, end);
      } else {
        advance_free(translation_, v, f, begin, end);
        advance_free(rotation_, w, t, begin, end);
        return 0.0;
      }
    });
    h_s_ = h;
    valid_ = true;
    return work;
  }

 private:
  /// One degree of freedom's coefficients, per particle.
  struct Coefficients {
    std::vector<double> decay;     ///< 1 - phi(a) a (dimensionless)
    std::vector<double> gain;      ///< phi(a) h / m_eff [s/kg] (rotation: [s/(kg m^2)])
    std::vector<double> inertia;   ///< m_eff [kg] (rotation: I [kg m^2]), an input
    std::vector<double> drag;      ///< gamma [kg/s] (rotation: [kg m^2/s]), an input
    std::vector<double> drive;     ///< gain gamma u, three per particle [m/s] (rotation: [rad/s])
    void resize(Index n) {
      decay.resize(n);
      gain.resize(n);
      inertia.resize(n);
      drag.resize(n);
      drive.resize(3 * n);
    }
  };

  /// v' = decay v + gain F + drive over particles [begin, end); returns the drag's work [J].
  static double advance(const Coefficients& c, double* MRFLUID_RESTRICT v, const double* MRFLUID_RESTRICT f,
                        double h, Index begin, Index end) noexcept {
    const double* MRFLUID_RESTRICT decay = c.decay.data();
    const double* MRFLUID_RESTRICT gain = c.gain.data();
    const double* MRFLUID_RESTRICT inertia = c.inertia.data();
    const double* MRFLUID_RESTRICT drive = c.drive.data();
    // One particle: the three components written out, so that the loop over particles is the
    // one the compiler vectorizes. Returns twice its drag work.
    auto particle = [&](Index i) {
      const double x0 = v[3 * i], x1 = v[3 * i + 1], x2 = v[3 * i + 2];
      const double f0 = f[3 * i], f1 = f[3 * i + 1], f2 = f[3 * i + 2];
      const double y0 = decay[i] * x0 + gain[i] * f0 + drive[3 * i];
      const double y1 = decay[i] * x1 + gain[i] * f1 + drive[3 * i + 1];
      const double y2 = decay[i] * x2 + gain[i] * f2 + drive[3 * i + 2];
      v[3 * i] = y0;
      v[3 * i + 1] = y1;
      v[3 * i + 2] = y2;
      return ((inertia[i] * (y0 - x0) - h * f0) * (x0 + y0) + (inertia[i] * (y1 - x1) - h * f1) * (x1 + y1)) +
             (inertia[i] * (y2 - x2) - h * f2) * (x2 + y2);
    };
    // Four partial sums, so that no addition waits on the one before (a fixed order: the same
    // result for the same block every time).
    double partial[4] = {0.0, 0.0, 0.0, 0.0};
    Index i = begin;
    for (; i + 4 <= end; i += 4) {
      for (Index j = 0; j < 4; ++j) partial[j] += particle(i + j);
    }
    for (; i < end; ++i) partial[0] += particle(i);
    return 0.5 * ((partial[0] + partial[1]) + (partial[2] + partial[3]));
  }

  /// v' = decay v + gain F + drive over particles [begin, end), the drag's work not tallied.
  static void advance_untallied(const Coefficients& c, double* MRFLUID_RESTRICT v, const double* MRFLUID_RESTRICT f,
                                Index begin, Index end) noexcept {
    const double* MRFLUID_RESTRICT decay = c.decay.data();
    const double* MRFLUID_RESTRICT gain = c.gain.data();
    const double* MRFLUID_RESTRICT drive = c.drive.data();
    for (Index i = begin; i < end; ++i) {
      v[3 * i] = decay[i] * v[3 * i] + gain[i] * f[3 * i] + drive[3 * i];
      v[3 * i + 1] = decay[i] * v[3 * i + 1] + gain[i] * f[3 * i + 1] + drive[3 * i + 1];
      v[3 * i + 2] = decay[i] * v[3 * i + 2] + gain[i] * f[3 * i + 2] + drive[3 * i + 2];
    }
  }

  /// Without drag: v' = v + (h / m_eff) F.
  static void advance_free(const Coefficients& c, double* MRFLUID_RESTRICT v, const double* MRFLUID_RESTRICT f,
                           Index begin, Index end) noexcept {
    const double* MRFLUID_RESTRICT gain = c.gain.data();
    for (Index i = begin; i < end; ++i) {
      v[3 * i] += gain[i] * f[3 * i];
      v[3 * i + 1] += gain[i] * f[3 * i + 1];
      v[3 * i + 2] += gain[i] * f[3 * i + 2];
    }
  }

  /// The coefficients of particles [begin, end) for the half step h [s]: the inputs (m_eff or
  /// I, gamma) read and, where one of them changed or `recompute`, the gains of that degree of
  /// freedom (a block at a time); the drive always.
  template <bool WithDrag>
  void refresh_range(const Particles& particles, std::span<const LinearDrag> drag,
                     std::span<const double> added_mass, double h, Index begin, Index end, bool recompute) {
    const double* MRFLUID_RESTRICT mass = particles.mass().data();
    const double* MRFLUID_RESTRICT moment_of_inertia = particles.inertia().data();
    const double* MRFLUID_RESTRICT extra = added_mass.empty() ? nullptr : added_mass.data();
    // The comparisons are selects, not branches, so that the loops vectorize.
    // Per degree of freedom: a Schiller-Naumann drag changes the translational gamma every
    // evaluation while the rotational (Stokes) one stays, so only the translation is redone.
    double translation_changed = recompute ? 1.0 : 0.0;
    double rotation_changed = translation_changed;
    for (Index i = begin; i < end; ++i) {
      const double m_eff = extra == nullptr ? mass[i] : mass[i] + extra[i];
      translation_changed = std::equal_to<>{}(m_eff, translation_.inertia[i]) ? translation_changed : 1.0;
      translation_.inertia[i] = m_eff;
    }
    for (Index i = begin; i < end; ++i) {
      rotation_changed = std::equal_to<>{}(moment_of_inertia[i], rotation_.inertia[i]) ? rotation_changed : 1.0;
      rotation_.inertia[i] = moment_of_inertia[i];
    }
    if constexpr (WithDrag) {
      // One pass over the drag: the gammas read and compared, and the drives set with the gains
      // as they are (right unless a gamma or an inertia changed, when they are redone below).
      double changed[2] = {0.0, 0.0};
      read_drag_and_drive(drag, begin, end, changed);
      if (translation_changed != 0.0 || changed[0] != 0.0) {
        set_gains<WithDrag>(translation_, h, begin, end);
        set_drive(translation_, drag, begin, end, [](const LinearDrag& d) -> const Vec3& { return d.fluid_velocity_m_s; });
      }
      if (rotation_changed != 0.0 || changed[1] != 0.0) {
        set_gains<WithDrag>(rotation_, h, begin, end);
        set_drive(rotation_, drag, begin, end,
                  [](const LinearDrag& d) -> const Vec3& { return d.fluid_angular_velocity_rad_s; });
      }
    } else {
      if (translation_changed != 0.0) set_gains<WithDrag>(translation_, h, begin, end);
      if (rotation_changed != 0.0) set_gains<WithDrag>(rotation_, h, begin, end);
    }
  }

  /// Both degrees of freedom in one pass over the drag: gamma stored (changed[0], changed[1] set
  /// to 1 where one differs from what was stored) and drive = gain gamma u with the stored gains.
  void read_drag_and_drive(std::span<const LinearDrag> drag, Index begin, Index end, double changed[2]) noexcept {
    double* MRFLUID_RESTRICT gamma_t = translation_.drag.data();
    double* MRFLUID_RESTRICT gamma_r = rotation_.drag.data();
    double* MRFLUID_RESTRICT drive_t = translation_.drive.data();
    double* MRFLUID_RESTRICT drive_r = rotation_.drive.data();
    const double* MRFLUID_RESTRICT gain_t = translation_.gain.data();
    const double* MRFLUID_RESTRICT gain_r = rotation_.gain.data();
    double changed_t = 0.0, changed_r = 0.0;
    for (Index i = begin; i < end; ++i) {
      const LinearDrag& d = drag[i];
      changed_t = std::equal_to<>{}(d.translational_kg_s, gamma_t[i]) ? changed_t : 1.0;
      changed_r = std::equal_to<>{}(d.rotational_kg_m2_s, gamma_r[i]) ? changed_r : 1.0;
      gamma_t[i] = d.translational_kg_s;
      gamma_r[i] = d.rotational_kg_m2_s;
      const double g_t = gain_t[i] * d.translational_kg_s;
      const double g_r = gain_r[i] * d.rotational_kg_m2_s;
      drive_t[3 * i] = g_t * d.fluid_velocity_m_s[0];
      drive_t[3 * i + 1] = g_t * d.fluid_velocity_m_s[1];
      drive_t[3 * i + 2] = g_t * d.fluid_velocity_m_s[2];
      drive_r[3 * i] = g_r * d.fluid_angular_velocity_rad_s[0];
      drive_r[3 * i + 1] = g_r * d.fluid_angular_velocity_rad_s[1];
      drive_r[3 * i + 2] = g_r * d.fluid_angular_velocity_rad_s[2];
    }
    changed[0] = changed_t;
    changed[1] = changed_r;
  }

  /// decay and gain from the stored gamma and m_eff; phi from the series, then by expm1 for
  /// the rare a >= 1/4.
  template <bool WithDrag>
  static void set_gains(Coefficients& c, double h, Index begin, Index end) noexcept {
    double* MRFLUID_RESTRICT decay = c.decay.data();
    double* MRFLUID_RESTRICT gain = c.gain.data();
    const double* MRFLUID_RESTRICT inertia = c.inertia.data();
    const double* MRFLUID_RESTRICT gamma = c.drag.data();
    if constexpr (!WithDrag) {
      for (Index i = begin; i < end; ++i) gain[i] = h / inertia[i];
    } else {
      double beyond_series = 0.0;  // 1 once some a >= 1/4 (a select, not a count: it vectorizes)
      for (Index i = begin; i < end; ++i) {
        const double h_per_inertia = h / inertia[i];
        const double a = gamma[i] * h_per_inertia;
        beyond_series = a < relaxation_series_limit ? beyond_series : 1.0;
        const double phi = relaxation_series(a);
        decay[i] = 1.0 - phi * a;
        gain[i] = phi * h_per_inertia;
      }
      if (beyond_series != 0.0) {
        for (Index i = begin; i < end; ++i) {
          const double h_per_inertia = h / inertia[i];
          const double a = gamma[i] * h_per_inertia;
          if (a < relaxation_series_limit) continue;
          const double phi = relaxation_factor(a);
          decay[i] = 1.0 - phi * a;
          gain[i] = phi * h_per_inertia;
        }
      }
    }
  }

  /// drive = gain gamma u with u = fluid(drag[i]) (every refresh: in a shear flow u changes as
  /// the particles move, while the gains do not).
  template <class Fluid>
  static void set_drive(Coefficients& c, std::span<const LinearDrag> drag, Index begin, Index end,
                        Fluid fluid) noexcept {
    double* MRFLUID_RESTRICT drive = c.drive.data();
    const double* MRFLUID_RESTRICT gain = c.gain.data();
    const double* MRFLUID_RESTRICT gamma = c.drag.data();
    for (Index i = begin; i < end; ++i) {
      const Vec3& u = fluid(drag[i]);
      const double g = gain[i] * gamma[i];
      drive[3 * i] = g * u[0];
      drive[3 * i + 1] = g * u[1];
      drive[3 * i + 2] = g * u[2];
    }
  }

  Coefficients translation_;
  Coefficients rotation_;
  std::vector<double> partial_;  ///< per-thread drag work (scratch)
  double h_s_ = 0.0;             ///< the half step the coefficients were computed for [s]
  bool valid_ = false;
};

}  // namespace mrfluid::detail
