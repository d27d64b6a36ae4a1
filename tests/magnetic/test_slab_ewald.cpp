// Magnetics II part 2: the 2D-periodic dipole sums. The slab Ewald sum against the square-lattice
// sum 4 zeta(3/2) beta(3/2) (both computed here by Euler-Maclaurin), against explicit image sums
// with the continuum tail at growing R_c, its gradient against finite differences, its table
// against the direct sum, the force-energy identity with re-solved moments, continuity across the
// periodic faces, and the minimum-image and image sums' own definitions.
#include "dipole_test_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/image_sum.hpp>
#include <mrfluid/magnetic/linear_magnetization.hpp>
#include <mrfluid/magnetic/minimum_image_sum.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/slab_ewald.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/slab_ewald_table.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using namespace mrfluid::magnetic::test_support;

namespace {
/// Purely relative comparison (doctest's Approx adds an absolute scale of 1).
doctest::Approx rel(double value, double epsilon) {
  return doctest::Approx(value).epsilon(epsilon).scale(0.0);
}
constexpr double kL = 1e-4;  // the paper's cell [m]
const Domain kSlab{Vec3::Zero(), Vec3::Constant(kL), {true, true, false}};

/// Hurwitz zeta(s, q) by Euler-Maclaurin (s > 1, q > 0): 40 terms, then the integral, the half
/// term and three Bernoulli corrections.
double hurwitz_zeta(double s, double q) {
  const int n_terms = 40;
  double sum = 0.0;
  for (int n = 0; n < n_terms; ++n) sum += std::pow(n + q, -s);
  const double x = n_terms + q;
  sum += std::pow(x, 1.0 - s) / (s - 1.0) + 0.5 * std::pow(x, -s);
  // B2/2! s x^(-s-1) + B4/4! s(s+1)(s+2) x^(-s-3) + B6/6! s...(s+4) x^(-s-5)
  sum += (1.0 / 12.0) * s * std::pow(x, -s - 1.0);
  sum -= (1.0 / 720.0) * s * (s + 1) * (s + 2) * std::pow(x, -s - 3.0);
  sum += (1.0 / 30240.0) * s * (s + 1) * (s + 2) * (s + 3) * (s + 4) * std::pow(x, -s - 5.0);
  return sum;
}
/// S = sum' |n|^-3 over Z^2 = 4 zeta(3/2) beta(3/2), beta(s) = 4^-s (zeta(s,1/4) - zeta(s,3/4)).
double square_lattice_sum() {
  const double zeta = hurwitz_zeta(1.5, 1.0);
  const double beta = std::pow(4.0, -1.5) * (hurwitz_zeta(1.5, 0.25) - hurwitz_zeta(1.5, 0.75));
  return 4.0 * zeta * beta;
}

Particles slab_particles(Index n, unsigned seed, double height = kL) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  while (p.size() < n) {
    const Vec3 x(kL * u(rng), kL * u(rng), kA + (height - 2 * kA) * u(rng));
    bool free = true;
    for (Index j = 0; j < p.size() && free; ++j) {
      free = kSlab.minimum_image(p.position()[j] - x).norm() > 2.2 * kA;
    }
    if (free) add(p, x);
  }
  return p;
}

template <class Sum>
Eigen::MatrixXd assembled(Sum& sum, const Particles& p, const Domain& d = kSlab) {
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &d, &flags};
  sum.prepare(p, d, ctx);
  Eigen::MatrixXd g;
  sum.assemble(p, d, g);
  REQUIRE_FALSE(flags.has_error());
  return g;
}

SlabEwaldSum<PointDipole> direct_ewald() {
  SlabEwaldParameters p;
  p.table_cells_per_period = 0;
  return SlabEwaldSum<PointDipole>(p);
}
}  // namespace

