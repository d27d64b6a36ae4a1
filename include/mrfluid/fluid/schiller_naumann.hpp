#pragma once
/// \file schiller_naumann.hpp
/// The paper's drag law, Eqs. (6)-(8) (Schiller & Naumann 1933, as in DEM-CFD practice):
///   Re  = 2 |w| rho_f a / mu                                   (Eq. 8), w = v - u [m/s]
///   C_D = 24 / Re (1 + 0.15 Re^0.687)  for Re < 1000,  0.44 otherwise   (Eq. 7)
///   F   = -(1/2) pi C_D a^2 rho_f |w| w                        (vector form of Eq. 6, first term)
/// so that gamma = F / |w| = 6 pi mu a (1 + 0.15 Re^0.687) [kg/s] below Re = 1000 (continuous at
/// Re -> 0, where it is Stokes drag) and (1/2) pi 0.44 a^2 rho_f |w| above. The law jumps by 0.35%
/// at Re = 1000 (C_D = 0.4385 below, 0.44 above), as written in the paper.
/// Log-slope q = d ln gamma / d ln |w| = 0.687 * 0.15 Re^0.687 / (1 + 0.15 Re^0.687) (< 0.687)
/// below Re = 1000, 1 above; drag.hpp uses it for the tangent (Newton) linearisation.
///
///   fluid::SchillerNaumannDrag<>                    // still fluid
///   fluid::Drag<fluid::SchillerNaumann, fluid::CouetteFlow>

#include "mrfluid/core/constants.hpp"
#include "mrfluid/fluid/drag.hpp"

#include <cmath>

namespace mrfluid::fluid {

/// The Schiller-Naumann drag law (use through Drag<SchillerNaumann, Flow>).
struct SchillerNaumann {
  static constexpr double newton_regime_reynolds = 1000.0;  ///< Re above which C_D = 0.44
  static constexpr double newton_drag_coefficient = 0.44;

  [[nodiscard]] DragCoefficient coefficient(double radius_m, double slip_speed_m_s,
                                            const FluidProperties& f) const noexcept {
    const double re = f.reynolds_number(radius_m, slip_speed_m_s);
    if (re < newton_regime_reynolds) {
      const double correction = 0.15 * std::pow(re, 0.687);
      return DragCoefficient{f.stokes_drag_kg_s(radius_m) * (1.0 + correction),
                             0.687 * correction / (1.0 + correction)};
    }
    return DragCoefficient{0.5 * constants::pi * newton_drag_coefficient * radius_m * radius_m *
                               f.density_kg_m3 * slip_speed_m_s,
                           1.0};
  }
};

template <BackgroundFlow Flow = StillFluid>
using SchillerNaumannDrag = Drag<SchillerNaumann, Flow>;

static_assert(DragLaw<SchillerNaumann> && ProvidesLinearDrag<SchillerNaumannDrag<>>);

}  // namespace mrfluid::fluid
