#pragma once
/// \file near_field_update.hpp
/// Multiple time stepping for the magnetics that also follows the moments: a fast field policy
/// (core/concepts.hpp, FieldForce) to put after a `Slow<MutualDipoles<Sources, ...>>` in a force
/// set, with the same applied-field sources, for the linear law (linear_magnetization.hpp).
///
/// NearFieldCorrection (near_field_correction.hpp) corrects the held forces of near pairs for
/// their motion at the moments of the last solve. Between solves the moments lag too: when two
/// spheres snap together their mutual polarization grows by percents per step (docs/
/// performance.md). This policy updates the moments of the near block every step on the held
/// rest of the field, and corrects the near pairs' forces with them.
///
/// At a solve (StepContext::slow_refresh) it records the moments m^0 the solve left in Particles,
/// the positions x^0, the applied field's gradient G_i = grad H_ext(x^0_i) (field_source.hpp),
/// the near pairs (surface gap below `reach_gap_m`, minimum image) with their separations r^0,
/// and, per particle, the field of everything but its near pairs:
///
///     H_rest,i = m^0_i / alpha_i - sum_{j near i} T(r^0_ij) m^0_j,
///
/// alpha_i = 4 pi a_i^3 beta_i (m = alpha H_loc at a converged linear solve, so m^0 / alpha is the
/// local field: the applied field, the far pairs and every periodic image). T is the pair tensor
/// of the kernel (dipole.hpp; use the kernel of the scene's DipoleSum). Every step after, with
/// the current separations r and positions x, `moment_sweeps` Jacobi sweeps
///
///     m^(s+1)_i = alpha_i ( H_rest,i + G_i (x_i - x^b_i) + sum_{j near i} T(r_ij) m^(s)_j ),
///     m^(0) = m^0,
///
/// x^b the base position (x^0, until the particle crosses a periodic face; below), G_i the
/// applied gradient there (G^0_i at the solve),
///
/// (a sweep cuts the near block's error by about alpha T ~ 1/4 to 1/2; 0 sweeps keeps m^0, the
/// NearFieldCorrection; a sweep that would change the moments more than the one before, which
/// happens where alpha T exceeds 1 as for point dipoles in deep overlap, is not taken and a
/// warning, once per solve interval, names the sweep) and it adds, for each near pair, the change of its force, and for each
/// particle the applied field's force on the moment's change,
///
///     dF_i = F_ij(m_i, m_j, r_ij) - F_ij(m^0_i, m^0_j, r^0_ij),   dF_j = -dF_i,
///     dF_i += mu0 (G_i m_i - G^0_i m^0_i)
///
/// (the pair terms conserve momentum). The applied field is not periodic (docs/magnetics.md: in
/// the paper's cell m_x flips sign across the x faces): a particle that crosses a periodic face
/// gets the applied field's change between the two points in H_rest, and its base moves to the
/// new point with that point's gradient.
///
/// With `continue_sweeps` (the default) each step's sweeps start from the last step's moments
/// instead of m^0, so that the near block keeps converging over the interval (a few sweeps per
/// step then do what many would from m^0); after a refused sweep, and with one sweep per step,
/// they start from m^0.
///
/// With the slow forces extrapolated (SimulationOptions::extrapolate_slow_forces: the Simulation
/// applies F_k + f (F_k - F_{k-1}), f from StepContext::slow_extrapolation), the policy keeps the
/// two kinds of change apart. At each solve after the first it records, for the new near pairs,
/// their force at the solve before (its moments and separations), each particle's H_rest less
/// the applied field there, and the near pairs' and the applied field's force; between solves it
/// adds f times the change of the first to H_rest, and takes f times the change of the near and
/// applied forces out of the extrapolated ones (it follows those itself). So the far pairs and
/// the periodic images move on the line through the last two solves (their lag becomes O((K
/// dt)^2)), and the near block is updated as before.
///
/// With `far_field_interval_steps` L > 0, every L-th step after a solve the far pairs' and the
/// periodic images' field of the moments' change since the solve is added to H_rest until the
/// next product, with `far_forces` (the default) their forces' change too, and with `far_motion`
/// their field's first-order change with the particles' motion: far_field_follower.hpp says how,
/// what each gains in the paper scene, and what it costs.
/// What stays lagged: the far pairs' response to the near block's change of moments (a contact
/// that snaps shut changes its moments by percents within a few steps, and that is not on a line
/// through the solves) unless L > 0, and between products then; without
/// extrapolation (or far_motion for the field) the far pairs and the other periodic images (the
/// smooth part of the slab sum, with the slab's demagnetization) in H_rest and their forces, the
/// change of G along the path, and pairs that came within reach after the solve (they are taken
/// from the next solve on). Its stored energy is that of NearFieldCorrection, the pair energies'
/// change at the held moments (the moments' update does work that the ledger does not book).
/// Particles' moments stay those of the solve; `updated_moments_A_m2()` gives the updated ones.
/// benchmarks/report_speed_error.cpp measures the force error against a converged solve
/// (docs/performance.md).
///
/// Parameters: reach_gap_m >= 0 [m] (0: no near pairs; the moments then follow only the applied
/// field's gradient, and with 0 sweeps the held forces stay as they are, corrected only for
/// particles that cross a periodic face); moment_sweeps in [0, 16] (default 2); continue_sweeps;
/// moment_reach_gap_m in [0, reach_gap_m], or < 0 (the default) for the whole reach: only the
/// near pairs within it enter the sweeps (the others' fields on the moments stay at the
/// solve's, in H_rest), while every near pair's force follows; far_field_interval_steps in
/// [0, 1e6] (0, the default: off); far_forces (true); far_motion (false; needs L > 0 and a Sum
/// with add_motion_field).
/// Cost per step: one kernel evaluation per near pair (its force at the solve is kept) and two
/// fields per pair of the sweeps and sweep; O(N) besides. The loops are in near_block.hpp: by
/// pairs on one thread below 2048 particles, gathered per particle on the OpenMP threads from
/// 2048 on (core/parallel.hpp); the choice depends on the particle count only, so a run does not
/// depend on the thread count. At each solve: a cell-list search.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/interaction.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/far_field_follower.hpp"
#include "mrfluid/magnetic/field_source.hpp"
#include "mrfluid/magnetic/linear_magnetization.hpp"
#include "mrfluid/magnetic/near_block.hpp"
#include "mrfluid/magnetic/near_field_update_parameters.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"
#include "mrfluid/neighbour/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace mrfluid::magnetic {

