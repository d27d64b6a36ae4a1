// Multiple time stepping with the near block's moments followed every step
// (magnetic/near_field_update.hpp), against a converged mutual solve (mutual_dipoles.hpp, CG to
// 1e-13) on the moved configuration:
//  - with every pair within reach, no other images and an applied field linear in x (so that its
//    gradient is the same everywhere), the Jacobi sweeps converge to that solve (forces and
//    moments), and a lone sphere gets alpha H(x) and mu0 G m exactly;
//  - with a short reach, the error falls from the held forces' to the fixed-moment
//    correction's (0 sweeps) and with each sweep;
//  - momentum: the added pair forces sum to zero;
//  - a checkpoint after a solve continues bit for bit;
//  - with the far field of the moments' change followed, the continued sweeps converge to the
//    system with the far pairs at the solve's positions (solved densely here), nearer the mutual
//    solve than without it; with far_motion, to the system with the far pairs moved to first
//    order, and the error left is of second order in the motion.
#include <doctest/doctest.h>
#include <mrfluid/core/serialization.hpp>
#include <mrfluid/integrate/forces.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/minimum_image_sum.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/near_field_update.hpp>
#include <mrfluid/magnetic/volume_averaged_dipole.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include "dipole_test_support.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {
using VA = VolumeAveragedDipole;
constexpr double kH0 = 3e4;  // applied field along z [A/m]

/// H(x) = H0 + G x with G symmetric and traceless (curl- and divergence-free) [A/m].
struct LinearField {
  Vec3 H(const Vec3& x) const { return Vec3(0, 0, kH0) + grad_H(x) * x; }
  Mat3 grad_H(const Vec3& /*x*/) const {
    Mat3 g;
    g << 1.0, 0.3, -0.2, 0.3, 1.0, 0.5, -0.2, 0.5, -2.0;
    return 2e8 * g;  // [A/m^2]: H changes by ~3% over a diameter
  }
};
using Update = NearFieldUpdate<LinearField, VA>;
using Solve = MutualDipoles<LinearField, LinearMagnetization, IsolatedSum<VA>>;

Solve converged() {
  return Solve{LinearField{}, LinearMagnetization{},
               MutualSolverParameters{.relative_tolerance = 1e-13, .warm_start = false}};
}

/// A chain of four spheres along z (gaps 0.3 a) beside a fifth one, at the solve; then moved:
/// the chain closes to touching distance and tilts, the fifth comes nearer.
Particles configuration(bool moved) {
  Particles p;
  const double pitch = moved ? 2.02 * kA : 2.3 * kA;
  const double tilt = moved ? 0.15 : 0.0;
  for (int k = 0; k < 4; ++k) add(p, Vec3(tilt * k * kA, 0, k * pitch));
  add(p, Vec3(moved ? 2.6 * kA : 3.0 * kA, 0.2 * kA, 1.1 * kA));
  return p;
}

double relative_rms(const std::vector<Vec3>& f, const std::vector<Vec3>& reference) {
  double e = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    e += (f[i] - reference[i]).squaredNorm();
    norm += reference[i].squaredNorm();
  }
  return std::sqrt(e / norm);
}

struct Applied {
  std::vector<Vec3> force, moment, correction, held_moment;
};

/// The forces a multiple-time-step run applies on the moved configuration: the solve's on the
/// first, held, plus the policy's correction.
Applied applied(const NearFieldUpdateParameters& parameters, Particles before = configuration(false),
                Particles after = configuration(true), const Domain& domain = kOpen) {
  Solve solve = converged();
  const Evaluation held = evaluate(solve, before);
  std::copy(held.moment.begin(), held.moment.end(), before.magnetic_moment().begin());
  Update update(parameters, LinearField{});
  FlagBuffer flags;
  std::vector<Vec3> f(before.size(), Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  update.compute_field(before, domain, StepContext{0.0, 1e-7, 0, &domain, &flags, true}, out);
  for (const Vec3& v : f) CHECK(v.norm() == 0.0);  // nothing added at a solve

  std::copy(held.moment.begin(), held.moment.end(), after.magnetic_moment().begin());
  update.compute_field(after, domain, StepContext{1e-7, 1e-7, 1, &domain, &flags, false}, out);
  Applied a;
  for (std::size_t i = 0; i < f.size(); ++i) a.force.push_back(held.force[i] + f[i]);
  a.moment.assign(update.updated_moments_A_m2().begin(), update.updated_moments_A_m2().end());
  a.correction = f;
  a.held_moment = held.moment;
  return a;
}
}  // namespace

TEST_CASE("near-field update: with every pair in reach the sweeps converge to the mutual solve") {
  Solve solve = converged();
  const Evaluation exact = evaluate(solve, configuration(true));
  const Evaluation held = evaluate(solve, configuration(false));
  const double held_error = relative_rms(held.force, exact.force);
  double previous = held_error;
  MESSAGE("held forces: RMS error " << held_error);
  for (const int sweeps : {0, 1, 2, 4, 8, 16}) {
    const Applied a = applied({.reach_gap_m = 1.0, .moment_sweeps = sweeps});
    const double error = relative_rms(a.force, exact.force);
    const double moment_error = relative_rms(a.moment, exact.moment);
    MESSAGE(sweeps << " sweeps: force error " << error << ", moment error " << moment_error);
    CHECK(error < previous);
    previous = error;
    // Momentum: the pair terms cancel, what is left is the applied field's force on the change
    // of the moments, mu0 G sum_i (m_i - m^0_i) (G the same everywhere).
    Vec3 total = Vec3::Zero(), moment_change = Vec3::Zero();
    double scale = 0.0;
    for (std::size_t i = 0; i < a.correction.size(); ++i) {
      total += a.correction[i];
      scale += a.correction[i].norm();
      moment_change += a.moment[i] - a.held_moment[i];
    }
    const Vec3 applied_part = kMu0 * (LinearField{}.grad_H(Vec3::Zero()) * moment_change);
    CHECK((total - applied_part).norm() <= 1e-12 * scale);
    if (sweeps == 16) {
      CHECK(error < 1e-4);
      CHECK(moment_error < 1e-4);
    }
  }
}

