// Field sources: the cuboid magnet's closed form against an independent adaptive Gauss-Legendre
// quadrature of the surface-charge integral, Maxwell's equations by finite differences, the
// analytic gradient against finite differences, the on-axis closed form, robustness on faces,
// edges, corners and edge extensions; uniform fields and sums.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/field_source.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;
using mrfluid::test::relative;

namespace {

// ---- an independent reference: H = (1/4 pi) sum_faces sigma int (x - x') / |x - x'|^3 dA' ----

/// Gauss-Legendre nodes and weights on [-1, 1] by Newton's method on P_n.
struct GaussLegendre {
  std::vector<double> node, weight;
  explicit GaussLegendre(int n) {
    for (int k = 0; k < n; ++k) {
      double x = std::cos(constants::pi * (k + 0.75) / (n + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = x;
        for (int l = 2; l <= n; ++l) {
          const double p2 = ((2.0 * l - 1.0) * x * p1 - (l - 1.0) * p0) / l;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1.0);
        const double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-16) break;
      }
      node.push_back(x);
      weight.push_back(2.0 / ((1.0 - x * x) * dp * dp));
    }
  }
};

/// Integral of the charge kernel (x - x')/|x - x'|^3 over a rectangle in a plane (origin o,
/// edge vectors e1, e2), adaptively refined until a cell agrees with its four children to tol.
class FaceIntegral {
 public:
  explicit FaceIntegral(const Vec3& x) : x_(x), rule_(10) {}
  Vec3 operator()(const Vec3& o, const Vec3& e1, const Vec3& e2, double tol) const {
    return adapt(o, e1, e2, rule(o, e1, e2), tol, 0);
  }

 private:
  Vec3 rule(const Vec3& o, const Vec3& e1, const Vec3& e2) const {
    Vec3 sum = Vec3::Zero();
    const double jac = e1.cross(e2).norm() / 4.0;
    for (std::size_t a = 0; a < rule_.node.size(); ++a) {
      for (std::size_t b = 0; b < rule_.node.size(); ++b) {
        const Vec3 xp = o + 0.5 * (1.0 + rule_.node[a]) * e1 + 0.5 * (1.0 + rule_.node[b]) * e2;
        const Vec3 d = x_ - xp;
        sum += rule_.weight[a] * rule_.weight[b] * d / std::pow(d.norm(), 3);
      }
    }
    return jac * sum;
  }
  Vec3 adapt(const Vec3& o, const Vec3& e1, const Vec3& e2, const Vec3& whole, double tol,
             int depth) const {
    const Vec3 h1 = 0.5 * e1, h2 = 0.5 * e2;
    const std::array<Vec3, 4> origins{o, o + h1, o + h2, o + h1 + h2};
    std::array<Vec3, 4> parts;
    Vec3 sum = Vec3::Zero();
    for (int k = 0; k < 4; ++k) sum += (parts[k] = rule(origins[k], h1, h2));
    if ((sum - whole).norm() < tol || depth > 40) return sum;
    Vec3 refined = Vec3::Zero();
    for (int k = 0; k < 4; ++k)
      refined += adapt(origins[k], h1, h2, parts[k], 0.5 * tol, depth + 1);
    return refined;
  }
  Vec3 x_;
  GaussLegendre rule_;
};

/// H [A/m] of a cuboid (centre c, sides s, polarization J) from its six charged faces.
Vec3 quadrature_H(const Vec3& c, const Vec3& s, const Vec3& J, const Vec3& x) {
  const Vec3 M = J / constants::mu0;
  const Vec3 half = 0.5 * s;
  FaceIntegral integral(x);
  Vec3 h = Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    if (M[k] == 0.0) continue;
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    for (double side : {1.0, -1.0}) {
      Vec3 o = c - half;
      o[k] = c[k] + side * half[k];
      const Vec3 e1 = s[a] * Vec3::Unit(a), e2 = s[b] * Vec3::Unit(b);
      const double sigma = side * M[k];  // sigma = M . n_outward
      h += sigma / (4.0 * constants::pi) *
           integral(o, e1, e2, 1e-12 * M.norm() * 4.0 * constants::pi / std::abs(sigma));
    }
  }
  return h;
}