template <FieldSource Sources, DipoleKernel Kernel = VolumeAveragedDipole>
class NearFieldUpdate {
 public:
  using Parameters = NearFieldUpdateParameters;

  /// `sources`: the applied field of the scene's MutualDipoles (a copy).
  NearFieldUpdate(const Parameters& p, Sources sources, Kernel kernel = Kernel{})
      : parameters_(p), sources_(std::move(sources)), kernel_(std::move(kernel)) {
    parameters_.validate();
  }
  [[nodiscard]] const Parameters& parameters() const noexcept { return parameters_; }
  /// Mutable: a time-dependent field is changed here as in the MutualDipoles.
  [[nodiscard]] Sources& sources() noexcept { return sources_; }

  /// The slow MutualDipoles whose solves this policy follows (any slow policy with a mutable
  /// `sum()` that is a DipoleSum): its G for far_field_interval_steps > 0, for the next
  /// compute_field only. A Simulation calls it before each evaluation. After a checkpoint's load
  /// the policy prepares that Sum again at the last solve's positions (the checkpoint does not
  /// hold its set-up; the result is the same to the bit).
  template <class Slow>
    requires DipoleSum<std::remove_cvref_t<decltype(std::declval<Slow&>().sum())>> &&
             (!std::is_const_v<std::remove_reference_t<decltype(std::declval<Slow&>().sum())>>)
  void follow_slow(Slow& slow) noexcept {
    far_.product().bind(slow.sum());
  }

