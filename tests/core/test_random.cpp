// The seeded generator and random packing: reference values, statistics, no overlaps.
#include <doctest/doctest.h>
#include <mrfluid/core/random.hpp>
#include <mrfluid/core/random_packing.hpp>

#include <cmath>
#include <vector>

using namespace mrfluid;

TEST_CASE("xoshiro256** and splitmix64 reproduce the published reference streams") {
  // Reference values from the authors' C code (computed independently with Python integers).
  std::uint64_t x = 0;
  CHECK(Random::splitmix64(x) == 0xe220a8397b1dcdafULL);
  Random rng = Random::from_state({1, 2, 3, 4});
  CHECK(rng.next() == 11520ULL);
  CHECK(rng.next() == 0ULL);
  CHECK(rng.next() == 1509978240ULL);
  CHECK(rng.next() == 1215971899390074240ULL);
  Random a(42), b(42), c(43);
  bool same = true, differs = false;
  for (int k = 0; k < 100; ++k) {
    const auto v = a.next();
    same = same && v == b.next();
    differs = differs || v != c.next();
  }
  CHECK(same);
  CHECK(differs);
}

TEST_CASE("uniform doubles lie in [0, 1) with the moments of a uniform distribution") {
  Random rng(7);
  const int n = 200000;
  double sum = 0.0, sum_sq = 0.0, lo = 1.0, hi = 0.0;
  for (int k = 0; k < n; ++k) {
    const double u = rng.uniform();
    sum += u;
    sum_sq += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  CHECK(lo >= 0.0);
  CHECK(hi < 1.0);
  // Mean 1/2 and variance 1/12; standard errors 6.5e-4 and 1.9e-4: tolerance of 5 sigma.
  CHECK(std::abs(sum / n - 0.5) < 5 * std::sqrt(1.0 / 12.0 / n));
  CHECK(std::abs(sum_sq / n - (sum / n) * (sum / n) - 1.0 / 12.0) < 5 * std::sqrt(1.0 / 180.0 / n));
}

TEST_CASE("random packing of the paper's cell: 362 spheres, no overlap, clear of the z faces") {
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};
  const std::vector<double> radii(362, 5e-6);
  const auto centres = random_packing(box, radii, {.seed = 1, .surface_clearance_m = 1e-7});
  REQUIRE(centres.size() == 362);
  double closest = 1.0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    CHECK(centres[i][2] >= 5e-6);
    CHECK(centres[i][2] <= 1e-4 - 5e-6);
    for (std::size_t j = i + 1; j < centres.size(); ++j) {
      closest = std::min(closest, box.minimum_image(centres[j] - centres[i]).norm());
    }
  }
  CHECK(closest >= 1e-5 + 1e-7);
  const auto again = random_packing(box, radii, {.seed = 1, .surface_clearance_m = 1e-7});
  CHECK(again[361] == centres[361]);
}

TEST_CASE("an impossible packing is refused with the count it reached") {
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-5), {true, true, true}};
  const std::vector<double> radii(20, 4e-6);
  CHECK_THROWS_WITH_AS(random_packing(box, radii, {.seed = 1, .attempts_per_sphere = 1000}),
                       doctest::Contains("number of spheres = 20"), InvalidArgument);
}
