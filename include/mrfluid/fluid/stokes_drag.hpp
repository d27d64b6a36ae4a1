#pragma once
/// \file stokes_drag.hpp
/// Stokes drag on a sphere of radius a [m] in a fluid of viscosity mu [Pa s], slip w = v - u:
///   F = -6 pi mu a w,   gamma = 6 pi mu a [kg/s]   (Stokes 1851; the Re -> 0 limit of paper Eq. 7)
/// Linear, so the kick integrates it exactly: relaxation time tau = m_eff / (6 pi mu a).
/// Valid for Re = 2 |w| rho_f a / mu << 1 (the paper's particles: Re ~ 1e-2 or less).
///
///   fluid::StokesDrag<>                       // still fluid
///   fluid::StokesDrag<fluid::CouetteFlow>     // relative to simple shear

#include "mrfluid/fluid/drag.hpp"

namespace mrfluid::fluid {

/// The Stokes drag law (use through Drag<Stokes, Flow> or StokesDrag<Flow>).
struct Stokes {
  static constexpr bool is_linear = true;
  [[nodiscard]] DragCoefficient coefficient(double radius_m, double, const FluidProperties& f) const noexcept {
    return DragCoefficient{f.stokes_drag_kg_s(radius_m), 0.0};
  }
};

template <BackgroundFlow Flow = StillFluid>
using StokesDrag = Drag<Stokes, Flow>;

static_assert(DragLaw<Stokes> && ProvidesLinearDrag<StokesDrag<>>);

}  // namespace mrfluid::fluid