TEST_CASE(
    "Square lattice: the field at a site of equal z-dipoles is -(m/(4 pi L^3)) 4 zeta(3/2) "
    "beta(3/2)") {
  const double s = square_lattice_sum();
  CHECK(s == rel(9.0336217, 1e-7));  // literature value, as a sanity check
  const SlabEwald ewald(kL, kL);
  Mat3 self;
  ewald.remainder(Vec3::Zero(), self, nullptr);
  const double unit = 1.0 / (4.0 * kPi * kL * kL * kL);
  MESSAGE("S = " << s << ", slab Ewald -4 pi L^3 G_zz = " << -self(2, 2) / unit);
  CHECK(self(2, 2) == rel(-s * unit, 1e-11));
  CHECK(self(0, 0) == rel(0.5 * s * unit, 1e-11));
  CHECK(self(1, 1) == rel(0.5 * s * unit, 1e-11));
  CHECK(std::abs(self(0, 1)) < 1e-12 * s * unit);
  CHECK(std::abs(self(0, 2)) < 1e-12 * s * unit);

  // The same through a mutual solve: one sphere polarized by its own images,
  // m = alpha H0 / (1 + alpha S / (4 pi L^3)).
  Particles p;
  add(p, Vec3(0.3 * kL, 0.6 * kL, 0.5 * kL));
  MutualDipoles<UniformField, LinearMagnetization, SlabEwaldSum<PointDipole>> model(
      UniformField(Vec3(0, 0, 5e4)), LinearMagnetization{}, with_solver(MutualSolver::direct));
  const Evaluation e = evaluate(model, p, kSlab);
  const double al = alpha(kA, 3000.0);
  CHECK(e.moment[0].z() == rel(al * 5e4 / (1.0 + al * s * unit), 1e-11));
  // Rectangular lattice L x 2L: against a direct image sum with the tail at R_c = 400 L.
  const SlabEwald rect(kL, 2 * kL);
  Mat3 rect_self;
  rect.remainder(Vec3::Zero(), rect_self, nullptr);
  double sum_zz = 0.0;
  const double rc = 400.0;
  for (int i = -400; i <= 400; ++i) {
    for (int j = -200; j <= 200; ++j) {
      const double r = std::hypot(i * 1.0, 2.0 * j);
      if ((i == 0 && j == 0) || r >= rc) continue;
      sum_zz -= 1.0 / (r * r * r);
    }
  }
  sum_zz -= 4.0 * kPi * 0.5 / (rc * 2.0);  // tail -1/(2 R_c A), A = 2, in units of 1/(4 pi)
  CHECK(rect_self(2, 2) == rel(sum_zz * unit, 1e-6));
}

TEST_CASE("Slab Ewald sum agrees with explicit images plus the continuum tail as R_c grows") {
  const Particles p = slab_particles(6, 11);
  auto ewald = direct_ewald();
  const Eigen::MatrixXd reference = assembled(ewald, p);
  const double scale = reference.cwiseAbs().maxCoeff();
  std::vector<double> with_tail, without_tail;
  for (double rc : {5.0, 10.0, 20.0, 40.0}) {
    ImageSum<PointDipole> images({.image_radius_m = rc * kL, .continuum_tail = true});
    ImageSum<PointDipole> bare({.image_radius_m = rc * kL, .continuum_tail = false});
    with_tail.push_back((assembled(images, p) - reference).cwiseAbs().maxCoeff() / scale);
    without_tail.push_back((assembled(bare, p) - reference).cwiseAbs().maxCoeff() / scale);
    MESSAGE("R_c = " << rc << " L: max |G - G_ewald| / max|G| = " << with_tail.back() << " (tail), "
                     << without_tail.back() << " (no tail)");
  }
  // With the tail the error falls like R_c^-3 (sheet thickness^2 / R_c^3); without, like 1/R_c.
  CHECK(with_tail.back() < 5e-6);
  CHECK(with_tail[2] / with_tail[3] > 6.0);
  CHECK(without_tail[2] / without_tail[3] == rel(2.0, 0.1));
  CHECK(without_tail.back() > 100.0 * with_tail.back());
}

