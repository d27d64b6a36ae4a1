#pragma once
// Shared helpers for the analysis tests: particle sets built by hand and the paper's cell.
#include <mrfluid/core/domain.hpp>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/integrate/pair_store.hpp>

#include <initializer_list>
#include <vector>

namespace analysis_test {

inline constexpr double radius_m = 5e-6;        // the paper's 10 um spheres
inline constexpr double diameter_m = 2 * radius_m;
inline constexpr double density_kg_m3 = 7870.0;
inline constexpr double box_m = 1e-4;           // the paper's 0.1 mm cube

/// The paper's cell: periodic in x and y, walls in z.
inline mrfluid::Domain paper_box() {
  return mrfluid::Domain{mrfluid::Vec3::Zero(), mrfluid::Vec3::Constant(box_m), {true, true, false}};
}
/// The same cell bounded on every axis (no periodic images).
inline mrfluid::Domain closed_box() {
  return mrfluid::Domain{mrfluid::Vec3::Zero(), mrfluid::Vec3::Constant(box_m), {false, false, false}};
}

inline mrfluid::Particles spheres(std::initializer_list<mrfluid::Vec3> positions,
                                  double radius = radius_m) {
  mrfluid::Particles p;
  for (const auto& x : positions) {
    mrfluid::ParticleSpec s;
    s.position_m = x;
    s.radius_m = radius;
    s.density_kg_m3 = density_kg_m3;
    p.add(s);
  }
  return p;
}

inline void add_sphere(mrfluid::Particles& p, const mrfluid::Vec3& x, double radius = radius_m,
                       const mrfluid::Vec3& v = mrfluid::Vec3::Zero()) {
  mrfluid::ParticleSpec s;
  s.position_m = x;
  s.velocity_m_s = v;
  s.radius_m = radius;
  s.density_kg_m3 = density_kg_m3;
  p.add(s);
}

/// Every pair (i < j) as a candidate record, as a neighbour list with unlimited range would give.
inline std::vector<mrfluid::PairRecord> every_pair(const mrfluid::Particles& p) {
  std::vector<mrfluid::PairRecord> records;
  for (mrfluid::Index i = 0; i < p.size(); ++i) {
    for (mrfluid::Index j = i + 1; j < p.size(); ++j) {
      records.push_back(mrfluid::PairRecord{i, j, p.id()[i], p.id()[j], mrfluid::Vec3::Zero()});
    }
  }
  return records;
}

}  // namespace analysis_test