  void compute_field(const Particles& particles, const Domain& domain, const StepContext& ctx,
                     FieldOutput& out) {
    // The handle on G is for this evaluation only.
    struct Unbind {
      detail::FieldProduct& product;
      ~Unbind() { product.reset(); }
    } unbind{far_.product()};
    const bool far = parameters_.far_field_interval_steps > 0;
    if (far && !far_.product().bound()) {
      throw InvalidArgument("NearFieldUpdateParameters::far_field_interval_steps",
                            std::to_string(parameters_.far_field_interval_steps),
                            "0 unless the slow MutualDipoles is followed (follow_slow; a Simulation does it when "
                            "the MutualDipoles comes earlier in the force set)");
    }
    if (parameters_.far_motion && !far_.product().has_motion_field()) {
      throw InvalidArgument("NearFieldUpdateParameters::far_motion", "true",
                            "false unless the slow MutualDipoles' Sum has add_motion_field (SlabEwaldSum)");
    }
    const Index n = particles.size();
    correction_.assign(n, Vec3::Zero());
    if (ctx.slow_refresh) {
      // L at or above the solve interval: no product fell between the solves, while the rest
      // field's extrapolation had its moments' part taken out.
      if (far && !warned_interval_ && steps_since_solve_ > 0 &&
          steps_since_solve_ < static_cast<std::uint64_t>(parameters_.far_field_interval_steps)) {
        warned_interval_ = true;
        ctx.flag("near-field update: far_field_interval_steps is not below the steps between solves (no far field was "
                 "computed between them); steps between solves",
                 -1, -1, static_cast<double>(steps_since_solve_ + 1));
      }
      warned_since_solve_ = false;
      steps_since_solve_ = 0;
      record(particles, domain, ctx);
      updated_ = held_;
      far_.clear_held(n);
      return;
    }
    ++steps_since_solve_;
    // No moments and no applied gradient at the solve (e.g. a scene at zero field): every
    // update is zero until the next solve.
    if (idle_) return;
    // Particles added, removed or reordered since the solve: nothing to update until the next.
    if (!std::equal(ids_.begin(), ids_.end(), particles.id().begin(), particles.id().end())) {
      updated_.assign(particles.magnetic_moment().begin(), particles.magnetic_moment().end());
      return;
    }
    const auto x = particles.position();
    const int threads = parallel::threads_for(n, parallel_min_particles);
    // Each near pair's kernel at its current separation, once per step.
    block_.couple(x, particles.radius(), domain, kernel_, threads);
    // The rest of the field, moved along the applied field's gradient.
    rebase_wrapped(x, domain);
    moved_field_.resize(n);
    for (Index i = 0; i < n; ++i) {
      moved_field_[i] = rest_field_[i] + applied_gradient_[i] * domain.minimum_image(x[i] - base_position_[i]);
    }
    // With the slow forces extrapolated, the rest of the field is extrapolated at the same f
    // (unless far_motion follows the motion itself), and the near pairs' and the applied
    // field's share of the extrapolated forces is taken out (this policy follows those itself).
    const double f = has_rates_ ? ctx.slow_extrapolation : 0.0;
    if (f != 0.0) {
      const double field_f = parameters_.far_motion ? 0.0 : f;
      for (Index i = 0; i < n; ++i) {
        moved_field_[i] += field_f * rest_field_change_[i];
        correction_[i] -= f * followed_force_change_[i];
      }
    }
    // The far field of the moments' change since the solve: every L-th step from the last
    // step's moments, held in between.
    if (far && updated_.size() == n) {
      if (steps_since_solve_ % static_cast<std::uint64_t>(parameters_.far_field_interval_steps) == 0) {
        far_.product_step(particles, domain, ctx, std::span<const Vec3>(solve_position_),
                          std::span<const NearFieldPair>(pairs_), sweep_pairs_, kernel_, std::span<const Vec3>(updated_),
                          std::span<const Vec3>(held_), parameters_.far_forces, parameters_.far_motion);
      }
      far_.add_held_field(moved_field_);
    }
    // Continued from the last step's moments unless a sweep was refused since the solve (a
    // diverging block would otherwise grow step after step; one sweep per step cannot tell).
    // A continued step whose sweeps stop contracting starts again from the solve's moments, and
    // only a refusal from there is reported.
    bool continued = parameters_.continue_sweeps && parameters_.moment_sweeps >= 2 && !warned_since_solve_ &&
                     updated_.size() == n;
    if (!continued) updated_ = held_;
    field_.resize(n);
    double last_change = std::numeric_limits<double>::infinity();
    for (int sweep = 0; sweep < parameters_.moment_sweeps; ++sweep) {
      // The next iterate into field_, kept until the sweep is accepted (near_block.hpp).
      block_.sweep(moved_field_, polarizability_, updated_, field_, threads);
      double change = 0.0;
      for (Index i = 0; i < n; ++i) change += (field_[i] - updated_[i]).squaredNorm();
      // Jacobi on the near block diverges where alpha T has an eigenvalue beyond +-1 (point
      // dipoles in deep overlap): a sweep that changes the moments more than the one before is
      // not taken, and the last contracting iterate stays.
      if (!(change <= last_change)) {
        if (continued) {
          // The carried-over moments drifted along a mode the block does not contract: this
          // step starts again from the solve's moments.
          continued = false;
          updated_ = held_;
          last_change = std::numeric_limits<double>::infinity();
          sweep = -1;
          continue;
        }
        if (!warned_since_solve_) ctx.flag("near-field update: moment sweeps not contracting (near block beyond the Jacobi "
                 "radius); kept the last contracting sweep; sweep",
                 -1, -1, static_cast<double>(sweep + 1));
        warned_since_solve_ = true;
        break;
      }
      last_change = change;
      std::swap(updated_, field_);
    }
    // Each pair's force change into correction_, then the applied field's on each moment.
    out.stored_energy_J = block_.add_force_changes(updated_, held_, correction_, threads);
    far_.add_held_forces(correction_);
    for (Index i = 0; i < n; ++i) {
      correction_[i] += constants::mu0 * (applied_gradient_[i] * updated_[i] - solve_gradient_[i] * held_[i]);
      out.force_N[i] += correction_[i];
    }
  }