TEST_CASE("Slab Ewald gradient against finite differences; table against the direct sum") {
  const SlabEwald ewald(kL, kL);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  double worst_fd = 0.0, scale_fd = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 d(kL * u(rng), kL * u(rng), 2 * kL * u(rng));
    Mat3 t;
    TensorGradient g;
    ewald.remainder(d, t, &g);
    for (double c : g.component) scale_fd = std::max(scale_fd, std::abs(c));
    const double h = 1e-4 * kL;
    for (int c = 0; c < 3; ++c) {
      Mat3 tp, tm;
      ewald.remainder(d + h * Vec3::Unit(c), tp, nullptr);
      ewald.remainder(d - h * Vec3::Unit(c), tm, nullptr);
      const Mat3 fd = (tp - tm) / (2 * h);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) worst_fd = std::max(worst_fd, std::abs(fd(a, b) - g(a, b, c)));
    }
  }
  MESSAGE("gradient vs finite differences: max error / max |D| = " << worst_fd / scale_fd);
  CHECK(worst_fd < 1e-7 * scale_fd);

  // The lattice tensor from the remainder plus the point dipole equals the sum over images:
  // lattice_tensor is even and periodic in x, y.
  const Vec3 d(0.2 * kL, -0.35 * kL, 0.4 * kL);
  const Mat3 t0 = ewald.lattice_tensor(d);
  CHECK((ewald.lattice_tensor(-d) - t0).norm() < 1e-10 * t0.norm());
  CHECK((ewald.lattice_tensor(d + Vec3(kL, -2 * kL, 0)) - t0).norm() < 1e-9 * t0.norm());

  for (std::size_t cells : {16u, 32u, 64u}) {
    const SlabEwaldTable table(ewald, kL, cells);
    double worst_t = 0.0, worst_g = 0.0, scale_t = 0.0, scale_g = 0.0;
    for (int trial = 0; trial < 400; ++trial) {
      const Vec3 e(kL * u(rng), kL * u(rng), 2 * kL * u(rng));
      Mat3 t;
      TensorGradient g;
      ewald.remainder(e, t, &g);
      const Mat3 ti = table.tensor(e);
      const TensorGradient gi = table.gradient(e);
      worst_t = std::max(worst_t, (ti - t).cwiseAbs().maxCoeff());
      scale_t = std::max(scale_t, t.cwiseAbs().maxCoeff());
      for (std::size_t k = 0; k < 10; ++k) {
        worst_g = std::max(worst_g, std::abs(gi.component[k] - g.component[k]));
        scale_g = std::max(scale_g, std::abs(g.component[k]));
      }
    }
    MESSAGE("table L/" << cells << ": max error / max |R| = " << worst_t / scale_t << ", gradient "
                       << worst_g / scale_g);
    if (cells == 64) {
      CHECK(worst_t / scale_t < 3e-3);
      CHECK(worst_g / scale_g < 5e-3);
    }
  }
}

TEST_CASE("Slab Ewald mutual dipoles: force = -grad U with re-solved moments; table vs direct") {
  // Eight spheres, two of them touching across the x face and one overlapping pair (regularised).
  Particles p = slab_particles(6, 21);
  add(p, Vec3(0.999 * kL, 0.5 * kL, 0.3 * kL));
  add(p, Vec3(0.999 * kL + 2 * kA - 1.0 * kL, 0.5 * kL, 0.3 * kL + 0.3 * kA));
  using Direct = SlabEwaldSum<VolumeAveragedDipole>;
  SlabEwaldParameters direct_p;
  direct_p.table_cells_per_period = 0;
  const auto h0 = UniformField(Vec3(1e4, 0, 6e4));
  MutualDipoles<UniformField, LinearMagnetization, Direct> direct(
      h0, LinearMagnetization{}, with_solver(MutualSolver::direct), Direct(direct_p));
  MutualDipoles<UniformField, LinearMagnetization, Direct> tabulated(
      h0, LinearMagnetization{}, with_solver(MutualSolver::conjugate_gradient));
  const Evaluation e = evaluate(direct, p, kSlab);
  const Evaluation t = evaluate(tabulated, p, kSlab);
  double f_scale = 0.0, m_scale = 0.0, f_err = 0.0, m_err = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    f_scale = std::max(f_scale, e.force[i].norm());
    m_scale = std::max(m_scale, e.moment[i].norm());
    f_err = std::max(f_err, (t.force[i] - e.force[i]).norm());
    m_err = std::max(m_err, (t.moment[i] - e.moment[i]).norm());
  }
  MESSAGE("table (L/64) vs direct Ewald: moments " << m_err / m_scale << ", forces "
                                                   << f_err / f_scale << " of the largest");
  CHECK(m_err < 1e-5 * m_scale);
  CHECK(f_err < 1e-4 * f_scale);
  CHECK(t.energy_J == rel(e.energy_J, 1e-6));

  // F_i = -dU/dx_i, U = -(mu0/2) sum m . H0, by central differences of the direct model.
  double worst = 0.0;
  for (Index i : {Index{0}, Index{3}, Index{6}, Index{7}}) {
    for (int c = 0; c < 3; ++c) {
      const double h = 1e-4 * kA;
      Particles plus = p, minus = p;
      plus.position()[i][c] += h;
      minus.position()[i][c] -= h;
      const double fd =
          -(evaluate(direct, plus, kSlab).energy_J - evaluate(direct, minus, kSlab).energy_J) /
          (2 * h);
      worst = std::max(worst, std::abs(fd - e.force[i][c]));
    }
  }
  MESSAGE("force vs -dU/dx: max error / max |F| = " << worst / f_scale);
  CHECK(worst < 1e-6 * f_scale);
  // Periodicity: shifting everything by a lattice-incommensurate in-plane vector (and
  // re-wrapping) leaves forces and energy unchanged.
  Particles shifted = p;
  for (Index i = 0; i < p.size(); ++i) {
    Vec3 x = p.position()[i] + Vec3(0.37 * kL, 0.81 * kL, 0.0);
    ImageCount image = ImageCount::Zero();
    kSlab.wrap(x, image);
    shifted.position()[i] = x;
  }
  const Evaluation s = evaluate(direct, shifted, kSlab);
  CHECK(s.energy_J == rel(e.energy_J, 1e-10));
  for (Index i = 0; i < p.size(); ++i) CHECK((s.force[i] - e.force[i]).norm() < 1e-9 * f_scale);
}

