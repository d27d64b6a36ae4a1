#pragma once
/// \file periodic_field.hpp
/// The magnets' field in a periodic cell (Magnetics II, part 5).
///
/// The paper's magnets (0.2 mm wide, over a 0.1 mm periodic cell) give a field that is not
/// periodic: 5 um above the lower wall at J = 0.3 T, B_x = -0.0165 T at x = 0 and +0.0165 T at
/// x = 0.1 mm. The dipole models evaluate every source at the particle's wrapped position (the
/// paper's model), so a particle crossing a periodic face sees the field jump from H(L, y, z) to
/// H(0, y, z). For the paper's magnets, centred over the cell, the field is mirror-symmetric
/// about x = L/2 (and y = L/2): H_x and grad are mirrored, |H| is not changed, so a lone
/// induced sphere's energy -(mu0/2) alpha |H|^2 is continuous across the face and the work of
/// the field force over one traversal of the cell is zero; its moment's x-component flips (an
/// angle 2 atan(H_x/H_z), 15 degrees there). A cluster that straddles the face is not mirrored
/// as a whole, so its energy U = -(mu0/2) sum m . H_ext jumps as a member crosses (a pair side by
/// side 5 um above the wall at 0.3 T: -8.6e-14 J, 0.45% of its |U|; tests/magnetic/
/// test_periodic_field.cpp). Magnets not centred over the
/// cell make even a lone sphere gain or lose -(mu0/2) alpha (|H(0)|^2 - |H(L)|^2) per crossing.
///
/// The periodic alternative is a uniform field equal to the field at the cell centre:
/// `uniform_centre_field(sources, domain)` (UniformField, zero gradient: no force on a lone
/// sphere, no jumps, and the chains' attraction alone).

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/magnetic/field_source.hpp"

namespace mrfluid::magnetic {

/// UniformField(H(centre of the domain)) [A/m] of any source.
template <FieldSource Sources>
[[nodiscard]] UniformField uniform_centre_field(const Sources& sources, const Domain& domain) {
  return UniformField(Vec3(sources.H(0.5 * (domain.lo() + domain.hi()))));
}

}  // namespace mrfluid::magnetic