TEST_CASE("near-field update: a lone sphere moved in the gradient gets alpha H(x) and mu0 G m") {
  Particles before, after;
  add(before, Vec3(1e-6, -2e-6, 3e-6));
  add(after, Vec3(4e-6, 1e-6, -2e-6));
  const Applied a = applied({.reach_gap_m = kA, .moment_sweeps = 1}, before, after);
  const double alpha_1 = sphere_polarizability_m3(kA, 3000.0);
  const Vec3 m = alpha_1 * LinearField{}.H(after.position()[0]);
  const Vec3 f = kMu0 * (LinearField{}.grad_H(Vec3::Zero()) * m);
  CHECK((a.moment[0] - m).norm() <= 1e-12 * m.norm());
  CHECK((a.force[0] - f).norm() <= 1e-12 * f.norm());
}

TEST_CASE("near-field update: a sphere crossing a periodic face gets the field of where it is") {
  // The applied field is not periodic: across the x face at x = 0 = L, H jumps by G_xx L e_x.
  const Domain cell{Vec3(0, -1, -1), Vec3(40e-6, 1, 1), {true, false, false}};
  Particles before, after;
  add(before, Vec3(39.6e-6, 1e-6, 2e-6));
  add(after, Vec3(0.3e-6, 1.2e-6, 2e-6));  // moved by 0.7 um in +x, wrapped
  const Applied a = applied({.reach_gap_m = kA, .moment_sweeps = 1}, before, after, cell);
  const double alpha_1 = sphere_polarizability_m3(kA, 3000.0);
  const Vec3 m = alpha_1 * LinearField{}.H(after.position()[0]);
  const Vec3 f = kMu0 * (LinearField{}.grad_H(Vec3::Zero()) * m);
  CHECK((a.moment[0] - m).norm() <= 1e-12 * m.norm());
  CHECK((a.force[0] - f).norm() <= 1e-12 * f.norm());
  // Without the re-basing the moment would be alpha H(x^0 + 0.7 um e_x), 20% off here.
  const Vec3 unwrapped = alpha_1 * LinearField{}.H(before.position()[0] + Vec3(0.7e-6, 0.2e-6, 0));
  CHECK((unwrapped - m).norm() > 0.1 * m.norm());
}

TEST_CASE("near-field update: a short reach, sweeps against the held forces and 0 sweeps") {
  Solve solve = converged();
  const Evaluation exact = evaluate(solve, configuration(true));
  const Evaluation held = evaluate(solve, configuration(false));
  const double held_error = relative_rms(held.force, exact.force);
  // Reach 0.7 a: the chain's neighbours and the fifth sphere's nearest partner, not the rest
  // (whose field stays held). Each sweep cuts the near block's moment error by the Jacobi
  // factor (0.42 in the case above, from 8 to 16 sweeps), down to what the held far pairs leave.
  auto error = [&](int sweeps) {
    return relative_rms(applied({.reach_gap_m = 0.7 * kA, .moment_sweeps = sweeps}).force, exact.force);
  };
  const double fixed_moments = error(0), two_sweeps = error(2), converged_block = error(16);
  MESSAGE("held " << held_error << ", fixed moments " << fixed_moments << ", two sweeps " << two_sweeps
                  << ", 16 sweeps " << converged_block);
  CHECK(fixed_moments < held_error);
  CHECK(two_sweeps < 0.5 * fixed_moments);
  CHECK(converged_block < two_sweeps);
}

TEST_CASE("near-field update: a shorter moment reach converges to its own reduced system") {
  // Every pair in reach for the forces, only those within 0.2 a of surface gap at the solve (the
  // chain's three contacts-to-be) in the sweeps: the others' fields on the moments stay at the
  // solve's. 16 sweeps converge the block to the linear system
  //   m_i / alpha_i - sum_{j close} T(r_ij) m_j = m^0_i / alpha_i - sum_{j close} T(r^0_ij) m^0_j
  //                                               + G (x_i - x^0_i),
  // solved here by Gauss elimination with the point-dipole tensor (no pair overlaps).
  const Particles before = configuration(false), after = configuration(true);
  const Index n = before.size();
  const double moment_reach = 0.35 * kA;
  const Applied a = applied({.reach_gap_m = 1.0, .moment_sweeps = 16, .moment_reach_gap_m = moment_reach});
  auto close = [&](Index i, Index j) {
    return (before.position()[j] - before.position()[i]).norm() - 2 * kA < moment_reach;
  };
  std::vector<std::vector<double>> matrix(3 * n, std::vector<double>(3 * n, 0.0));
  std::vector<double> rhs(3 * n, 0.0);
  const Mat3 gradient = LinearField{}.grad_H(Vec3::Zero());
  int close_pairs = 0;
  for (Index i = 0; i < n; ++i) {
    const double alpha_i = sphere_polarizability_m3(kA, 3000.0);
    Vec3 b = a.held_moment[i] / alpha_i + gradient * (after.position()[i] - before.position()[i]);
    for (int q = 0; q < 3; ++q) matrix[3 * i + q][3 * i + q] = 1.0 / alpha_i;
    for (Index j = 0; j < n; ++j) {
      if (j == i || !close(i, j)) continue;
      close_pairs += i < j;
      b -= field_of(before.position()[i] - before.position()[j], a.held_moment[j]);
      for (int c = 0; c < 3; ++c) {
        const Vec3 column = field_of(after.position()[i] - after.position()[j], Vec3::Unit(c));
        for (int q = 0; q < 3; ++q) matrix[3 * i + q][3 * j + c] -= column[q];
      }
    }
    for (int q = 0; q < 3; ++q) rhs[3 * i + q] = b[q];
  }
  REQUIRE(close_pairs == 3);
  const std::vector<double> solution = gauss_solve(matrix, rhs);
  std::vector<Vec3> reduced(n);
  for (Index i = 0; i < n; ++i) reduced[i] = Vec3(solution[3 * i], solution[3 * i + 1], solution[3 * i + 2]);
  // 16 Jacobi sweeps at ~0.35 contraction each leave ~5e-8 (the full block above: 2e-7).
  CHECK(relative_rms(a.moment, reduced) < 1e-6);
  // Against the full system (every pair in the sweeps) the moments differ by much more.
  CHECK(relative_rms(applied({.reach_gap_m = 1.0, .moment_sweeps = 16}).moment, reduced) > 1e-4);

  // The forces follow every pair: better than a reach of the close pairs alone, short of the
  // full update; a moment reach beyond every gap is the full update bit for bit.
  Solve solve = converged();
  const Evaluation exact = evaluate(solve, after);
  const double split = relative_rms(a.force, exact.force);
  const double short_reach = relative_rms(applied({.reach_gap_m = moment_reach, .moment_sweeps = 16}).force, exact.force);
  const double full = relative_rms(applied({.reach_gap_m = 1.0, .moment_sweeps = 16}).force, exact.force);
  MESSAGE("force error: reach 0.35 a " << short_reach << ", moment reach 0.35 a " << split << ", full " << full);
  CHECK(split < short_reach);
  CHECK(full < split);
  const Applied all = applied({.reach_gap_m = 1.0, .moment_sweeps = 16, .moment_reach_gap_m = 1.0});
  const Applied full_update = applied({.reach_gap_m = 1.0, .moment_sweeps = 16});
  for (Index i = 0; i < n; ++i) CHECK(all.force[i] == full_update.force[i]);
}

