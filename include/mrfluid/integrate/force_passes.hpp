#pragma once
/// \file force_passes.hpp
/// The Simulation's per-evaluation loops over pairs and particles (integrate/simulation.hpp
/// calls them from `evaluate`): the one pair loop (kinematics once per candidate pair, then every
/// pair policy whose range covers it), the one particle loop (body policies), and the linear-drag
/// and added-mass hooks.
///
/// Threads (core/parallel.hpp, docs/parallel.md): each loop splits its items into contiguous
/// static blocks, one per thread. Per-particle results are written by one iteration each; pair
/// forces and torques, which scatter to both particles, go into one buffer per thread that is
/// added in thread order; energies and flags are per thread, merged in thread order. So a run
/// repeats bit for bit for a fixed thread count. Below `min_parallel_items` items a loop runs on
/// one thread and writes straight into the particles.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/integrate/forces.hpp"
#include "mrfluid/integrate/pair_store.hpp"
#include "mrfluid/integrate/particle_store.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace mrfluid::detail {

/// Energies a pass adds to the ledger [J].
struct PassEnergies {
  double stored_J = 0.0;
  double dissipated_J = 0.0;
  double boundary_work_J = 0.0;
  PassEnergies& operator+=(const PassEnergies& o) noexcept {
    stored_J += o.stored_J;
    dissipated_J += o.dissipated_J;
    boundary_work_J += o.boundary_work_J;
    return *this;
  }
};

template <class... Policies>
class ForcePasses {
 public:
  using ForceSet = Forces<Policies...>;
  /// Loops over fewer items than this run on one thread.
  static constexpr std::size_t min_parallel_items = 256;

  /// The pair loop over the store's candidates. `policy_gap[I]` is pair policy I's surface-gap
  /// reach [m], `max_gap` the largest.
  PassEnergies pair_pass(ForceSet& forces, Particles& particles, const Domain& domain,
                         PairStore<Policies...>& store, const StepContext& ctx,
                         const std::array<double, sizeof...(Policies)>& policy_gap,
                         double max_gap) {
    auto records = store.records();
    const int threads = parallel::threads_for(records.size(), min_parallel_items);
    auto f = particles.force();
    auto t = particles.torque();
    const Index n = particles.size();
    if (threads > 1) {
      force_.reset(threads, n, Vec3::Zero());
      torque_.reset(threads, n, Vec3::Zero());
      flags_.reset(threads);
    }
    const PassEnergies energies = parallel::for_blocks(
        records.size(), threads, partial_, [&](std::size_t begin, std::size_t end, int thread) {
          const bool own = threads > 1;
          Vec3* force = own ? force_.of(thread) : f.data();
          Vec3* torque = own ? torque_.of(thread) : t.data();
          const StepContext local = own ? flags_.context(ctx, thread) : ctx;
          PassEnergies sums;
          for (std::size_t k = begin; k < end; ++k) {
            visit_pair(forces, particles, domain, store, k, local, policy_gap, max_gap, force,
                       torque, sums);
          }
          return sums;
        });
    if (threads > 1) {
      reduce(threads, f, t);
      flags_.merge_into(ctx);
    }
    return energies;
  }

  /// The particle loop of the body policies (per-particle results: no buffers).
  PassEnergies body_pass(ForceSet& forces, Particles& particles,
                         ParticleStore<Policies...>& states, const StepContext& ctx) {
    const int threads = parallel::threads_for(particles.size(), min_parallel_items);
    if (threads > 1) flags_.reset(threads);
    auto f = particles.force();
    auto t = particles.torque();
    const PassEnergies energies = parallel::for_blocks(
        particles.size(), threads, partial_,
        [&](std::size_t begin, std::size_t end, int thread) {
          const StepContext local = threads > 1 ? flags_.context(ctx, thread) : ctx;
          PassEnergies sums;
          for (Index i = begin; i < end; ++i) {
            forces.for_each([&](const auto& p, auto index) {
              using P = std::decay_t<decltype(p)>;
              if constexpr (BodyForce<P>) {
                const BodyResult b = [&] {
                  if constexpr (HasParticleState<P>) {
                    return p.body_force(particles, i, states.template states<decltype(index)::value>()[i], local);
                  } else {
                    return p.body_force(particles, i, local);
                  }
                }();
                // By component: `b` comes from memory written a component at a time, and a
                // vector load of it waited on the stores (store forwarding; ~5% of a step).
                for (int k = 0; k < 3; ++k) {
                  f[i][k] += b.force_N[k];
                  t[i][k] += b.torque_Nm[k];
                }
                sums.stored_J += b.stored_energy_J;
                sums.dissipated_J += b.dissipated_energy_J;
                sums.boundary_work_J += b.boundary_work_J;
              }
            });
          }
          return sums;
        });
    if (threads > 1) flags_.merge_into(ctx);
    return energies;
  }

