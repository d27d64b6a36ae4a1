#pragma once
/// \file constants.hpp
/// Physical and mathematical constants (SI).

namespace mrfluid::constants {

inline constexpr double pi = 3.14159265358979323846;

/// Vacuum permeability [N/A^2 = T m/A]. Since the 2019 SI redefinition mu0 is measured; this is the
/// CODATA 2018 value, which differs from 4 pi 1e-7 by 5.5e-10 relative.
inline constexpr double mu0 = 1.25663706212e-6;

/// Riemann zeta(3) (Apery's constant), which appears in infinite dipole-chain sums.
inline constexpr double zeta3 = 1.2020569031595942854;

}  // namespace mrfluid::constants