TEST_CASE("Minimum image and image sums: their definitions, continuity across the faces") {
  Particles p = slab_particles(10, 3);
  const auto ewald_g = [&] {
    auto s = direct_ewald();
    return assembled(s, p);
  }();
  // The minimum-image sum with r_c = L/2 is the Ewald matrix's minimum-image point-dipole part.
  MinimumImageSum<PointDipole> minimum;
  const Eigen::MatrixXd gm = assembled(minimum, p);
  for (Index i = 0; i < p.size(); ++i) {
    for (Index j = 0; j < p.size(); ++j) {
      const Vec3 d = kSlab.minimum_image(p.position()[j] - p.position()[i]);
      const Mat3 block =
          gm.block<3, 3>(3 * static_cast<Eigen::Index>(i), 3 * static_cast<Eigen::Index>(j));
      if (i == j || d.norm() >= 0.5 * kL) {
        CHECK(block.norm() == 0.0);
      } else {
        const Mat3 ref = [&] {
          Mat3 t;
          for (int c = 0; c < 3; ++c) t.col(c) = field_of(d, Vec3::Unit(c));
          return t;
        }();
        CHECK((block - ref).norm() < 1e-12 * ref.norm());
      }
    }
  }
  // Energies are continuous when a particle crosses a periodic face (all four treatments but
  // the isolated one): x = L - eps and its wrapped twin x = eps - 0 give the same energy.
  Particles a = p, b = p;
  a.position()[0].x() = kL * (1.0 - 1e-12);
  b.position()[0].x() = 0.0;
  const UniformField h0(Vec3(0, 0, 5e4));
  auto energy = [&](auto sum, const Particles& q) {
    MutualDipoles<UniformField, LinearMagnetization, decltype(sum)> model(
        h0, LinearMagnetization{}, with_solver(MutualSolver::direct), sum);
    return evaluate(model, q, kSlab).energy_J;
  };
  const double ea = energy(MinimumImageSum<PointDipole>{}, a);
  CHECK(energy(MinimumImageSum<PointDipole>{}, b) == rel(ea, 1e-9));
  const double ia = energy(ImageSum<PointDipole>({.image_radius_m = 3 * kL}), a);
  CHECK(energy(ImageSum<PointDipole>({.image_radius_m = 3 * kL}), b) == rel(ia, 1e-9));
  const double sa = energy(SlabEwaldSum<PointDipole>{}, a);
  CHECK(energy(SlabEwaldSum<PointDipole>{}, b) == rel(sa, 1e-9));
  CHECK(ewald_g.allFinite());
  // A sum given the wrong domain says so.
  const Domain cube{Vec3::Zero(), Vec3::Constant(kL), {true, true, true}};
  SlabEwaldSum<PointDipole> wrong;
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &cube, &flags};
  wrong.prepare(p, cube, ctx);
  CHECK(flags.has_error());
}

