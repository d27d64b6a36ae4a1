// Particles: derived quantities and validation of every field.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/core/particles.hpp>

#include <cmath>

using namespace mrfluid;
using mrfluid::test::relative;

TEST_CASE("mass and moment of inertia follow from radius and density") {
  Particles p;
  p.add({.position_m = Vec3::Zero(), .radius_m = 5e-6, .density_kg_m3 = 7870.0});
  const double mass = 7870.0 * 4.0 / 3.0 * constants::pi * std::pow(5e-6, 3);
  CHECK(p.mass()[0] == relative(mass, 1e-14));
  CHECK(p.inertia()[0] == relative(0.4 * mass * 25e-12, 1e-14));
  CHECK(p.id()[0] == 0);
}

TEST_CASE("polydisperse particles keep their own radii; ids are permanent across reordering") {
  Particles p;
  for (int k = 0; k < 4; ++k) {
    p.add({.position_m = Vec3(k, 0, 0), .radius_m = 1.0 + k, .density_kg_m3 = 1.0});
  }
  CHECK(p.max_radius() == 4.0);
  const std::vector<Index> order{3, 1, 0, 2};
  p.reorder(order);
  CHECK(p.id()[0] == 3);
  CHECK(p.radius()[0] == 4.0);
  CHECK(p.position()[3][0] == 2.0);
  CHECK(p.max_radius() == 4.0);  // kept, not rescanned: reordering changes no radius
  const std::vector<Index> not_a_permutation{0, 0, 1, 2};
  CHECK_THROWS_AS(p.reorder(not_a_permutation), InvalidArgument);
}

TEST_CASE("bad particles are refused with the field and its value") {
  Particles p;
  CHECK_THROWS_WITH_AS(p.add({.position_m = Vec3::Zero(), .radius_m = -1e-6, .density_kg_m3 = 1}),
                       doctest::Contains("radius_m = -1e-06"), InvalidArgument);
  CHECK_THROWS_WITH_AS(p.add({.position_m = Vec3::Zero(), .radius_m = 1e-6}),
                       doctest::Contains("density_kg_m3"), InvalidArgument);
  CHECK_THROWS_WITH_AS(p.add({.position_m = Vec3(0, NAN, 0), .radius_m = 1e-6, .density_kg_m3 = 1}),
                       doctest::Contains("position_m"), InvalidArgument);
  CHECK_THROWS_WITH_AS(p.add({.position_m = Vec3::Zero(), .radius_m = 1e-6, .density_kg_m3 = 1,
                              .relative_permeability = 0.5}),
                       doctest::Contains("relative_permeability = 0.5"), InvalidArgument);
  CHECK(p.size() == 0);
}

TEST_CASE("a particle outside a bounded axis is refused; periodic axes accept anything") {
  const Domain box{Vec3::Zero(), Vec3::Constant(1.0), {true, true, false}};
  Particles p;
  p.add({.position_m = Vec3(5.0, -3.0, 0.5), .radius_m = 0.1, .density_kg_m3 = 1});
  CHECK_NOTHROW(p.validate(box));
  p.add({.position_m = Vec3(0.5, 0.5, 1.5), .radius_m = 0.1, .density_kg_m3 = 1});
  CHECK_THROWS_WITH_AS(p.validate(box), doctest::Contains("particle 1 position_m"), InvalidArgument);
}

TEST_CASE("checkpoint round trip is bit-identical") {
  Particles p;
  p.add({.position_m = Vec3(0.1, 0.2, 0.3), .velocity_m_s = Vec3(1, 2, 3), .radius_m = 0.5,
         .density_kg_m3 = 2});
  OutArchive out;
  p.save(out);
  Particles q;
  InArchive in(out.bytes());
  q.load(in);
  CHECK(in.at_end());
  CHECK(q.position()[0] == p.position()[0]);
  CHECK(q.velocity()[0] == p.velocity()[0]);
  CHECK(q.mass()[0] == p.mass()[0]);
  CHECK(q.max_radius() == 0.5);  // derived from the radii read back
  CHECK(q.add({.position_m = Vec3::Zero(), .radius_m = 1, .density_kg_m3 = 1}) == 1);
  CHECK(q.id()[1] == 1);
}