  /// The summed linear drag of all policies at each particle (targets averaged by weight).
  void drag_pass(const ForceSet& forces, const Particles& particles, const StepContext& ctx,
                 std::vector<LinearDrag>& drag) {
    drag.resize(particles.size());
    const int threads = parallel::threads_for(particles.size(), min_parallel_items);
    if (threads > 1) flags_.reset(threads);
    parallel::for_blocks(particles.size(), threads, partial_,
                         [&](std::size_t begin, std::size_t end, int thread) {
                           const StepContext local = threads > 1 ? flags_.context(ctx, thread) : ctx;
                           for (Index i = begin; i < end; ++i) {
                             drag[i] = linear_drag(forces, particles, i, local);
                           }
                           return PassEnergies{};
                         });
    if (threads > 1) flags_.merge_into(ctx);
  }

  /// The summed added mass of all policies at each particle [kg].
  void added_mass_pass(const ForceSet& forces, const Particles& particles,
                       std::vector<double>& added_mass) {
    added_mass.assign(particles.size(), 0.0);
    const int threads = parallel::threads_for(particles.size(), min_parallel_items);
    parallel::for_blocks(particles.size(), threads, partial_,
                         [&](std::size_t begin, std::size_t end, int) {
                           for (Index i = begin; i < end; ++i) {
                             forces.for_each([&](const auto& p, auto) {
                               if constexpr (ProvidesAddedMass<std::decay_t<decltype(p)>>) {
                                 added_mass[i] += p.added_mass(particles, i);
                               }
                             });
                           }
                           return PassEnergies{};
                         });
  }

 private:
  static LinearDrag linear_drag(const ForceSet& forces, const Particles& particles, Index i,
                                const StepContext& ctx) {
    if constexpr (ForceSet::linear_drag_count == 1) {
      // One drag policy (the usual case): its drag as it is, no weighted average to divide out.
      LinearDrag only;
      forces.for_each([&](const auto& p, auto) {
        if constexpr (ProvidesLinearDrag<std::decay_t<decltype(p)>>) only = p.linear_drag(particles, i, ctx);
      });
      return only;
    } else {
      double gamma = 0.0, gamma_rot = 0.0;
      Vec3 u = Vec3::Zero(), omega = Vec3::Zero();
      forces.for_each([&](const auto& p, auto) {
        if constexpr (ProvidesLinearDrag<std::decay_t<decltype(p)>>) {
          const LinearDrag d = p.linear_drag(particles, i, ctx);
          gamma += d.translational_kg_s;
          gamma_rot += d.rotational_kg_m2_s;
          u += d.translational_kg_s * d.fluid_velocity_m_s;
          omega += d.rotational_kg_m2_s * d.fluid_angular_velocity_rad_s;
        }
      });
      return LinearDrag{gamma, gamma_rot, gamma > 0 ? Vec3(u / gamma) : Vec3::Zero(),
                        gamma_rot > 0 ? Vec3(omega / gamma_rot) : Vec3::Zero()};
    }
  }