TEST_CASE("Slab Ewald dense product: a repeated product and one after a new prepare") {
  // The dense sum reuses its last product G m when the same moments come again; a new prepare
  // (moved particles) must not. Against the assembled matrix and a fresh sum, bit for bit.
  Particles p = slab_particles(40, 11);
  std::vector<Vec3> m(p.size());
  for (Index i = 0; i < p.size(); ++i) m[i] = Vec3(1e-9 * std::sin(1.0 + i), 2e-10 * std::cos(2.0 * i), 3e-9);
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &kSlab, &flags};
  SlabEwaldSum<VolumeAveragedDipole> sum;
  sum.prepare(p, kSlab, ctx);
  std::vector<Vec3> first(p.size()), again(p.size()), other(p.size());
  sum.apply(p, kSlab, m, first);
  sum.apply(p, kSlab, m, again);
  for (Index i = 0; i < p.size(); ++i) CHECK(first[i] == again[i]);
  std::vector<Vec3> m2 = m;
  m2[3].x() *= 1.5;
  sum.apply(p, kSlab, m2, other);
  Eigen::MatrixXd g;
  sum.assemble(p, kSlab, g);
  const Eigen::Map<const Eigen::VectorXd> mv(flat_data(m2), static_cast<Eigen::Index>(3 * p.size()));
  const Eigen::VectorXd expected = g * mv;
  for (Index i = 0; i < p.size(); ++i) {
    CHECK((other[i] - expected.segment<3>(static_cast<Eigen::Index>(3 * i))).norm() <= 1e-12 * expected.norm());
  }
  // Moved particles, prepared again: the same moments give the new G's product.
  p.position()[7] += Vec3(3e-6, -2e-6, 1e-6);
  sum.prepare(p, kSlab, ctx);
  std::vector<Vec3> moved(p.size()), fresh_field(p.size());
  sum.apply(p, kSlab, m2, moved);
  SlabEwaldSum<VolumeAveragedDipole> fresh;
  fresh.prepare(p, kSlab, ctx);
  fresh.apply(p, kSlab, m2, fresh_field);
  for (Index i = 0; i < p.size(); ++i) CHECK(moved[i] == fresh_field[i]);
  CHECK((moved[7] - other[7]).norm() > 1e-3 * other[7].norm());
}

TEST_CASE("Slab Ewald dense force pass: stored pair gradients against the pair-by-pair pass") {
  // The dense force pass contracts each pair's stored force gradient (the kernel's less grad R);
  // the pass above dense_max_particles evaluates the kernel and grad R for every pair. Both
  // kernels, with some spheres in overlap (where the volume-averaged kernel leaves the point
  // dipole's, and a pair whose kernel gradient is not fully symmetric keeps the pair-by-pair
  // evaluation): the same forces and energy to rounding, and the forces sum to zero.
  Particles p = slab_particles(30, 5);
  for (const Index i : {Index{2}, Index{9}, Index{17}}) {  // partners in overlap: centre gaps 1.2 a and 1.9 a
    const Vec3 x = p.position()[i] + Vec3(i == 2 ? 1.2 * kA : 1.9 * kA, 0.0, 0.0);
    add(p, x);
  }
  std::vector<Vec3> m(p.size());
  for (Index i = 0; i < p.size(); ++i) m[i] = Vec3(2e-10 * std::sin(0.3 * i), 1e-10 * std::cos(1.7 * i), 3e-9 + 1e-10 * i);
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &kSlab, &flags};
  auto compare = [&](auto dense, auto pairwise) {
    dense.prepare(p, kSlab, ctx);
    pairwise.prepare(p, kSlab, ctx);
    std::vector<Vec3> f_dense(p.size(), Vec3::Zero()), f_pairwise(p.size(), Vec3::Zero());
    const double e_dense = dense.add_forces(p, kSlab, m, f_dense, ctx);
    const double e_pairwise = pairwise.add_forces(p, kSlab, m, f_pairwise, ctx);
    double scale = 0.0, difference = 0.0;
    Vec3 total = Vec3::Zero();
    for (Index i = 0; i < p.size(); ++i) {
      scale = std::max(scale, f_pairwise[i].norm());
      difference = std::max(difference, (f_dense[i] - f_pairwise[i]).norm());
      total += f_dense[i];
    }
    CHECK(scale > 0.0);
    CHECK(difference <= 1e-12 * scale);
    CHECK(total.norm() <= 1e-12 * scale);
    CHECK(e_dense == rel(e_pairwise, 1e-12));
  };
  SlabEwaldParameters pairwise_parameters;
  pairwise_parameters.dense_max_particles = 0;
  compare(SlabEwaldSum<VolumeAveragedDipole>{}, SlabEwaldSum<VolumeAveragedDipole>(pairwise_parameters));
  compare(SlabEwaldSum<PointDipole>{}, SlabEwaldSum<PointDipole>(pairwise_parameters));
  CHECK_FALSE(flags.has_error());
}

