// Domain: minimum image, wrapping with image counters, validation.
#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/core/domain.hpp>

#include <limits>
#include <vector>

using mrfluid::Domain;
using mrfluid::ImageCount;
using mrfluid::Vec3;
using mrfluid::test::relative;

TEST_CASE("minimum image brings periodic components into [-L/2, L/2] and leaves bounded ones") {
  const Domain box{Vec3::Zero(), Vec3(1e-4, 2e-4, 1e-4), {true, true, false}};
  const Vec3 d = box.minimum_image(Vec3(0.9e-4, -1.5e-4, 0.9e-4));
  CHECK(d[0] == relative(-0.1e-4, 1e-12));
  CHECK(d[1] == relative(0.5e-4, 1e-12));
  CHECK(d[2] == 0.9e-4);  // z is bounded: untouched
}

TEST_CASE("wrapping counts images so the unwrapped position is continuous") {
  const Domain box{Vec3::Zero(), Vec3::Constant(1.0), {true, true, false}};
  Vec3 x(2.25, -0.5, 0.5);
  ImageCount image = ImageCount::Zero();
  const Vec3 unwrapped = x;
  box.wrap(x, image);
  CHECK(x[0] == doctest::Approx(0.25));
  CHECK(x[1] == doctest::Approx(0.5));
  CHECK(image[0] == 2);
  CHECK(image[1] == -1);
  CHECK((box.unwrap(x, image) - unwrapped).norm() < 1e-15);
}

TEST_CASE("an empty or inverted box is rejected, naming the axis and values") {
  CHECK_THROWS_WITH_AS(Domain(Vec3::Zero(), Vec3(1, 0, 1), {true, true, false}),
                       doctest::Contains("hi_m[1] = 0"), mrfluid::InvalidArgument);
  CHECK_THROWS_AS(Domain(Vec3::Zero(), Vec3(1, 1, -1), {true, true, false}), mrfluid::InvalidArgument);
  CHECK_THROWS_AS(Domain(Vec3::Zero(), Vec3(1, 1, NAN), {true, true, false}), mrfluid::InvalidArgument);
}

TEST_CASE("wrapping a non-finite or absurdly distant position leaves it for the finiteness check") {
  const Domain box{Vec3::Zero(), Vec3::Constant(1.0), {true, true, false}};
  Vec3 x(1e300, NAN, 0.5);
  ImageCount image = ImageCount::Zero();
  box.wrap(x, image);
  CHECK(image == ImageCount::Zero());
  CHECK(x[0] == 1e300);
}

TEST_CASE("all_finite screens every component, the tail of the flat array included") {
  for (const std::size_t n : {0UL, 1UL, 2UL, 3UL, 5UL, 8UL, 11UL}) {
    std::vector<Vec3> v(n, Vec3(1.0, -2.0, 1e300));
    CHECK(mrfluid::all_finite(v));
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity()}) {
          std::vector<Vec3> w = v;
          w[i][k] = bad;
          CHECK_MESSAGE(!mrfluid::all_finite(w), "n " << n << ", particle " << i << ", axis " << k);
        }
      }
    }
  }
}