TEST_CASE("near-field update: continued sweeps converge the near block over the steps") {
  // Every pair in reach, the moved configuration held for 8 steps at 2 sweeps each: continued
  // from step to step the sweeps reach the mutual solve, as 16 sweeps in one step do; started
  // from the solve's moments every step they stay at the error of 2 sweeps.
  Solve solve = converged();
  const Evaluation exact = evaluate(solve, configuration(true));
  auto moment_error = [&](bool carry_on) {
    Particles before = configuration(false), after = configuration(true);
    const Evaluation held = evaluate(solve, before);
    std::copy(held.moment.begin(), held.moment.end(), before.magnetic_moment().begin());
    std::copy(held.moment.begin(), held.moment.end(), after.magnetic_moment().begin());
    Update update({.reach_gap_m = 1.0, .moment_sweeps = 2, .continue_sweeps = carry_on}, LinearField{});
    FlagBuffer flags;
    std::vector<Vec3> f(before.size(), Vec3::Zero()), t = f, m = f;
    FieldOutput out{f, t, m, 0.0};
    update.compute_field(before, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out);
    std::vector<double> errors;
    for (int step = 1; step <= 8; ++step) {
      update.compute_field(after, kOpen, StepContext{1e-7 * step, 1e-7, static_cast<std::uint64_t>(step), &kOpen, &flags, false}, out);
      const std::vector<Vec3> moments(update.updated_moments_A_m2().begin(), update.updated_moments_A_m2().end());
      errors.push_back(relative_rms(moments, exact.moment));
    }
    CHECK(flags.size() == 0);
    return errors;
  };
  const std::vector<double> continued = moment_error(true), restarted = moment_error(false);
  MESSAGE("continued: " << continued.front() << " -> " << continued.back() << "; restarted: " << restarted.back());
  CHECK(continued.front() == restarted.front());
  CHECK(restarted.back() == restarted.front());
  CHECK(continued.back() < 1e-4);
  CHECK(continued.back() < 0.01 * restarted.back());
}