bool inside(const Vec3& c, const Vec3& s, const Vec3& x) {
  return ((x - c).cwiseAbs().array() <= 0.5 * s.array()).all();
}

const Vec3 kCentre(0.0, 0.0, 0.0);
const Vec3 kSides(2e-4, 2e-4, 1e-4);  // the paper's magnet
const Vec3 kHalf = 0.5 * kSides;

}  // namespace

TEST_CASE("cuboid field agrees with a quadrature of the surface charges to 1e-8 of |B|") {
  const std::vector<Vec3> polarizations{Vec3(0, 0, 0.3), Vec3(0.5, 0, 0), Vec3(0.1, -0.2, 0.25)};
  const double d = 1e-7;  // 1e-3 of the thickness
  const std::vector<Vec3> points{
      Vec3(2e-5, -3e-5, 1e-5),                                    // inside
      Vec3(3e-4, 1e-4, 2e-4),                                     // outside, far
      Vec3(1e-5, 2e-5, kHalf.z() + d),                            // just above the top face
      Vec3(1e-5, 2e-5, kHalf.z() - d),                            // just below it, inside
      Vec3(-kHalf.x() - d, 4e-5, -1e-5),                          // beside a side face
      Vec3(kHalf.x() + d, 3e-5, kHalf.z() + d),                   // near an edge, outside
      Vec3(kHalf.x() - d, -3e-5, kHalf.z() - d),                  // near an edge, inside
      Vec3(kHalf.x() + 2 * d, kHalf.y() + d, kHalf.z() + 3 * d),  // near a corner
      Vec3(kHalf.x() + d, 2e-4, kHalf.z() - d),                   // near an edge's extension
      Vec3(1.2e-4, -1.5e-4, 3e-5)};                               // outside, diagonal
  for (const Vec3& J : polarizations) {
    const CuboidMagnet magnet(kCentre, kSides, J);
    for (const Vec3& x : points) {
      const Vec3 h_ref = quadrature_H(kCentre, kSides, J, x);
      const Vec3 b_ref = constants::mu0 * h_ref + (inside(kCentre, kSides, x) ? J : Vec3::Zero());
      const Vec3 b = magnet.B(x);
      CAPTURE(x.transpose());
      CAPTURE(J.transpose());
      CHECK((b - b_ref).norm() <= 1e-8 * b_ref.norm());
      CHECK((constants::mu0 * magnet.H(x) - constants::mu0 * h_ref).norm() <= 1e-8 * b_ref.norm());
    }
  }
}

TEST_CASE("on-axis field of one magnet matches the closed form; J/3 at the face centre") {
  // PHYSICS.md: B_z(s) = (J/pi)[atan(h^2/(s sqrt(2h^2+s^2))) - atan(h^2/((s+t) sqrt(2h^2+(s+t)^2)))]
  const double J = 0.3, h = kHalf.x(), t = kSides.z();
  const CuboidMagnet magnet(kCentre, kSides, Vec3(0, 0, J));
  for (double s : {1e-7, 1e-6, 1e-5, 5e-5, 1e-4, 1e-3}) {
    const double u = s + t;
    const double ref = J / constants::pi *
                       (std::atan(h * h / (s * std::sqrt(2 * h * h + s * s))) -
                        std::atan(h * h / (u * std::sqrt(2 * h * h + u * u))));
    const Vec3 b = magnet.B(Vec3(0, 0, kHalf.z() + s));
    CHECK(b.z() == relative(ref, 1e-12));
    CHECK(std::abs(b.x()) < 1e-14 * J);
  }
  CHECK(magnet.B(Vec3(0, 0, kHalf.z())).z() == relative(J / 3.0, 1e-13));
  // The paper's cell centre, 50 um from both magnets: 9.34e4 A/m at 0.3 T (issue 5).
  const auto pair = paper_magnets(0.3);
  CHECK(pair.H(Vec3(5e-5, 5e-5, 5e-5)).z() == relative(9.34e4, 2e-3));
}