TEST_CASE("DipoleCoupling::field_change: the first-order change of T m against central differences") {
  // Both kernels from deep overlap (0.2 a) to 4.2 a, random directions, moments and changes:
  // [T(d + h delta) - T(d - h delta)] m / (2 h) with h = 1e-5 (its error ~h^2, far below 1e-7).
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
    const Vec3 m(g(rng), g(rng), g(rng)), delta = 0.1 * kA * Vec3(g(rng), g(rng), g(rng));
    const double r = kA * (0.2 + 0.02 * trial);
    if (std::abs(r - 2 * kA) < 0.05 * kA) continue;  // the volume-averaged kernel's seam at contact
    auto field = [&](auto kernel, const Vec3& d) { return kernel.coupling(d.norm(), kA, kA).field(d / d.norm(), m); };
    auto check = [&](auto kernel) {
      const double h = 1e-5;
      const Vec3 d = r * n;
      const Vec3 expected = (field(kernel, d + h * delta) - field(kernel, d - h * delta)) / (2 * h);
      const Vec3 got = kernel.coupling(r, kA, kA).field_change(n, r, m, delta);
      // Either orientation of the separation: the same change.
      CHECK((kernel.coupling(r, kA, kA).field_change(-n, r, m, -delta) - got).norm() <= 1e-14 * got.norm());
      CHECK((got - expected).norm() <= 1e-7 * std::max(expected.norm(), m.norm() * delta.norm() / std::pow(r, 4)));
    };
    check(PointDipole{});
    check(VolumeAveragedDipole{});
  }
}