namespace {
/// Six spheres in uniform motion, x(s) = x(0) + s v: a chain of four closing along z and tilting,
/// a fifth beside it coming nearer, a sixth further out passing by [s in units of the motion].
Particles moving(double s) {
  Particles p;
  for (int k = 0; k < 4; ++k) add(p, Vec3(0.15 * s * k * kA, 0, k * (2.3 - 0.1 * s) * kA));
  add(p, Vec3((3.0 - 0.2 * s) * kA, 0.2 * kA, 1.1 * kA));
  add(p, Vec3(-5.0 * kA, (1.0 + 0.4 * s) * kA, (4.0 - 0.3 * s) * kA));
  return p;
}

/// Solves at s = 0 and s = h, then the step at s = 1.5 h with the slow forces held (f = 0) or
/// extrapolated (f = 0.5) and the policy told so: the RMS error of the applied forces against a
/// converged solve there.
double lag_error(double h, double fraction, const NearFieldUpdateParameters& parameters) {
  Solve solve = converged();
  Update update(parameters, LinearField{});
  FlagBuffer flags;
  std::vector<Evaluation> solves;
  for (const double s : {0.0, h}) {
    Particles p = moving(s);
    solves.push_back(evaluate(solve, p));
    std::copy(solves.back().moment.begin(), solves.back().moment.end(), p.magnetic_moment().begin());
    std::vector<Vec3> f(p.size(), Vec3::Zero()), t = f, m = f;
    FieldOutput out{f, t, m, 0.0};
    update.compute_field(p, kOpen, StepContext{s, 1e-7, 0, &kOpen, &flags, true}, out);
  }
  Particles now = moving(1.5 * h);
  std::copy(solves[1].moment.begin(), solves[1].moment.end(), now.magnetic_moment().begin());
  std::vector<Vec3> f(now.size(), Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  update.compute_field(now, kOpen, StepContext{1.5 * h, 1e-7, 1, &kOpen, &flags, false, fraction}, out);
  std::vector<Vec3> applied(now.size());
  for (std::size_t i = 0; i < applied.size(); ++i) {
    applied[i] = solves[1].force[i] + fraction * (solves[1].force[i] - solves[0].force[i]) + f[i];
  }
  return relative_rms(applied, evaluate(solve, moving(1.5 * h)).force);
}
}  // namespace

TEST_CASE("near-field update: with the slow forces extrapolated, the far pairs' lag is of second order") {
  // Reach 0.7 a: the chain's neighbours are near; its second neighbours, the fifth and the sixth
  // sphere are far, and held they lag by O(h). Extrapolated from the last two solves (the rest
  // field and the far forces on the line through them, the near pairs and the applied field's
  // share taken out and followed as before) the lag is O(h^2): halving h quarters it.
  const NearFieldUpdateParameters parameters{.reach_gap_m = 0.7 * kA, .moment_sweeps = 16};
  const double held = lag_error(0.2, 0.0, parameters), held_half = lag_error(0.1, 0.0, parameters);
  const double extrapolated = lag_error(0.2, 0.5, parameters), extrapolated_half = lag_error(0.1, 0.5, parameters);
  MESSAGE("held " << held << " -> " << held_half << "; extrapolated " << extrapolated << " -> " << extrapolated_half);
  CHECK(extrapolated < 0.3 * held);
  CHECK(held / held_half == doctest::Approx(2.0).epsilon(0.2));
  CHECK(extrapolated / extrapolated_half == doctest::Approx(4.0).epsilon(0.25));
  // Every pair in reach: nothing is extrapolated but what the policy takes out again, so f
  // changes nothing but rounding.
  const NearFieldUpdateParameters all{.reach_gap_m = 1.0, .moment_sweeps = 16};
  CHECK(lag_error(0.2, 0.5, all) == doctest::Approx(lag_error(0.2, 0.0, all)).epsilon(1e-6));
}

TEST_CASE("near-field update: a checkpoint taken after a solve continues bit for bit") {
  Particles before = configuration(false);
  Solve solve = converged();
  const Evaluation held = evaluate(solve, before);
  std::copy(held.moment.begin(), held.moment.end(), before.magnetic_moment().begin());
  // A moment reach shorter than the reach: the split of the pairs is in the checkpoint too.
  const NearFieldUpdateParameters parameters{.reach_gap_m = 0.7 * kA, .moment_sweeps = 3, .moment_reach_gap_m = 0.35 * kA};
  Update original(parameters, LinearField{});
  FlagBuffer flags;
  std::vector<Vec3> f(before.size(), Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  original.compute_field(before, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out);
  OutArchive archive;
  original.save(archive);
  Update restored(parameters, LinearField{});
  InArchive in(archive.bytes());
  restored.load(in);
  CHECK(in.at_end());
  Particles after = configuration(true);
  std::copy(held.moment.begin(), held.moment.end(), after.magnetic_moment().begin());
  const StepContext next{1e-7, 1e-7, 1, &kOpen, &flags, false};
  std::vector<Vec3> f1(after.size(), Vec3::Zero()), f2 = f1;
  FieldOutput out1{f1, t, m, 0.0}, out2{f2, t, m, 0.0};
  original.compute_field(after, kOpen, next, out1);
  restored.compute_field(after, kOpen, next, out2);
  CHECK(original.near_pairs().size() == restored.near_pairs().size());
  for (std::size_t i = 0; i < f1.size(); ++i) CHECK(f1[i] == f2[i]);
  CHECK(out1.stored_energy_J == out2.stored_energy_J);
}

namespace {
/// The moved configuration held for `steps` steps after a solve on the first one, reach 0.7 a
/// (the chain's neighbours near, the rest far), 2 continued sweeps per step, the far field of the
/// moments' change every `interval` steps (0: off) from `solve`'s G (follow_slow, as a
/// Simulation calls it); the updated moments after each step.
std::vector<std::vector<Vec3>> far_run(Solve& solve, int interval, int steps, Update* saved = nullptr, int save_after = -1) {
  Particles before = configuration(false), after = configuration(true);
  const Evaluation held = evaluate(solve, before);
  std::copy(held.moment.begin(), held.moment.end(), before.magnetic_moment().begin());
  std::copy(held.moment.begin(), held.moment.end(), after.magnetic_moment().begin());
  Update update({.reach_gap_m = 0.7 * kA, .moment_sweeps = 2, .far_field_interval_steps = interval}, LinearField{});
  FlagBuffer flags;
  std::vector<Vec3> f(before.size(), Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  update.follow_slow(solve);
  update.compute_field(before, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out);
  std::vector<std::vector<Vec3>> moments;
  for (int step = 1; step <= steps; ++step) {
    update.follow_slow(solve);
    update.compute_field(after, kOpen, StepContext{1e-7 * step, 1e-7, static_cast<std::uint64_t>(step), &kOpen, &flags, false}, out);
    moments.emplace_back(update.updated_moments_A_m2().begin(), update.updated_moments_A_m2().end());
    if (step == save_after && saved != nullptr) {
      OutArchive archive;
      update.save(archive);
      InArchive in(archive.bytes());
      saved->load(in);
      CHECK(in.at_end());
    }
  }
  CHECK(flags.size() == 0);
  return moments;
}

/// The moments m of the dense system a m = b, per particle.
std::vector<Vec3> solved_moments(const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd m = a.partialPivLu().solve(b);
  std::vector<Vec3> moments(static_cast<std::size_t>(m.size() / 3));
  for (std::size_t i = 0; i < moments.size(); ++i) moments[i] = m.segment<3>(static_cast<Eigen::Index>(3 * i));
  return moments;
}

/// The system the far-field update converges to, solved densely: with G^0 the isolated
/// interaction matrix at the solve's positions, N^0 and N the near pairs' blocks at the solve's
/// and the current separations,  (1/alpha - G^0 + N^0 - N) m = H_ext(x).
std::vector<Vec3> far_fixed_point() {
  const Particles before = configuration(false), after = configuration(true);
  const Index n = before.size();
  const double alpha = sphere_polarizability_m3(kA, 3000.0);
  Eigen::MatrixXd g0;
  IsolatedSum<VA>{}.assemble(before, kOpen, g0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(3 * n, 3 * n) / alpha - g0;
  Eigen::VectorXd b(3 * n);
  auto block = [](const Particles& p, Index i, Index j) {
    const Vec3 d = p.position()[j] - p.position()[i];
    return VA{}.coupling(d.norm(), kA, kA).tensor(d / d.norm());
  };
  for (Index i = 0; i < n; ++i) {
    b.segment<3>(static_cast<Eigen::Index>(3 * i)) = LinearField{}.H(after.position()[i]);
    for (Index j = 0; j < n; ++j) {
      if (j == i || !((before.position()[j] - before.position()[i]).norm() - 2 * kA < 0.7 * kA)) continue;
      a.block<3, 3>(static_cast<Eigen::Index>(3 * i), static_cast<Eigen::Index>(3 * j)) += block(before, i, j) - block(after, i, j);
    }
  }
  return solved_moments(a, b);
}
}  // namespace

TEST_CASE("near-field update: the far field of the moments' change converges the far pairs' share") {
  Solve solve = converged();
  const Evaluation exact = evaluate(solve, configuration(true));
  const std::vector<Vec3> fixed_point = far_fixed_point();
  const auto off = far_run(solve, 0, 40), every = far_run(solve, 1, 40), third = far_run(solve, 3, 120);
  const double off_error = relative_rms(off.back(), exact.moment);
  const double far_error = relative_rms(every.back(), exact.moment);
  MESSAGE("moment error against the mutual solve: far field off " << off_error << ", every step " << far_error
                                                                   << "; every step against its fixed point "
                                                                   << relative_rms(every.back(), fixed_point));
  // With it on, every step or every third, the sweeps converge to the dense solution of the
  // system above (40 and 120 steps: the error falls by ~10x per 10 steps here).
  CHECK(relative_rms(every.back(), fixed_point) < 1e-10);
  CHECK(relative_rms(third.back(), fixed_point) < 1e-10);
  // Off, they converge to the solve's far field: the error against the mutual solve is that of
  // the far pairs' lag. With the far field followed, what is left is the far pairs' motion since
  // the solve, which in this configuration is most of it (the fifth sphere closes by 0.4 a, the
  // chain's second neighbours by 0.56 a): 0.022 against 0.028.
  CHECK(far_error < 0.85 * off_error);
  // The first step after a solve starts from the solve's moments: no change, no far field yet.
  CHECK(every.front() == off.front());

  SUBCASE("a checkpoint taken between products continues bit for bit") {
    Update restored({.reach_gap_m = 0.7 * kA, .moment_sweeps = 2, .far_field_interval_steps = 3}, LinearField{});
    const auto original = far_run(solve, 3, 10, &restored, 4);
    Particles after = configuration(true);
    const Evaluation held = evaluate(solve, configuration(false));
    std::copy(held.moment.begin(), held.moment.end(), after.magnetic_moment().begin());
    FlagBuffer flags;
    std::vector<Vec3> f(after.size(), Vec3::Zero()), t = f, m = f;
    FieldOutput out{f, t, m, 0.0};
    for (int step = 5; step <= 10; ++step) {
      restored.follow_slow(solve);
      restored.compute_field(after, kOpen, StepContext{1e-7 * step, 1e-7, static_cast<std::uint64_t>(step), &kOpen, &flags, false}, out);
    }
    const std::vector<Vec3> continued(restored.updated_moments_A_m2().begin(), restored.updated_moments_A_m2().end());
    CHECK(continued == original.back());
  }

  SUBCASE("without the slow MutualDipoles followed it is refused, with the parameter's name") {
    Update update({.reach_gap_m = 0.7 * kA, .far_field_interval_steps = 4}, LinearField{});
    Particles p = configuration(false);
    FlagBuffer flags;
    std::vector<Vec3> f(p.size(), Vec3::Zero()), t = f, m = f;
    FieldOutput out{f, t, m, 0.0};
    CHECK_THROWS_WITH_AS(update.compute_field(p, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out),
                         doctest::Contains("NearFieldUpdateParameters::far_field_interval_steps = 4"), InvalidArgument);
  }
}

namespace {
/// configuration(false) moved a fraction `fraction` of the way to configuration(true).
Particles part_moved(double fraction) {
  Particles p = configuration(false);
  const Particles end = configuration(true);
  for (Index i = 0; i < p.size(); ++i) p.position()[i] += fraction * (end.position()[i] - p.position()[i]);
  return p;
}

/// Solves at configuration(false), then runs `update` for `steps` steps at `after` (the solve's
/// moments in it), handing it the solve's MutualDipoles before each evaluation, and calls
/// each_step(update) after each step.
template <class EachStep>
void run_after_solve(Solve& solve, Update& update, Particles after, int steps, EachStep&& each_step) {
  Particles before = configuration(false);
  const Evaluation held = evaluate(solve, before);
  std::copy(held.moment.begin(), held.moment.end(), before.magnetic_moment().begin());
  std::copy(held.moment.begin(), held.moment.end(), after.magnetic_moment().begin());
  FlagBuffer flags;
  std::vector<Vec3> f(before.size(), Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  update.follow_slow(solve);
  update.compute_field(before, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out);
  for (int step = 1; step <= steps; ++step) {
    update.follow_slow(solve);
    update.compute_field(after, kOpen, StepContext{1e-7 * step, 1e-7, static_cast<std::uint64_t>(step), &kOpen, &flags, false}, out);
    each_step(update);
  }
  CHECK(flags.size() == 0);
}

/// The moments after `steps` steps at `after`, the far field every step, with or without far_motion.
std::vector<Vec3> motion_run(Solve& solve, const Particles& after, bool far_motion, int steps) {
  Update update({.reach_gap_m = 0.7 * kA, .moment_sweeps = 2, .far_field_interval_steps = 1, .far_motion = far_motion},
                LinearField{});
  run_after_solve(solve, update, after, steps, [](const Update&) {});
  return {update.updated_moments_A_m2().begin(), update.updated_moments_A_m2().end()};
}

/// far_fixed_point's system with the far pairs' first-order motion added, the tensor's change
/// taken here by central differences: (1/alpha - G^0 - M + N^0 - N) m = H_ext(x), M_ij =
/// [T(r^0 + h dr) - T(r^0 - h dr)] / (2 h) for the far pairs, dr = r - r^0 (h = 1e-4).
std::vector<Vec3> motion_fixed_point(const Particles& after) {
  const Particles before = configuration(false);
  const Index n = before.size();
  const double alpha = sphere_polarizability_m3(kA, 3000.0);
  Eigen::MatrixXd g0;
  IsolatedSum<VA>{}.assemble(before, kOpen, g0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(3 * n, 3 * n) / alpha - g0;
  Eigen::VectorXd b(3 * n);
  auto tensor = [](const Vec3& d) { return VA{}.coupling(d.norm(), kA, kA).tensor(d / d.norm()); };
  for (Index i = 0; i < n; ++i) {
    b.segment<3>(static_cast<Eigen::Index>(3 * i)) = LinearField{}.H(after.position()[i]);
    for (Index j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vec3 d0 = before.position()[j] - before.position()[i], d = after.position()[j] - after.position()[i];
      auto block = a.block<3, 3>(static_cast<Eigen::Index>(3 * i), static_cast<Eigen::Index>(3 * j));
      if (d0.norm() - 2 * kA < 0.7 * kA) {
        block += tensor(d0) - tensor(d);
      } else {
        const double h = 1e-4;
        block -= (tensor(d0 + h * (d - d0)) - tensor(d0 - h * (d - d0))) / (2 * h);
      }
    }
  }
  return solved_moments(a, b);
}
}  // namespace

TEST_CASE("near-field update: far_motion follows the far pairs' motion to first order") {
  Solve solve = converged();
  // The continued sweeps converge to the system with the far pairs' tensors moved to first order.
  const Particles moved = configuration(true);
  const std::vector<Vec3> with_motion = motion_run(solve, moved, true, 40);
  CHECK(relative_rms(with_motion, motion_fixed_point(moved)) < 1e-8);
  // Against the mutual solve on the moved configuration, the error left is of second order in
  // the motion (the far pairs' curvature); without far_motion it is of first order. The whole
  // move closes the fifth sphere by 0.4 a: there the far pairs' motion is most of the error
  // (far_field test above), and far_motion takes it to a fraction.
  double error[2][3];
  const double fractions[3] = {1.0, 0.5, 0.25};
  for (int k = 0; k < 3; ++k) {
    const Particles p = part_moved(fractions[k]);
    const Evaluation exact = evaluate(solve, p);
    for (const bool far_motion : {false, true}) error[far_motion][k] = relative_rms(motion_run(solve, p, far_motion, 40), exact.moment);
  }
  MESSAGE("moment error at 1, 1/2, 1/4 of the move: without far_motion " << error[0][0] << ", " << error[0][1] << ", "
                                                                           << error[0][2] << "; with it " << error[1][0]
                                                                           << ", " << error[1][1] << ", " << error[1][2]);
  CHECK(error[1][0] < 0.4 * error[0][0]);
  for (int k = 1; k < 3; ++k) {
    CHECK(error[0][k - 1] / error[0][k] == doctest::Approx(2.0).epsilon(0.25));  // first order
    CHECK(error[1][k - 1] / error[1][k] == doctest::Approx(4.0).epsilon(0.25));  // second order
  }

  SUBCASE("it needs the far field and a Sum with add_motion_field") {
    CHECK_THROWS_WITH_AS(Update({.reach_gap_m = 0.7 * kA, .far_motion = true}, LinearField{}),
                         doctest::Contains("NearFieldUpdateParameters::far_motion = true"), InvalidArgument);
    using NoMotion = MutualDipoles<LinearField, LinearMagnetization, MinimumImageSum<VA>>;
    NoMotion slow{LinearField{}, LinearMagnetization{}, MutualSolverParameters{}, MinimumImageSum<VA>{{.cutoff_m = 1.0}}};
    Update update({.reach_gap_m = 0.7 * kA, .far_field_interval_steps = 1, .far_motion = true}, LinearField{});
    Particles p = configuration(false);
    FlagBuffer flags;
    std::vector<Vec3> f(p.size(), Vec3::Zero()), t = f, m = f;
    FieldOutput out{f, t, m, 0.0};
    update.follow_slow(slow);
    CHECK_THROWS_WITH_AS(update.compute_field(p, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out),
                         doctest::Contains("add_motion_field"), InvalidArgument);
  }
}

namespace {
/// As far_run, every step, with or without the far forces: the last step's added forces and the
/// updated moments of the last two steps (the product's moments are the step before's).
struct FarForceRun {
  std::vector<Vec3> correction, moment, previous_moment;
};
FarForceRun far_force_run(Solve& solve, bool far_forces, int steps) {
  Update update({.reach_gap_m = 0.7 * kA, .moment_sweeps = 2, .far_field_interval_steps = 1, .far_forces = far_forces},
                LinearField{});
  FarForceRun run;
  run_after_solve(solve, update, configuration(true), steps, [&](const Update& u) {
    run.previous_moment = run.moment;
    run.moment.assign(u.updated_moments_A_m2().begin(), u.updated_moments_A_m2().end());
  });
  run.correction.assign(update.last_correction_N().begin(), update.last_correction_N().end());
  return run;
}
}  // namespace

TEST_CASE("near-field update: the far forces follow the moments' change (far_forces)") {
  // The added forces, rebuilt here from their definition with the isolated sum's own force pass
  // and the kernel: each near pair's change at its current separation, the applied field's on
  // the moment's change, and with far_forces the far pairs' change for the product's moments m'
  // (the step before's) at the solve's positions,
  //   F_sum(m', x^0) - F_sum(m^0, x^0) - sum_near [F_ij(m', r^0) - F_ij(m^0, r^0)].
  Solve solve = converged();
  const Particles before = configuration(false), after = configuration(true);
  const Evaluation held = evaluate(solve, before);
  const Index n = before.size();
  FlagBuffer flags;
  const StepContext ctx{0.0, 1e-7, 0, &kOpen, &flags};
  auto pair_force = [](const Particles& p, Index i, Index j, const std::vector<Vec3>& m) {
    const Vec3 d = p.position()[j] - p.position()[i];
    const double r = d.norm();
    return VA{}.coupling(r, kA, kA).force_on_i(d / r, r, m[i], m[j]);
  };
  auto near = [&](Index i, Index j) { return (before.position()[j] - before.position()[i]).norm() - 2 * kA < 0.7 * kA; };
  auto sum_forces = [&](const std::vector<Vec3>& m) {
    IsolatedSum<VA> sum;
    sum.prepare(before, kOpen, ctx);
    std::vector<Vec3> f(n, Vec3::Zero());
    static_cast<void>(sum.add_forces(before, kOpen, m, f, ctx));
    return f;
  };
  const Mat3 gradient = LinearField{}.grad_H(Vec3::Zero());
  double largest_far = 0.0;
  for (const bool far_forces : {false, true}) {
    CAPTURE(far_forces);
    const FarForceRun run = far_force_run(solve, far_forces, 6);
    std::vector<Vec3> expected(n, Vec3::Zero());
    for (Index i = 0; i < n; ++i) expected[i] = constants::mu0 * gradient * (run.moment[i] - held.moment[i]);
    const std::vector<Vec3> now = sum_forces(run.previous_moment), then = sum_forces(held.moment);
    for (Index i = 0; i < n; ++i) {
      if (!far_forces) continue;
      expected[i] += now[i] - then[i];
      largest_far = std::max(largest_far, (now[i] - then[i]).norm());
    }
    for (Index i = 0; i < n; ++i) {
      for (Index j = i + 1; j < n; ++j) {
        if (!near(i, j)) continue;
        Vec3 change = pair_force(after, i, j, run.moment) - pair_force(before, i, j, held.moment);
        if (far_forces) change -= pair_force(before, i, j, run.previous_moment) - pair_force(before, i, j, held.moment);
        expected[i] += change;
        expected[j] -= change;
      }
    }
    double scale = 0.0;
    Vec3 total = Vec3::Zero();
    for (Index i = 0; i < n; ++i) {
      scale = std::max(scale, held.force[i].norm());
      total += run.correction[i] - constants::mu0 * gradient * (run.moment[i] - held.moment[i]);
    }
    for (Index i = 0; i < n; ++i) CHECK((run.correction[i] - expected[i]).norm() <= 1e-10 * scale);
    CHECK(total.norm() <= 1e-12 * scale);  // the pair terms conserve momentum
  }
  // The far part is not negligible here (so the check above tests it).
  CHECK(largest_far > 1e-4 * std::abs(held.force[0].norm()));
  CHECK_FALSE(flags.has_error());
}

TEST_CASE("near-field update: a Simulation hands it the slow MutualDipoles that comes before it") {
  // K = 5 with the slow forces extrapolated, 12 steps of the free chain: the far field changes
  // the moments (L = 1 against L = 0); with the update before the MutualDipoles in the force set
  // nothing is followed and L > 0 is refused; L at or above K warns.
  const SimulationOptions options{.time_step_s = 1e-8, .slow_interval_steps = 5, .extrapolate_slow_forces = true};
  auto moments_after = [&](int interval) {
    using Physics = Forces<Slow<Solve>, Update>;
    Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
        configuration(false), kOpen,
        Physics{Slow<Solve>{converged()}, Update({.reach_gap_m = 0.7 * kA, .far_field_interval_steps = interval}, LinearField{})},
        options};
    sim.run(12);
    const auto m = sim.forces().get<1>().updated_moments_A_m2();
    return std::vector<Vec3>(m.begin(), m.end());
  };
  const std::vector<Vec3> off = moments_after(0), on = moments_after(1);
  const double difference = relative_rms(on, off);
  MESSAGE("moments with and without the far field after 12 steps: relative RMS difference " << difference);
  CHECK(difference > 1e-9);
  CHECK(difference < 1e-2);
  using Reversed = Forces<Update, Slow<Solve>>;
  auto reversed = [&] {
    Simulation<VelocityVerlet, neighbour::AllPairs, Reversed> sim{
        configuration(false), kOpen,
        Reversed{Update({.reach_gap_m = 0.7 * kA, .far_field_interval_steps = 1}, LinearField{}), Slow<Solve>{converged()}},
        options};
    sim.run(2);
  };
  CHECK_THROWS_WITH_AS(reversed(), doctest::Contains("far_field_interval_steps"), InvalidArgument);
  // L = 8 at K = 5: no product falls between the solves; the first solve after one warns, once.
  std::vector<std::string> warnings;
  SimulationOptions warned = options;
  warned.warnings = [&](const Warning& w) { warnings.push_back(w.message); };
  using Physics = Forces<Slow<Solve>, Update>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      configuration(false), kOpen,
      Physics{Slow<Solve>{converged()}, Update({.reach_gap_m = 0.7 * kA, .far_field_interval_steps = 8}, LinearField{})},
      warned};
  sim.run(12);
  REQUIRE(warnings.size() == 1);  // at the solve of step 5, not again at step 10
  CHECK(warnings[0].find("far_field_interval_steps is not below the steps between solves") != std::string::npos);
}

TEST_CASE("near-field update: point dipoles in deep overlap, where the sweeps diverge") {
  // Two point dipoles along the field, recorded 1.2 a apart, then 1.1 a: alpha T_zz = 2 beta
  // (a / r)^3 = 1.5 > 1, so Jacobi on the pair diverges (the mutual system has no positive
  // solution there). The update keeps the first sweep, refuses the growing ones and warns once;
  // everything stays finite.
  Particles p;
  add(p, Vec3(0, 0, 0));
  add(p, Vec3(0, 0, 1.2 * kA));
  const double alpha_1 = sphere_polarizability_m3(kA, 3000.0);
  for (Index i = 0; i < 2; ++i) p.magnetic_moment()[i] = alpha_1 * LinearField{}.H(p.position()[i]);
  NearFieldUpdate<LinearField, PointDipole> update({.reach_gap_m = kA, .moment_sweeps = 8}, LinearField{});
  FlagBuffer flags;
  std::vector<Vec3> f(2, Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  update.compute_field(p, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out);
  REQUIRE(flags.size() == 0);
  p.position()[1].z() = 1.1 * kA;
  for (int step = 1; step <= 3; ++step) {
    update.compute_field(p, kOpen, StepContext{1e-7 * step, 1e-7, static_cast<std::uint64_t>(step), &kOpen, &flags, false}, out);
  }
  REQUIRE(flags.size() == 1);  // once per solve interval
  CHECK(std::string(flags[0].cause).find("not contracting") != std::string::npos);
  CHECK(flags[0].value == 2.0);  // the second sweep changed the moments more than the first
  // The first sweep only: m = m^0 + alpha (T(1.1 a) - T(1.2 a)) m^0, within 1.5x of m^0 (the
  // change of alpha T_zz is 1.50 - 1.16 = 0.34); not the 1.5^8-fold growth of eight sweeps.
  for (Index i = 0; i < 2; ++i) {
    CHECK(std::isfinite(f[i].norm()));
    CHECK(update.updated_moments_A_m2()[i].norm() < 1.5 * p.magnetic_moment()[i].norm());
  }
}

TEST_CASE("near-field update: reach 0 has no pairs; with 0 sweeps the held forces stay exactly") {
  // The moved chain of the cases above: every pair within 0.7 a at the solve, none kept.
  const Applied off = applied({.reach_gap_m = 0.0, .moment_sweeps = 0});
  for (const Vec3& df : off.correction) CHECK(df.norm() == 0.0);
  // With sweeps, each sphere follows the applied field alone: m = m0 + alpha G dx, and the force
  // added is mu0 (G m - G m0) (G uniform here).
  const Applied single = applied({.reach_gap_m = 0.0, .moment_sweeps = 2});
  const Particles before = configuration(false), after = configuration(true);
  const Mat3 G = LinearField{}.grad_H(Vec3::Zero());
  for (Index i = 0; i < after.size(); ++i) {
    const double alpha = sphere_polarizability_m3(kA, 3000.0);
    const Vec3 m = single.held_moment[i] + alpha * (G * (after.position()[i] - before.position()[i]));
    CHECK((single.moment[i] - m).norm() <= 1e-12 * m.norm());
    const Vec3 df = kMu0 * (G * (m - single.held_moment[i]));
    CHECK((single.correction[i] - df).norm() <= 1e-12 * df.norm());
  }
}

TEST_CASE("near-field update: at zero field it finds no pairs and adds nothing") {
  // A scene without an applied field (the shear scene's 0 T control): zero moments and zero
  // gradients at the solve, so every update is zero and the pair search is skipped.
  struct ZeroField {
    Vec3 H(const Vec3& /*x*/) const { return Vec3::Zero(); }
    Mat3 grad_H(const Vec3& /*x*/) const { return Mat3::Zero(); }
  };
  Particles before = configuration(false), after = configuration(true);
  NearFieldUpdate<ZeroField, VA> update({.reach_gap_m = kA, .moment_sweeps = 4}, ZeroField{});
  FlagBuffer flags;
  std::vector<Vec3> f(before.size(), Vec3::Zero()), t = f, m = f;
  FieldOutput out{f, t, m, 0.0};
  update.compute_field(before, kOpen, StepContext{0.0, 1e-7, 0, &kOpen, &flags, true}, out);
  CHECK(update.near_pairs().empty());
  update.compute_field(after, kOpen, StepContext{1e-7, 1e-7, 1, &kOpen, &flags, false}, out);
  for (const Vec3& df : update.last_correction_N()) CHECK(df.norm() == 0.0);
  for (const Vec3& fi : f) CHECK(fi.norm() == 0.0);
  CHECK(flags.size() == 0);
}

TEST_CASE("near-field update: parameters are checked") {
  CHECK_THROWS_WITH_AS(Update({.reach_gap_m = -1e-6}, LinearField{}),
                       doctest::Contains("NearFieldUpdateParameters::reach_gap_m"), InvalidArgument);
  CHECK_THROWS_WITH_AS(Update({.reach_gap_m = std::nan("")}, LinearField{}),
                       doctest::Contains(">= 0"), InvalidArgument);
  CHECK_THROWS_WITH_AS(Update({.reach_gap_m = 1e-6, .moment_sweeps = 17}, LinearField{}),
                       doctest::Contains("[0, 16]"), InvalidArgument);
  CHECK_THROWS_WITH_AS(Update({.reach_gap_m = 1e-6, .moment_reach_gap_m = 2e-6}, LinearField{}),
                       doctest::Contains("NearFieldUpdateParameters::moment_reach_gap_m"), InvalidArgument);
  CHECK_THROWS_WITH_AS(Update({.reach_gap_m = 1e-6, .moment_reach_gap_m = std::nan("")}, LinearField{}),
                       doctest::Contains("[0, reach_gap_m = 1e-06]"), InvalidArgument);
  CHECK_THROWS_WITH_AS(Update({.reach_gap_m = 1e-6, .far_field_interval_steps = -1}, LinearField{}),
                       doctest::Contains("NearFieldUpdateParameters::far_field_interval_steps = -1"), InvalidArgument);
}
