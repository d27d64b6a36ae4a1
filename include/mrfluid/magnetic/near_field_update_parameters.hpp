#pragma once
/// \file near_field_update_parameters.hpp
/// NearFieldUpdate's parameters and the near pair it records at each solve
/// (near_field_update.hpp).

#include "mrfluid/core/error.hpp"
#include "mrfluid/core/serialization.hpp"
#include "mrfluid/core/types.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

namespace mrfluid::magnetic {

struct NearFieldUpdateParameters {
  double reach_gap_m = 0.0;  ///< surface gap [m] within which a pair is updated, >= 0 (0: none)
  int moment_sweeps = 2;     ///< Jacobi sweeps of the near block per step, [0, 16]
  /// Each step's sweeps start from the last step's moments (true; with at least 2 sweeps and
  /// none refused since the solve) or from the solve's (false).
  bool continue_sweeps = true;
  /// Surface gap [m] within which a near pair also enters the sweeps, in [0, reach_gap_m]; < 0
  /// (the default): all of them. Pairs beyond it keep their field on each other's moments at
  /// the solve's, while their forces follow the updated moments and separations.
  double moment_reach_gap_m = -1.0;
  /// Every this many steps after a solve, the far field of the moments' change since the solve
  /// (G of the slow MutualDipoles times it, less the sweep pairs' share) enters the moments'
  /// rest field, in [0, 1e6]; 0: never (the far pairs and images keep the solve's field).
  int far_field_interval_steps = 0;
  /// With far_field_interval_steps > 0: at each of those steps the far pairs' and images'
  /// forces follow the moments' change too (the Sum's force pass at the solve's positions, less
  /// the near pairs' share; true), or keep the solve's (false).
  bool far_forces = true;
  /// With far_field_interval_steps > 0: at each of those steps the far pairs' and images' field
  /// on the moments also follows the particles' motion since the solve, to first order (the
  /// Sum's `add_motion_field`, less the sweep pairs' share), instead of the rest field's
  /// extrapolation along the last two solves (false, the default).
  bool far_motion = false;

  void validate() const {
    require_non_negative("NearFieldUpdateParameters::reach_gap_m", reach_gap_m);
    if (std::isnan(moment_reach_gap_m) || moment_reach_gap_m > reach_gap_m) {
      throw InvalidArgument("NearFieldUpdateParameters::moment_reach_gap_m", mrfluid::detail::format_value(moment_reach_gap_m),
                            "a surface gap [m] in [0, reach_gap_m = " + mrfluid::detail::format_value(reach_gap_m) +
                                "], or < 0 for all near pairs");
    }
    if (moment_sweeps < 0 || moment_sweeps > 16) {
      throw InvalidArgument("NearFieldUpdateParameters::moment_sweeps", std::to_string(moment_sweeps),
                            "an integer in [0, 16]");
    }
    if (far_field_interval_steps < 0 || far_field_interval_steps > 1000000) {
      throw InvalidArgument("NearFieldUpdateParameters::far_field_interval_steps", std::to_string(far_field_interval_steps),
                            "an integer in [0, 1000000] (0: off)");
    }
    if (far_motion && far_field_interval_steps == 0) {
      throw InvalidArgument("NearFieldUpdateParameters::far_motion", "true",
                            "false unless far_field_interval_steps > 0 (it is 0)");
    }
  }
};

/// A near pair as recorded at the last solve.
struct NearFieldPair {
  std::uint32_t i = 0, j = 0;
  Vec3 reference_separation_m = Vec3::Zero();  ///< r^0_ij = x_j - x_i (minimum image) [m]
  Vec3 solve_force_on_i_N = Vec3::Zero();      ///< F_ij(m^0_i, m^0_j, r^0_ij) [N]
  /// F_ij at this solve less F_ij at the solve before (its moments and separation) [N]; zero
  /// without that solve
  Vec3 force_change_on_i_N = Vec3::Zero();
  double solve_energy_J = 0.0;                 ///< U_ij(m^0_i, m^0_j, r^0_ij) [J]
};

}  // namespace mrfluid::magnetic

template <>
struct mrfluid::bitwise_serializable<mrfluid::magnetic::NearFieldPair> : std::true_type {};

