// TabulatedField (magnetic/tabulated_field.hpp): exact for fields cubic along each axis,
// including the edge cells; the interpolation's orders (4 for H, 3 for grad H) measured on the
// paper's magnets over the paper's cell against the closed form; continuity across cell faces;
// fixed induced dipoles in the tabulated field against the same dipoles in the closed form; bad
// input and points outside the grid.
#include <doctest/doctest.h>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/fixed_induced_dipoles.hpp>
#include <mrfluid/magnetic/tabulated_field.hpp>
#include "approx.hpp"
#include "dipole_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace mrfluid;
using namespace mrfluid::magnetic;

namespace {

/// A field of degree 3 along each axis (not curl-free: the interpolation does not need it), with
/// its exact gradient, written out by hand.
struct CubicPerAxisField {
  [[nodiscard]] Vec3 H(const Vec3& p) const {
    const double x = p[0] * 1e4, y = p[1] * 1e4, z = p[2] * 1e4;  // in units of 100 um
    return 1e4 * Vec3(1.0 + x * x * x * y - 2.0 * z * z * x, y * y * y * z * z + 0.5 * x,
                      x * x * y * y * z * z * z - y * z + 3.0);
  }
  [[nodiscard]] Mat3 grad_H(const Vec3& p) const {
    const double x = p[0] * 1e4, y = p[1] * 1e4, z = p[2] * 1e4;
    Mat3 g;
    g << 3 * x * x * y - 2 * z * z, x * x * x, -4 * z * x,  //
        0.5, 3 * y * y * z * z, 2 * y * y * y * z,          //
        2 * x * y * y * z * z * z, 2 * x * x * y * z * z * z - z, 3 * x * x * y * y * z * z - y;
    return 1e8 * g;
  }
};

/// Random points in [lo, hi].
std::vector<Vec3> random_points(const Vec3& lo, const Vec3& hi, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> out;
  for (int n = 0; n < count; ++n) {
    out.emplace_back(lo[0] + u(rng) * (hi[0] - lo[0]), lo[1] + u(rng) * (hi[1] - lo[1]),
                     lo[2] + u(rng) * (hi[2] - lo[2]));
  }
  return out;
}

struct Errors {
  double field = 0.0, gradient = 0.0;  ///< largest error / largest magnitude over the points
};

template <class Exact>
Errors errors_of(const TabulatedField& table, const Exact& exact, const std::vector<Vec3>& points) {
  double field_error = 0, field_scale = 0, gradient_error = 0, gradient_scale = 0;
  for (const Vec3& x : points) {
    const FieldAndGradient t = table.field_and_gradient(x);
    const Vec3 h = exact.H(x);
    const Mat3 g = exact.grad_H(x);
    field_error = std::max(field_error, (t.H_A_m - h).norm());
    field_scale = std::max(field_scale, h.norm());
    gradient_error = std::max(gradient_error, (t.grad_H_A_m2 - g).norm());
    gradient_scale = std::max(gradient_scale, g.norm());
    // H alone and grad H alone are the same polynomial.
    CHECK((table.H(x) - t.H_A_m).norm() <= 1e-14 * h.norm() + 1e-300);
    CHECK((table.grad_H(x) - t.grad_H_A_m2).norm() <= 1e-14 * g.norm() + 1e-300);
  }
  return {field_error / field_scale, gradient_error / gradient_scale};
}

const Vec3 kCellLo = Vec3::Zero();
const Vec3 kCellHi = Vec3::Constant(1e-4);  // the paper's 0.1 mm cell
// The magnets' faces are the walls z = 0 and 0.1 mm, where H_z jumps by M: the table of the
// magnets' field spans the centres' reach, half a radius (2.5 um) from each wall, not the faces.
const Vec3 kReachLo(0, 0, 2.5e-6);
const Vec3 kReachHi(1e-4, 1e-4, 97.5e-6);

}  // namespace