  /// The forces this policy added at the last evaluation [N] (zero on a solve step).
  [[nodiscard]] std::span<const Vec3> last_correction_N() const noexcept { return correction_; }
  /// The near block's moments at the last evaluation [A m^2] (the solve's elsewhere).
  [[nodiscard]] std::span<const Vec3> updated_moments_A_m2() const noexcept { return updated_; }
  /// The near pairs recorded at the last solve.
  [[nodiscard]] std::span<const NearFieldPair> near_pairs() const noexcept { return pairs_; }

  /// Checkpoint: what the last solve left (so that a restarted run repeats bit for bit).
  void save(OutArchive& out) const {
    out.write(pairs_);
    out.write(sweep_pairs_);
    out.write(solve_position_);
    out.write(solve_applied_field_);
    out.write(rest_field_change_);
    out.write(followed_force_change_);
    out.write(has_rates_);
    out.write(updated_);
    out.write(held_);
    out.write(rest_field_);
    out.write(polarizability_);
    out.write(base_position_);
    out.write(applied_gradient_);
    out.write(solve_gradient_);
    out.write(ids_);
    out.write(steps_since_solve_);
    far_.save(out);
  }
  void load(InArchive& in) {
    in.read(pairs_);
    in.read(sweep_pairs_);
    in.read(solve_position_);
    in.read(solve_applied_field_);
    in.read(rest_field_change_);
    in.read(followed_force_change_);
    in.read(has_rates_);
    in.read(updated_);
    in.read(held_);
    in.read(rest_field_);
    in.read(polarizability_);
    in.read(base_position_);
    in.read(applied_gradient_);
    in.read(solve_gradient_);
    in.read(ids_);
    in.read(steps_since_solve_);
    far_.load(in);
    idle_ = nothing_to_update();
    set_block();
  }

