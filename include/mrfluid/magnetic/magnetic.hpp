#pragma once
/// \file magnetic.hpp
/// Umbrella header of mrfluid's magnetics: field sources, magnetization laws, point-dipole
/// arithmetic, long-range treatments, and the two dipole models. docs/magnetics.md explains them.

#include "mrfluid/magnetic/cuboid_magnet.hpp"
#include "mrfluid/magnetic/dense_interaction_matrix.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_sum.hpp"
#include "mrfluid/magnetic/field_source.hpp"
#include "mrfluid/magnetic/fixed_induced_dipoles.hpp"
#include "mrfluid/magnetic/image_sum.hpp"
#include "mrfluid/magnetic/isolated_sum.hpp"
#include "mrfluid/magnetic/linear_magnetization.hpp"
#include "mrfluid/magnetic/magnetization.hpp"
#include "mrfluid/magnetic/minimum_image_sum.hpp"
#include "mrfluid/magnetic/mutual_dipoles.hpp"
#include "mrfluid/magnetic/mutual_solve.hpp"
#include "mrfluid/magnetic/near_field_correction.hpp"
#include "mrfluid/magnetic/near_field_update.hpp"
#include "mrfluid/magnetic/periodic_field.hpp"
#include "mrfluid/magnetic/runaway_overlap.hpp"
#include "mrfluid/magnetic/saturating_magnetization.hpp"
#include "mrfluid/magnetic/slab_ewald.hpp"
#include "mrfluid/magnetic/slab_ewald_sum.hpp"
#include "mrfluid/magnetic/slab_ewald_table.hpp"
#include "mrfluid/magnetic/tensor_gradient.hpp"
#include "mrfluid/magnetic/volume_averaged_dipole.hpp"
#include "mrfluid/magnetic/wall_image_sum.hpp"
