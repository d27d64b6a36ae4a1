#pragma once
/// \file fluid_properties.hpp
/// The carrier fluid: density rho_f [kg/m^3] and dynamic viscosity mu [Pa s], required and
/// validated, with the derived quantities the fluid policies share.
///
///   kinematic viscosity     nu  = mu / rho_f                       [m^2/s]
///   displaced fluid mass    m_f = rho_f (4/3) pi a^3               [kg]
///   particle Reynolds no.   Re  = 2 |v - u| rho_f a / mu           (paper Eq. 8)
///   Stokes drag coefficient 6 pi mu a                              [kg/s]
///   Stokes rotational drag  8 pi mu a^3                            [kg m^2/s]
///
/// The paper's mineral oil (Table 1): rho_f = 828.5 kg/m^3, mu = 0.01 Pa s, nu = 1.207e-5 m^2/s.
/// The coupling is one-way (docs/fluid.md): the fluid's motion is prescribed by a flow policy and
/// the particles do not change it.

#include "mrfluid/core/constants.hpp"
#include "mrfluid/core/error.hpp"

#include <functional>

namespace mrfluid::fluid {

struct FluidProperties {
  double density_kg_m3 = 0.0;  ///< rho_f [kg/m^3], > 0
  double viscosity_Pa_s = 0.0; ///< dynamic viscosity mu [Pa s], > 0

  /// Throws InvalidArgument naming the first field that is not a finite number > 0.
  void validate() const {
    require_positive("FluidProperties::density_kg_m3", density_kg_m3);
    require_positive("FluidProperties::viscosity_Pa_s", viscosity_Pa_s);
  }

  /// Exactly the same properties (a policy's coefficient_inputs(), core/concepts.hpp).
  friend bool operator==(const FluidProperties& a, const FluidProperties& b) noexcept {
    return std::equal_to<>{}(a.density_kg_m3, b.density_kg_m3) && std::equal_to<>{}(a.viscosity_Pa_s, b.viscosity_Pa_s);
  }

  /// nu = mu / rho_f [m^2/s].
  [[nodiscard]] double kinematic_viscosity_m2_s() const noexcept {
    return viscosity_Pa_s / density_kg_m3;
  }
  /// Mass of fluid displaced by a sphere of radius a [kg]: rho_f (4/3) pi a^3.
  [[nodiscard]] double displaced_mass_kg(double radius_m) const noexcept {
    return density_kg_m3 * (4.0 / 3.0) * constants::pi * radius_m * radius_m * radius_m;
  }
  /// Re = 2 |w| rho_f a / mu for slip speed |w| [m/s] (paper Eq. 8, diameter-based).
  [[nodiscard]] double reynolds_number(double radius_m, double slip_speed_m_s) const noexcept {
    return 2.0 * slip_speed_m_s * density_kg_m3 * radius_m / viscosity_Pa_s;
  }
  /// Stokes translational drag coefficient 6 pi mu a [kg/s].
  [[nodiscard]] double stokes_drag_kg_s(double radius_m) const noexcept {
    return 6.0 * constants::pi * viscosity_Pa_s * radius_m;
  }
  /// Stokes rotational drag coefficient 8 pi mu a^3 [kg m^2/s].
  [[nodiscard]] double stokes_rotational_drag_kg_m2_s(double radius_m) const noexcept {
    return 8.0 * constants::pi * viscosity_Pa_s * radius_m * radius_m * radius_m;
  }
};

}  // namespace mrfluid::fluid