 private:
  /// At a solve: the held moments, the near pairs and the rest of each particle's field.
  void record(const Particles& particles, const Domain& domain, const StepContext& ctx) {
    const Index n = particles.size();
    const auto x = particles.position();
    const auto a = particles.radius();
    const auto mu_r = particles.relative_permeability();
    // The solve before, for the rates of change (extrapolation): the same particles only.
    const bool previous = !ids_.empty() &&
                          std::equal(ids_.begin(), ids_.end(), particles.id().begin(), particles.id().end());
    std::swap(previous_moment_, held_);
    std::swap(previous_position_, solve_position_);
    std::swap(previous_applied_field_, solve_applied_field_);
    std::swap(previous_gradient_, solve_gradient_);
    held_.assign(particles.magnetic_moment().begin(), particles.magnetic_moment().end());
    base_position_.assign(x.begin(), x.end());
    solve_position_.assign(x.begin(), x.end());
    ids_.assign(particles.id().begin(), particles.id().end());
    polarizability_.resize(n);
    rest_field_.resize(n);
    applied_gradient_.resize(n);
    solve_gradient_.resize(n);
    solve_applied_field_.resize(n);
    for (Index i = 0; i < n; ++i) {
      const FieldAndGradient applied = field_and_gradient(sources_, x[i]);
      applied_gradient_[i] = applied.grad_H_A_m2;
      solve_applied_field_[i] = applied.H_A_m;
      polarizability_[i] = sphere_polarizability_m3(a[i], mu_r[i]);
      solve_gradient_[i] = applied_gradient_[i];
      rest_field_[i] = polarizability_[i] > 0.0 ? Vec3(held_[i] / polarizability_[i]) : Vec3::Zero();
    }
    if (parameters_.far_field_interval_steps > 0) far_.record_solve(particles, domain, ctx, held_, parameters_.far_forces);
    pairs_.clear();
    idle_ = nothing_to_update();
    const bool search = n >= 2 && parameters_.reach_gap_m > 0.0 && !idle_;
    if (search) search_.update(particles, domain, parameters_.reach_gap_m);
    // The pairs that enter the sweeps first (moment_reach_gap_m), then the others.
    const double moment_reach = parameters_.moment_reach_gap_m < 0.0 ? parameters_.reach_gap_m
                                                                      : parameters_.moment_reach_gap_m;
    for (const bool sweeps : {true, false}) {
      for (const neighbour::Pair& pair : search ? search_.pairs() : std::span<const neighbour::Pair>{}) {
        const Vec3 d = domain.minimum_image(x[pair.j] - x[pair.i]);
        const double r = d.norm();
        if (!(r > 0.0) || (r - a[pair.i] - a[pair.j] < moment_reach) != sweeps) continue;
        const DipoleCoupling c = kernel_.coupling(r, a[pair.i], a[pair.j]);
        const Vec3 unit = d / r;
        pairs_.push_back({pair.i, pair.j, d, c.force_on_i(unit, r, held_[pair.i], held_[pair.j]),
                          Vec3::Zero(), c.energy(unit, held_[pair.i], held_[pair.j])});
        if (!sweeps) continue;
        rest_field_[pair.i] -= c.field(unit, held_[pair.j]);
        rest_field_[pair.j] -= c.field(unit, held_[pair.i]);
      }
      if (sweeps) sweep_pairs_ = pairs_.size();
    }
    set_block();
    has_rates_ = previous;
    if (previous) record_changes(particles, domain, ctx);
  }

