#pragma once
/// \file energy_ledger.hpp
/// A flat view of core/energy.hpp's EnergyLedger for time-series output, and its closure error.
///
/// Closure (core/energy.hpp): total = kinetic + stored + dissipated - drag work - boundary work
/// stays at its initial value up to the integration error. The relative closure error is
///   (total_now - total_initial) / scale,
///   scale = max(|total_initial|, |kinetic| + |stored| + |dissipated| + |drag work| + |boundary work|)
/// (the terms taken now), so that it stays meaningful when the total itself is near zero; 0 when
/// every term is zero.

#include "mrfluid/core/energy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

namespace mrfluid::analysis {

/// Column names of energy_ledger_values, in order (all in joules).
inline constexpr std::array<std::string_view, 9> energy_ledger_columns{
    "kinetic_translational_J", "kinetic_rotational_J", "kinetic_added_mass_J",
    "stored_J",                "dissipated_J",         "drag_work_J",
    "boundary_work_J",         "kinetic_J",            "total_J"};

/// The ledger's terms and totals [J], in the order of energy_ledger_columns.
[[nodiscard]] inline std::array<double, 9> energy_ledger_values(const EnergyLedger& e) noexcept {
  return {e.kinetic_translational_J, e.kinetic_rotational_J, e.kinetic_added_mass_J,
          e.stored_J,                e.dissipated_J,         e.drag_work_J,
          e.boundary_work_J,         e.kinetic_J(),          e.total_J()};
}

/// The relative closure error of the ledger since `initial` (see the file comment).
[[nodiscard]] inline double energy_closure_error_rel(const EnergyLedger& initial,
                                                     const EnergyLedger& now) noexcept {
  const double terms = std::abs(now.kinetic_J()) + std::abs(now.stored_J) +
                       std::abs(now.dissipated_J) + std::abs(now.drag_work_J) +
                       std::abs(now.boundary_work_J);
  const double scale = std::max(std::abs(initial.total_J()), terms);
  return scale > 0.0 ? (now.total_J() - initial.total_J()) / scale : 0.0;
}

}  // namespace mrfluid::analysis
