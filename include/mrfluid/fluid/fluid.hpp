#pragma once
/// \file fluid.hpp
/// Umbrella header of the fluid coupling (docs/fluid.md): flows, drag laws, added mass, the
/// Basset history force, rotational drag and lubrication.

#include "mrfluid/fluid/added_mass.hpp"
#include "mrfluid/fluid/couette_flow.hpp"
#include "mrfluid/fluid/drag.hpp"
#include "mrfluid/fluid/flow.hpp"
#include "mrfluid/fluid/fluid_properties.hpp"
#include "mrfluid/fluid/history_force.hpp"
#include "mrfluid/fluid/history_kernel.hpp"
#include "mrfluid/fluid/lubrication.hpp"
#include "mrfluid/fluid/rotational_drag.hpp"
#include "mrfluid/fluid/schiller_naumann.hpp"
#include "mrfluid/fluid/stokes_drag.hpp"
#include "mrfluid/fluid/wall_lubrication.hpp"
