// Hard case 1 (issue 8), strong fields: the stiffness the runaway detector recommends (its impact
// estimate, iterated over 0.05 ms windows from Table 1's spring until it stays quiet at 0.8% or
// asks for < 10% more) with the estimator's dt holds the largest overlap (pairs and walls) below
// 1% of a diameter over 1 ms: 1.0 T, the linear law. The run is in recommended_stiffness.hpp;
// the other fields and laws have their own files.
#include "recommended_stiffness.hpp"

#include <doctest/doctest.h>

using namespace hard_cases;

TEST_CASE(
    "strong fields, 1.0 T, linear law: the recommended stiffness and the estimator's dt hold "
    "overlaps below 1% of d for 1 ms") {
  check_stiff_run(recommended_stiffness_run(1.0, magnetic::LinearMagnetization{}), "1.0 T, linear");
}