TEST_CASE("Slab Ewald motion field: the first-order change of G m against central differences") {
  // add_motion_field at the prepared positions against [G(x + h dx) - G(x - h dx)] m / (2 h),
  // each side prepared afresh (h = 1e-4, displacements ~0.1 a), with spheres in overlap, for
  // both kernels: the dense mode (stored gradients) and the pair-by-pair pass, with the direct
  // Ewald remainder (the table's gradient is its own, not its tensor's derivative) to 1e-6 of
  // the largest change, and dense against pair-by-pair with the table to rounding; the fused
  // forces-and-motion pass against the two passes.
  Particles p = slab_particles(30, 5);
  for (const Index i : {Index{2}, Index{9}}) add(p, p.position()[i] + Vec3(i == 2 ? 1.2 * kA : 1.9 * kA, 0.0, 0.0));
  const Index n = p.size();
  std::vector<Vec3> m(n), dx(n);
  for (Index i = 0; i < n; ++i) {
    m[i] = Vec3(2e-10 * std::sin(0.3 * i), 1e-10 * std::cos(1.7 * i), 3e-9 + 1e-10 * i);
    dx[i] = 0.1 * kA * Vec3(std::sin(2.1 * i), std::cos(0.7 * i), std::sin(1.3 * i + 0.5));
  }
  FlagBuffer flags;
  const StepContext ctx{0.0, 0.0, 0, &kSlab, &flags};
  auto motion = [&](auto sum) {
    sum.prepare(p, kSlab, ctx);
    std::vector<Vec3> h(n, Vec3::Zero());
    sum.add_motion_field(p, kSlab, dx, m, h);
    return h;
  };
  auto differences = [&](auto sum) {
    const double h = 1e-4;
    auto field_at = [&](double s) {
      Particles q = p;
      for (Index i = 0; i < n; ++i) q.position()[i] += s * dx[i];
      sum.prepare(q, kSlab, ctx);
      std::vector<Vec3> field(n);
      sum.apply(q, kSlab, m, field);
      return field;
    };
    const std::vector<Vec3> plus = field_at(h), minus = field_at(-h);
    std::vector<Vec3> change(n);
    for (Index i = 0; i < n; ++i) change[i] = (plus[i] - minus[i]) / (2 * h);
    return change;
  };
  auto largest_difference = [&](const std::vector<Vec3>& u, const std::vector<Vec3>& v) {
    double scale = 0.0, difference = 0.0;
    for (Index i = 0; i < n; ++i) {
      scale = std::max(scale, v[i].norm());
      difference = std::max(difference, (u[i] - v[i]).norm());
    }
    CHECK(scale > 0.0);
    return difference / scale;
  };
  auto compare = [&]<class Kernel>(Kernel) {
    SlabEwaldParameters direct;
    direct.table_cells_per_period = 0;
    SlabEwaldParameters direct_pairwise = direct;
    direct_pairwise.dense_max_particles = 0;
    SlabEwaldParameters pairwise;
    pairwise.dense_max_particles = 0;
    const std::vector<Vec3> expected = differences(SlabEwaldSum<Kernel>(direct));
    CHECK(largest_difference(motion(SlabEwaldSum<Kernel>(direct)), expected) < 1e-6);
    CHECK(largest_difference(motion(SlabEwaldSum<Kernel>(direct_pairwise)), expected) < 1e-6);
    CHECK(largest_difference(motion(SlabEwaldSum<Kernel>{}), motion(SlabEwaldSum<Kernel>(pairwise))) < 1e-12);
    // The fused pass: the forces and the motion field of the two passes, to rounding.
    for (const SlabEwaldParameters& parameters : {SlabEwaldParameters{}, pairwise}) {
      SlabEwaldSum<Kernel> sum(parameters);
      sum.prepare(p, kSlab, ctx);
      std::vector<Vec3> force(n, Vec3::Zero()), field(n, Vec3::Zero()), fused_force = force, fused_field = field;
      sum.add_forces_without_energy(p, kSlab, m, force, ctx);
      sum.add_motion_field(p, kSlab, dx, m, field);
      sum.add_forces_and_motion_field(p, kSlab, m, dx, fused_force, fused_field, ctx);
      CHECK(largest_difference(fused_force, force) < 1e-13);
      CHECK(largest_difference(fused_field, field) < 1e-13);
    }
  };
  compare(VolumeAveragedDipole{});
  compare(PointDipole{});
  CHECK_FALSE(flags.has_error());
}

TEST_CASE("kernel_force_gradient: the pair force as a symmetric gradient where the kernel allows it") {
  // mu0 D : m_i m_j against the kernel's own force_on_i, for point dipoles at any distance and
  // for volume-averaged spheres out of contact; in overlap it either agrees too or declines.
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  int declined = 0, overlapping = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
    const Vec3 mi(g(rng), g(rng), g(rng)), mj(g(rng), g(rng), g(rng));
    const double r = kA * (0.2 + 0.02 * trial);  // 0.2 a ... 4.2 a
    for (const DipoleCoupling c : {PointDipole{}.coupling(r, kA, kA), VolumeAveragedDipole{}.coupling(r, kA, kA)}) {
      const Vec3 expected = c.force_on_i(n, r, mi, mj);
      TensorGradient d;
      if (kernel_force_gradient(c, n, r, d)) {
        CHECK((d.force_on_i(mi, mj) - expected).norm() <= 1e-12 * (std::abs(c.isotropic_slope_per_m4) + std::abs(c.axial_slope_per_m4)) *
                                                          constants::mu0 * mi.norm() * mj.norm() * 10.0);
      } else {
        ++declined;
        CHECK(r < 2 * kA);  // only where the volume-averaged kernel leaves the point dipole's
      }
    }
    overlapping += r < 2 * kA;
  }
  MESSAGE("declined " << declined << " of the " << overlapping << " overlapping volume-averaged pairs");
}
