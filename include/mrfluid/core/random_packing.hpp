#pragma once
/// \file random_packing.hpp
/// Random non-overlapping placement of spheres in a domain (random sequential addition), from a
/// seed, identical on every platform (core/random.hpp). Periodic axes use the minimum image;
/// bounded axes keep each sphere a clearance away from the faces (where the walls are).

#include "mrfluid/core/domain.hpp"
#include "mrfluid/core/error.hpp"
#include "mrfluid/core/random.hpp"
#include "mrfluid/core/types.hpp"

#include <span>
#include <string>
#include <vector>

namespace mrfluid {

struct RandomPackingOptions {
  std::uint64_t seed = 1;
  double surface_clearance_m = 0.0;  ///< minimum surface gap between spheres and to bounded faces
  std::size_t attempts_per_sphere = 100000;
};

/// Centres [m] for spheres of the given radii, placed in the given order. Throws InvalidArgument
/// when a sphere cannot be placed (the requested packing is too dense for sequential addition).
inline std::vector<Vec3> random_packing(const Domain& domain, std::span<const double> radii_m,
                                        const RandomPackingOptions& options) {
  require_non_negative("RandomPackingOptions::surface_clearance_m", options.surface_clearance_m);
  Random rng(options.seed);
  std::vector<Vec3> centres;
  centres.reserve(radii_m.size());
  for (std::size_t n = 0; n < radii_m.size(); ++n) {
    const double a = radii_m[n];
    require_positive("random_packing radius_m[" + std::to_string(n) + "]", a);
    Vec3 lo = domain.lo(), hi = domain.hi();
    for (int k = 0; k < 3; ++k) {
      if (!domain.periodic(k)) {
        lo[k] += a + options.surface_clearance_m;
        hi[k] -= a + options.surface_clearance_m;
        if (!(hi[k] > lo[k])) {
          throw InvalidArgument("random_packing radius_m[" + std::to_string(n) + "]",
                                detail::format_value(a),
                                "a sphere that fits between the bounded faces of axis " +
                                    std::to_string(k) + " (box length " +
                                    detail::format_value(domain.length()[k]) + " m)");
        }
      }
    }
    bool placed = false;
    for (std::size_t attempt = 0; attempt < options.attempts_per_sphere && !placed; ++attempt) {
      // One draw per statement: the order in which a constructor's arguments are evaluated is
      // unspecified (g++ goes right to left, clang++ left to right), so Vec3(draw, draw, draw)
      // gave each compiler other particles. z, y, x is the order g++ used, so seeds keep the
      // particles they had in g++ builds.
      const double draw_z = rng.uniform(lo[2], hi[2]);
      const double draw_y = rng.uniform(lo[1], hi[1]);
      const double draw_x = rng.uniform(lo[0], hi[0]);
      const Vec3 x(draw_x, draw_y, draw_z);
      placed = true;
      for (std::size_t m = 0; m < centres.size() && placed; ++m) {
        const double reach = a + radii_m[m] + options.surface_clearance_m;
        placed = domain.minimum_image(x - centres[m]).squaredNorm() >= reach * reach;
      }
      if (placed) centres.push_back(x);
    }
    if (!placed) {
      throw InvalidArgument("random_packing number of spheres", std::to_string(radii_m.size()),
                            "at most " + std::to_string(n) +
                                " for this box and clearance (sequential addition jammed)");
    }
  }
  return centres;
}

}  // namespace mrfluid