TEST_CASE(
    "a field cubic along each axis is reproduced to round-off, edge cells and nodes included") {
  const CubicPerAxisField exact;
  const TabulatedField table = TabulatedField::sample(exact, kCellLo, kCellHi, 2.5e-5);  // 5 nodes
  CHECK(table.grid().nodes == std::array<std::size_t, 3>{5, 5, 5});
  std::vector<Vec3> points = random_points(kCellLo, kCellHi, 300, 7);
  points.push_back(kCellLo);
  points.push_back(kCellHi);
  points.push_back(Vec3(2.5e-5, 5e-5, 7.5e-5));  // a node
  points.push_back(Vec3(1e-6, 99e-6, 50e-6));    // first and last cells
  const Errors e = errors_of(table, exact, points);
  MESSAGE("cubic per axis, 5 nodes per axis: largest error " << e.field << " (H), " << e.gradient
                                                             << " (grad H)");
  CHECK(e.field < 1e-13);
  CHECK(e.gradient < 1e-12);
  // The smallest grid, four nodes per axis, is one cubic: still exact.
  const TabulatedField one_cubic = TabulatedField::sample(exact, kCellLo, kCellHi, 1e-3);
  CHECK(one_cubic.grid().nodes == std::array<std::size_t, 3>{4, 4, 4});
  const Errors e4 = errors_of(one_cubic, exact, points);
  CHECK(e4.field < 1e-13);
  CHECK(e4.gradient < 1e-12);
}

TEST_CASE("the paper's magnets over the paper's cell: error O(h^4) in H, O(h^3) in grad H") {
  const CuboidMagnets magnets = paper_magnets(0.3);
  // Particle centres sit at least a radius (5 um) from the walls at z = 0 and 0.1 mm, the
  // magnets' faces: the field is smooth there, with its largest gradients.
  const std::vector<Vec3> points =
      random_points(Vec3(0, 0, 5e-6), Vec3(1e-4, 1e-4, 95e-6), 2000, 11);
  std::vector<Errors> errors;
  const double spacings[] = {1e-5, 5e-6, 2.5e-6};
  for (double h : spacings) {
    const TabulatedField table = TabulatedField::sample(magnets, kReachLo, kReachHi, h);
    errors.push_back(errors_of(table, magnets, points));
    MESSAGE("h = " << h * 1e6 << " um (" << table.grid().node_count() << " nodes, "
                   << table.memory_bytes() / 1024 << " KiB): largest error " << errors.back().field
                   << " (H), " << errors.back().gradient << " (grad H), of the largest magnitude");
  }
  for (std::size_t n = 1; n < errors.size(); ++n) {
    const double field_order = std::log2(errors[n - 1].field / errors[n].field);
    const double gradient_order = std::log2(errors[n - 1].gradient / errors[n].gradient);
    MESSAGE("observed order from h = " << spacings[n - 1] * 1e6 << " to " << spacings[n] * 1e6
                                       << " um: " << field_order << " (H), " << gradient_order
                                       << " (grad H)");
    CHECK(field_order > 3.5);     // 4 expected
    CHECK(gradient_order > 2.5);  // 3 expected
  }
  // At 2.5 um (41 x 41 x 39 nodes, 1.5 MiB) the closed form's own round-off is not reached yet, so the
  // orders above are the interpolation's.
  CHECK(errors.back().field > 1e-13);
}

TEST_CASE("H is continuous across a cell face; grad H's jump there shrinks as h^3") {
  const CuboidMagnets magnets = paper_magnets(0.3);
  const double face = 3e-5;  // a node plane along x in both grids
  double largest_jump[2] = {0.0, 0.0};
  int n = 0;
  for (double h : {1e-5, 5e-6}) {
    const TabulatedField table = TabulatedField::sample(magnets, kReachLo, kReachHi, h);
    const double eps = 1e-9 * h;
    for (const Vec3& p : random_points(Vec3(0, 0, 5e-6), Vec3(1e-4, 1e-4, 95e-6), 50, 3)) {
      const Vec3 below(face - eps, p[1], p[2]), above(face + eps, p[1], p[2]);
      const FieldAndGradient a = table.field_and_gradient(below),
                             b = table.field_and_gradient(above);
      CHECK((a.H_A_m - b.H_A_m).norm() <= 1e-7 * a.H_A_m.norm());  // the slope times 2 eps
      largest_jump[n] = std::max(
          largest_jump[n], (a.grad_H_A_m2 - b.grad_H_A_m2).norm() / magnets.grad_H(below).norm());
    }
    ++n;
  }
  MESSAGE("largest jump of grad H across x = 30 um / |grad H|: "
          << largest_jump[0] << " (h = 10 um), " << largest_jump[1] << " (h = 5 um)");
  CHECK(largest_jump[1] > 0.0);  // not C1: the jump is there, and small
  CHECK(largest_jump[0] / largest_jump[1] > std::pow(2.0, 2.5));  // 2^3 expected
}