TEST_CASE("div B = 0 and curl H = 0 by finite differences, inside and outside") {
  const CuboidMagnet magnet(Vec3(1e-5, -2e-5, 3e-5), kSides, Vec3(0.1, 0.2, 0.3));
  const std::vector<Vec3> points{Vec3(3e-4, 1e-4, 2e-4), Vec3(1e-5, 2e-5, 1.2e-4),
                                 Vec3(1.3e-4, -1.3e-4, 0), Vec3(2e-5, -1e-5, 4e-5),
                                 Vec3(-5e-5, 5e-5, 3e-5)};
  const double step = 1e-9;
  for (const Vec3& x : points) {
    Mat3 fd;
    for (int j = 0; j < 3; ++j) {
      const Vec3 e = step * Vec3::Unit(j);
      fd.col(j) = (magnet.H(x + e) - magnet.H(x - e)) / (2 * step);
    }
    const double scale = fd.norm();
    CAPTURE(x.transpose());
    CHECK(std::abs(fd.trace()) < 1e-6 * scale);          // div H = div B / mu0 (no charge)
    CHECK((fd - fd.transpose()).norm() < 1e-6 * scale);  // curl H = 0
  }
}

TEST_CASE("the analytic gradient matches fourth-order finite differences") {
  const CuboidMagnet magnet(kCentre, kSides, Vec3(0.2, -0.1, 0.5));
  const std::vector<Vec3> points{Vec3(3e-4, 1e-4, 2e-4),        Vec3(1e-5, 2e-5, 7e-5),
                                 Vec3(1.1e-4, 1.05e-4, 5.5e-5), Vec3(2e-5, -1e-5, 4e-5),
                                 Vec3(5e-5, 5e-5, 1e-4),        Vec3(1.1e-4, 3e-4, 6e-5)};
  const double step = 1e-8;
  for (const Vec3& x : points) {
    Mat3 fd;
    for (int j = 0; j < 3; ++j) {
      const Vec3 e = step * Vec3::Unit(j);
      fd.col(j) = (8.0 * (magnet.H(x + e) - magnet.H(x - e)) -
                   (magnet.H(x + 2 * e) - magnet.H(x - 2 * e))) /
                  (12.0 * step);
    }
    const Mat3 g = magnet.grad_H(x);
    CAPTURE(x.transpose());
    CHECK((g - fd).norm() <= 1e-7 * fd.norm());
    const FieldAndGradient both = magnet.field_and_gradient(x);
    CHECK((both.H_A_m - magnet.H(x)).norm() <= 1e-15 * both.H_A_m.norm());
  }
}

TEST_CASE("finite and NaN-free on faces, edges, corners and edge extensions") {
  const CuboidMagnet magnet(kCentre, kSides, Vec3(0.3, 0.2, 0.5));
  std::vector<Vec3> points;
  const std::array<double, 5> xs{-2 * kHalf.x(), -kHalf.x(), 0.0, kHalf.x(), 2 * kHalf.x()};
  const std::array<double, 5> ys{-2 * kHalf.y(), -kHalf.y(), 0.0, kHalf.y(), 2 * kHalf.y()};
  const std::array<double, 5> zs{-2 * kHalf.z(), -kHalf.z(), 0.0, kHalf.z(), 2 * kHalf.z()};
  for (double x : xs)
    for (double y : ys)
      for (double z : zs) points.emplace_back(x, y, z);  // every face, edge, corner, extension
  for (const Vec3& x : points) {
    CAPTURE(x.transpose());
    CHECK(magnet.H(x).allFinite());
    CHECK(magnet.B(x).allFinite());
    CHECK(magnet.grad_H(x).allFinite());
  }
}