  /// One candidate pair k: kinematics once, then each pair policy in range; forces and torques
  /// into `force` / `torque` (the particles' arrays or this thread's buffers). The geometry is
  /// computed first; the velocities and masses only if some policy is called (an idle pair of
  /// a SkipsIdlePairs policy costs its positions and radii only).
  static void visit_pair(ForceSet& forces, const Particles& particles, const Domain& domain,
                         PairStore<Policies...>& store, std::size_t k, const StepContext& ctx,
                         const std::array<double, sizeof...(Policies)>& policy_gap,
                         double max_gap, Vec3* force, Vec3* torque, PassEnergies& sums) {
    const auto x = particles.position();
    const auto v = particles.velocity();
    const auto w = particles.angular_velocity();
    const auto r = particles.radius();
    const auto m = particles.mass();
    PairRecord& rec = store.records()[k];
    const Index i = rec.i;
    const Index j = rec.j;
    const Vec3 separation = domain.minimum_image(x[j] - x[i]);
    const double distance_sq = separation.squaredNorm();
    const double contact = r[i] + r[j];
    const double reach = contact + max_gap;
    if (distance_sq >= reach * reach) {
      if (rec.in_reach != 0) {  // only on the first pass beyond reach: nothing to forget after
        reset_pair_states(forces, store, k);
        rec.force_i_N.setZero();
        rec.in_reach = 0;
        rec.remembered = 0;
      }
      return;
    }
    // The record is written only where something changed: a pair that stays idle leaves its
    // cache line clean (at 1e6 particles the step streams the records; docs/performance.md).
    if (rec.in_reach == 0) rec.in_reach = 1;
    if (distance_sq == 0.0) {
      rec.force_i_N.setZero();
      ctx.flag("coincident particle centres, distance [m]", rec.id_i, rec.id_j, 0.0,
               Severity::error);
      return;
    }
    // The geometry first: it decides which policies are called (acts_on sees only this part).
    // Aggregate initialization, not the default constructor and assignments: the compiler
    // stopped inlining that constructor here once the pair store grew (a sheared contact
    // step 3% slower).
    const double distance_m = std::sqrt(distance_sq);
    PairKinematics kin{.i = i,
                       .j = j,
                       .id_i = rec.id_i,
                       .id_j = rec.id_j,
                       .separation_m = separation,
                       .distance_m = distance_m,
                       .normal = separation / distance_m,
                       .radius_i_m = r[i],
                       .radius_j_m = r[j],
                       .overlap_m = contact - distance_m,
                       .effective_radius_m = r[i] * r[j] / contact,
                       .particles = &particles};
    std::array<bool, sizeof...(Policies)> call{};
    bool any_call = false;
    forces.for_each([&](const auto& p, auto index) {
      using P = std::decay_t<decltype(p)>;
      constexpr std::size_t I = decltype(index)::value;
      if constexpr (PairForce<P>) {
        if (kin.overlap_m > -policy_gap[I]) {
          if constexpr (SkipsIdlePairs<P>) {
            // Neither acting nor remembering: the call would return zero and keep the default
            // state (the concept's contract), so neither it nor the state's bytes are needed.
            call[I] = (rec.remembered & PairStore<Policies...>::template remembered_bit<I>) != 0 ||
                      p.acts_on(kin);
          } else {
            call[I] = true;
          }
          any_call = any_call || call[I];
        } else if constexpr (SkipsIdlePairs<P>) {
          constexpr std::uint32_t bit = PairStore<Policies...>::template remembered_bit<I>;
          if ((rec.remembered & bit) != 0) {  // a clear bit: the state is already the default
            store.template states<I>()[k] = typename P::pair_state_type{};
            rec.remembered &= ~bit;
          }
        } else if constexpr (HasPairState<P>) {
          store.template states<I>()[k] = typename P::pair_state_type{};
        }
      }
    });
    if (!any_call) {  // nothing acts on the pair: its velocities and masses are not even read
      if (rec.force_i_N != Vec3::Zero()) rec.force_i_N.setZero();
      return;
    }
    kin.velocity_i_m_s = v[i];
    kin.velocity_j_m_s = v[j];
    kin.angular_velocity_i_rad_s = w[i];
    kin.angular_velocity_j_rad_s = w[j];
    kin.effective_mass_kg = m[i] * m[j] / (m[i] + m[j]);
    PairResult total;
    forces.for_each([&](const auto& p, auto index) {
      using P = std::decay_t<decltype(p)>;
      constexpr std::size_t I = decltype(index)::value;
      if constexpr (PairForce<P>) {
        if (!call[I]) return;
        if constexpr (SkipsIdlePairs<P>) {
          constexpr std::uint32_t bit = PairStore<Policies...>::template remembered_bit<I>;
          auto& state = store.template states<I>()[k];
          total += p.pair_force(kin, state, ctx);
          const std::uint32_t remembered =
              P::remembers(state) ? (rec.remembered | bit) : (rec.remembered & ~bit);
          if (remembered != rec.remembered) rec.remembered = remembered;
        } else if constexpr (HasPairState<P>) {
          total += p.pair_force(kin, store.template states<I>()[k], ctx);
        } else {
          total += p.pair_force(kin, ctx);
        }
      }
    });
    force[i] += total.force_i_N;
    force[j] -= total.force_i_N;
    torque[i] += total.torque_i_Nm;
    torque[j] += total.torque_j_Nm;
    rec.force_i_N = total.force_i_N;
    sums.stored_J += total.stored_energy_J;
    sums.dissipated_J += total.dissipated_energy_J;
  }

  static void reset_pair_states(ForceSet& forces, PairStore<Policies...>& store, std::size_t k) {
    forces.for_each([&](const auto& p, auto index) {
      using P = std::decay_t<decltype(p)>;
      if constexpr (PairForce<P> && HasPairState<P>) {
        store.template states<decltype(index)::value>()[k] = typename P::pair_state_type{};
      }
    });
  }

  /// f[i] += sum over threads of the force buffers (thread order), the same for torques.
  void reduce(int threads, std::span<Vec3> f, std::span<Vec3> t) {
    const std::size_t n = f.size();
    parallel::for_blocks(n, threads, partial_, [&](std::size_t begin, std::size_t end, int) {
      force_.reduce_into(f, begin, end);
      torque_.reduce_into(t, begin, end);
      return PassEnergies{};
    });
  }

  parallel::ThreadBuffers<Vec3> force_, torque_;
  parallel::ThreadFlags flags_;
  std::vector<PassEnergies> partial_;
};

}  // namespace mrfluid::detail