TEST_CASE("fixed induced dipoles in the tabulated field: the closed form's moments and forces") {
  using namespace mrfluid::magnetic::test_support;
  const CuboidMagnets magnets = paper_magnets(0.3);
  const Domain cell{kCellLo, kCellHi, {true, true, false}};
  Particles p;
  for (const Vec3& x : random_points(Vec3(5e-6, 5e-6, 5e-6), Vec3(95e-6, 95e-6, 95e-6), 40, 5))
    add(p, x);
  FixedInducedDipoles<CuboidMagnets> closed{magnets};
  FixedInducedDipoles<TabulatedField> tabulated{
      TabulatedField::sample(magnets, kReachLo, kReachHi, 2.5e-6)};
  const Evaluation a = evaluate(closed, p, cell), b = evaluate(tabulated, p, cell);
  double moment_error = 0, moment_scale = 0, force_error = 0, force_scale = 0;
  for (Index i = 0; i < p.size(); ++i) {
    moment_error = std::max(moment_error, (a.moment[i] - b.moment[i]).norm());
    moment_scale = std::max(moment_scale, a.moment[i].norm());
    force_error = std::max(force_error, (a.force[i] - b.force[i]).norm());
    force_scale = std::max(force_scale, a.force[i].norm());
  }
  MESSAGE("40 spheres, h = 2.5 um: largest moment error "
          << moment_error / moment_scale << ", force error " << force_error / force_scale
          << " of the largest");
  // The moments carry H's error, the forces grad H's (the pair forces are of those moments).
  CHECK(moment_error <= 1e-6 * moment_scale);
  CHECK(force_error <= 1e-4 * force_scale);
  CHECK(b.energy_J == doctest::Approx(a.energy_J).epsilon(1e-6));
}

TEST_CASE("TabulatedField: bad grids, bad maps and points outside the grid name what is wrong") {
  auto message_of = [](auto&& make) {
    try {
      make();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  FieldGrid grid;
  grid.spacing_m = Vec3::Constant(1e-5);
  grid.nodes = {4, 5, 6};
  const std::vector<Vec3> ok(grid.node_count(), Vec3(1, 2, 3));
  CHECK_NOTHROW(TabulatedField(grid, ok));

  FieldGrid few = grid;
  few.nodes[1] = 3;
  CHECK(message_of([&] {
          return TabulatedField(few, std::vector<Vec3>(few.node_count()));
        }).find("FieldGrid nodes[1] = 3 is invalid: expected at least 4") != std::string::npos);
  FieldGrid flat = grid;
  flat.spacing_m[2] = 0.0;
  CHECK(message_of([&] {
          return TabulatedField(flat, ok);
        }).find("FieldGrid spacing_m[2] [m] = 0") != std::string::npos);
  CHECK(
      message_of([&] {
        return TabulatedField(grid, std::vector<Vec3>(7));
      }).find("TabulatedField field_A_m size = 7 is invalid: expected the grid's node count 120") !=
      std::string::npos);
  std::vector<Vec3> with_nan = ok;
  with_nan[17].y() = std::numeric_limits<double>::quiet_NaN();
  CHECK(message_of([&] {
          return TabulatedField(grid, with_nan);
        }).find("TabulatedField field_A_m[17] [A/m]") != std::string::npos);

  const UniformField uniform(Vec3(0, 0, 1e5));
  CHECK(message_of([&] {
          return TabulatedField::sample(uniform, kCellLo, kCellHi, -1e-6);
        }).find("TabulatedField::sample spacing_m [m] = -1e-06") != std::string::npos);
  CHECK(message_of([&] {
          return TabulatedField::sample(uniform, kCellHi, kCellLo, 1e-5);
        }).find("TabulatedField::sample hi_m[0] [m] = 0 is invalid: expected > lo_m[0] = 0.0001") !=
        std::string::npos);

  CHECK(
      message_of([&] { return TabulatedField::sample(uniform, kCellLo, kCellHi, 1e-7); })
          .find("TabulatedField::sample spacing_m [m] = 1e-07 is invalid: expected a spacing that "
                "gives at most 1e8 nodes") != std::string::npos);
  const TabulatedField table = TabulatedField::sample(uniform, kCellLo, kCellHi, 1e-5);
  CHECK((table.H(Vec3(5e-5, 5e-5, 5e-5)) - Vec3(0, 0, 1e5)).norm() <= 1e-10);  // uniform: exact
  const std::string outside = message_of([&] { return table.H(Vec3(5e-5, 1.2e-4, 5e-5)); });
  CHECK(outside.find("TabulatedField point x [m] = (5e-05, 0.00012, 5e-05) is invalid") !=
        std::string::npos);
  CHECK(outside.find("[0, 0.0001] x [0, 0.0001] x [0, 0.0001] m") != std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(message_of([&] {
          return table.grad_H(Vec3(nan, 0, 0));
        }).find("TabulatedField point x [m] = (nan") != std::string::npos);
}