TEST_CASE("across a charged face B_n is continuous and H_n jumps by M") {
  const double J = 0.3;
  const CuboidMagnet magnet(kCentre, kSides, Vec3(0, 0, J));
  for (const Vec3& on : {Vec3(0, 0, kHalf.z()), Vec3(3e-5, -7e-5, -kHalf.z())}) {
    const Vec3 out = on + std::copysign(1e-13, on.z()) * Vec3::UnitZ();
    const Vec3 in = on - std::copysign(1e-13, on.z()) * Vec3::UnitZ();
    CHECK(magnet.B(on).z() == relative(magnet.B(out).z(), 1e-7));
    CHECK(magnet.B(in).z() == relative(magnet.B(out).z(), 1e-7));
    CHECK(magnet.H(out).z() - magnet.H(in).z() ==
          relative(J / constants::mu0, 1e-7));
  }
}

TEST_CASE("the paper's magnets: fields of opposite sign in x at the two cell faces near a wall") {
  const auto magnets = paper_magnets(0.3);
  REQUIRE(magnets.size() == 2);
  CHECK(magnets[0].centre_m().z() == relative(-5e-5, 1e-12));
  CHECK(magnets[1].centre_m().z() == relative(1.5e-4, 1e-12));
  // Issue 5: B_x about -0.016 and +0.016 T at x = 0 and 0.1 mm, 5 um above the lower wall.
  const Vec3 b0 = magnets.B(Vec3(0, 5e-5, 5e-6));
  const Vec3 b1 = magnets.B(Vec3(1e-4, 5e-5, 5e-6));
  CHECK(b0.x() == relative(-0.016, 0.05));
  CHECK(b1.x() == relative(0.016, 0.05));
  CHECK(b0.x() == relative(-b1.x(), 1e-12));
  // Superposition: the list is the sum of its members.
  const Vec3 x(2e-5, 7e-5, 3e-5);
  CHECK((magnets.H(x) - magnets[0].H(x) - magnets[1].H(x)).norm() <= 1e-12 * magnets.H(x).norm());
}

TEST_CASE("uniform field and sums of sources superpose fields, gradients and B") {
  const UniformField uniform(Vec3(1e4, 0, 2e4));
  const CuboidMagnet magnet(kCentre, kSides, Vec3(0, 0, 0.3));
  const SourceSum sum{uniform, magnet};
  const Vec3 x(1e-5, 2e-5, 1e-4);
  CHECK((sum.H(x) - uniform.H(x) - magnet.H(x)).norm() <= 1e-12 * sum.H(x).norm());
  CHECK((sum.grad_H(x) - magnet.grad_H(x)).norm() <= 1e-12 * magnet.grad_H(x).norm());
  CHECK((sum.B(x) - constants::mu0 * uniform.H(x) - magnet.B(x)).norm() <= 1e-12 * sum.B(x).norm());
  const Vec3 inside_point(0, 0, 0);
  CHECK(sum.B(inside_point).z() ==
        relative(constants::mu0 * (2e4 + magnet.H(inside_point).z()) + 0.3, 1e-12));
  const FieldAndGradient fg = field_and_gradient(sum, x);
  CHECK((fg.H_A_m - sum.H(x)).norm() <= 1e-12 * fg.H_A_m.norm());
  CHECK(UniformField::from_flux_density(Vec3(0, 0, 0.1)).H(x).z() ==
        relative(0.1 / constants::mu0, 1e-12));
}

TEST_CASE("bad magnets and fields are refused, naming the parameter") {
  CHECK_THROWS_WITH_AS(CuboidMagnet(kCentre, Vec3(1e-4, 0.0, 1e-4), Vec3(0, 0, 1)),
                       doctest::Contains("side_lengths_m[1] = 0"), InvalidArgument);
  CHECK_THROWS_WITH_AS(CuboidMagnet(Vec3(0, NAN, 0), kSides, Vec3(0, 0, 1)),
                       doctest::Contains("centre_m"), InvalidArgument);
  CHECK_THROWS_WITH_AS(CuboidMagnet(kCentre, kSides, Vec3(0, 0, INFINITY)),
                       doctest::Contains("polarization_T"), InvalidArgument);
  CHECK_THROWS_WITH_AS(UniformField(Vec3(NAN, 0, 0)), doctest::Contains("field_A_m"),
                       InvalidArgument);
}