  /// The near pairs' ends, solve forces and energies for the per-step loops (near_block.hpp).
  void set_block() {
    block_pairs_.resize(pairs_.size());
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      const NearFieldPair& p = pairs_[k];
      block_pairs_[k] = {p.i, p.j, p.solve_force_on_i_N, p.solve_energy_J};
    }
    block_.set_pairs(block_pairs_, ids_.size(), sweep_pairs_);
  }

  /// The changes since the solve before, for the same near pairs: each pair's force, each
  /// particle's rest of the field less the applied field (the particles' own field; the applied
  /// one is followed along the gradient), and each particle's force of the near pairs and the
  /// applied field (the share of the slow forces that this policy follows itself).
  void record_changes(const Particles& particles, const Domain& domain, const StepContext& ctx) {
    const Index n = particles.size();
    const auto a = particles.radius();
    rest_field_change_.resize(n);
    followed_force_change_.resize(n);
    for (Index i = 0; i < n; ++i) {
      const Vec3 previous_rest = polarizability_[i] > 0.0 ? Vec3(previous_moment_[i] / polarizability_[i]) : Vec3::Zero();
      rest_field_change_[i] = (rest_field_[i] - solve_applied_field_[i]) - (previous_rest - previous_applied_field_[i]);
      followed_force_change_[i] =
          constants::mu0 * (solve_gradient_[i] * held_[i] - previous_gradient_[i] * previous_moment_[i]);
    }
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      NearFieldPair& p = pairs_[k];
      const Vec3 d = domain.minimum_image(previous_position_[p.j] - previous_position_[p.i]);
      const double r = d.norm();
      if (!(r > 0.0)) continue;
      const DipoleCoupling c = kernel_.coupling(r, a[p.i], a[p.j]);
      const Vec3 unit = d / r;
      if (k < sweep_pairs_) {  // H_rest leaves out the pairs of the sweeps (record)
        rest_field_change_[p.i] += c.field(unit, previous_moment_[p.j]);
        rest_field_change_[p.j] += c.field(unit, previous_moment_[p.i]);
      }
      p.force_change_on_i_N = p.solve_force_on_i_N - c.force_on_i(unit, r, previous_moment_[p.i], previous_moment_[p.j]);
      followed_force_change_[p.i] += p.force_change_on_i_N;
      followed_force_change_[p.j] -= p.force_change_on_i_N;
    }
    // With the far field of the moments' change followed (far_field_interval_steps), the rest
    // field's extrapolation keeps only the motion's part of its change: the far field of
    // m^0 - m^(-1) with this solve's G is taken out.
    if (parameters_.far_field_interval_steps > 0) {
      far_.take_out_moments_part(domain, ctx, std::span<const NearFieldPair>(pairs_), sweep_pairs_, kernel_,
                                 std::span<const Vec3>(previous_moment_), std::span<const Vec3>(held_),
                                 parameters_.far_forces, rest_field_change_, followed_force_change_);
    }
  }

  /// Zero moments and zero applied gradients at the solve.
  [[nodiscard]] bool nothing_to_update() const noexcept {
    return std::all_of(held_.begin(), held_.end(), [](const Vec3& m) { return m.isZero(0.0); }) &&
           std::all_of(solve_gradient_.begin(), solve_gradient_.end(), [](const Mat3& g) { return g.isZero(0.0); });
  }

  /// A particle that crossed a periodic face since its base position (the wrapped position
  /// jumped by more than half a period) sits in another part of the applied field, which is not
  /// periodic (docs/magnetics.md): its rest field takes the applied field's change between the
  /// two points, and its base moves there with the gradient of the new point.
  void rebase_wrapped(std::span<const Vec3> x, const Domain& domain) {
    const Vec3 half = 0.5 * domain.length();
    for (Index i = 0; i < x.size(); ++i) {
      const Vec3 jump = x[i] - base_position_[i];
      bool wrapped = false;
      for (int q = 0; q < 3; ++q) wrapped = wrapped || (domain.periodic(q) && std::abs(jump[q]) > half[q]);
      if (!wrapped) continue;
      const FieldAndGradient there = field_and_gradient(sources_, x[i]);
      rest_field_[i] += there.H_A_m - field_and_gradient(sources_, base_position_[i]).H_A_m;
      base_position_[i] = x[i];
      applied_gradient_[i] = there.grad_H_A_m2;
    }
  }

  Parameters parameters_;
  Sources sources_;
  [[no_unique_address]] Kernel kernel_{};
  neighbour::CellList search_;
  std::vector<NearFieldPair> pairs_;  ///< the pairs of the sweeps first (sweep_pairs_ of them)
  std::size_t sweep_pairs_ = 0;
  std::vector<Vec3> held_, base_position_, rest_field_, moved_field_, updated_, field_, correction_;
  std::vector<Mat3> applied_gradient_;  ///< grad H_ext at the base position [A/m^2]
  std::vector<Mat3> solve_gradient_;    ///< grad H_ext at the solve's position [A/m^2]
  /// The per-step pair loops: by pairs on one thread below 2048 particles, else gathered per
  /// particle on the threads (near_block.hpp).
  detail::NearBlock<Kernel> block_;
  std::vector<detail::NearPairAtSolve> block_pairs_;  ///< scratch for set_block
  /// Below this many particles the loops run on one thread: at the paper's 362 particles (~6 k
  /// near pairs) the threaded loops made a two-thread step 4% slower, not faster, on the
  /// reference machine, whose second core ran at 55-90% of the first's speed (docs/parallel.md).
  static constexpr std::size_t parallel_min_particles = detail::NearBlock<Kernel>::default_gather_min_particles;
  std::vector<double> polarizability_;
  // For the extrapolation of the slow forces (StepContext::slow_extrapolation):
  std::vector<Vec3> solve_position_, solve_applied_field_;  ///< x^0 [m], H_ext(x^0) [A/m]
  std::vector<Vec3> previous_moment_, previous_position_, previous_applied_field_;  ///< the solve before
  std::vector<Mat3> previous_gradient_;                      ///< grad H_ext there [A/m^2]
  std::vector<Vec3> rest_field_change_;      ///< of H_rest - H_ext since the solve before [A/m]
  std::vector<Vec3> followed_force_change_;  ///< of the near pairs' and applied field's force [N]
  bool has_rates_ = false;                   ///< the changes above are set
  bool idle_ = false;  ///< zero moments and gradients at the last solve: nothing to update
  std::vector<ParticleId> ids_;
  bool warned_since_solve_ = false;  ///< a non-contracting sweep was reported since the solve
  // The far field of the moments' change (far_field_interval_steps):
  detail::FarFieldFollower far_;  ///< the slow Sum's handle, the held far fields and forces
  std::uint64_t steps_since_solve_ = 0;
  bool warned_interval_ = false;  ///< L >= K was reported
};

}  // namespace mrfluid::magnetic
