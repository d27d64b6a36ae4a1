// dem_settling: a few hundred 10 um iron spheres settling under gravity onto the lower of two
// walls, in the paper's 0.1 mm cell (periodic in x and y, walls at the z bounds), with the
// paper's Table 1 contact law (k = 3 N/m, c = 1e-6 N s/m, mu = 0.5, k_s = k_n, c_s = c_n) and its
// time step, 1e-7 s. Prints a short summary: particles, steps, wall-clock time, mean height,
// largest overlap and the closure of the energy ledger.
//
// Two small laws are defined here, as a user would (no library file involved):
//   * Gravity: F = m g, with the potential energy m g (z - z_floor) for the ledger;
//   * StokesDrag: the linear drag gamma = 6 pi mu a towards a still fluid, given through the
//     `linear_drag` hook so the integrator treats it exactly. The viscosity is air's
//     (1.8e-5 Pa s): the spheres settle at about 2 cm/s and the bed forms within a few ms.
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/cell_list.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace mrfluid;

/// Uniform gravity g [m/s^2] along -z, potential energy measured from z_floor_m [m].
struct Gravity {
  double g_m_s2 = 9.81;
  double z_floor_m = 0.0;
  [[nodiscard]] BodyResult body_force(const Particles& p, Index i, const StepContext&) const {
    BodyResult r;
    r.force_N = Vec3(0.0, 0.0, -p.mass()[i] * g_m_s2);
    r.stored_energy_J = p.mass()[i] * g_m_s2 * (p.position()[i][axis::z] - z_floor_m);
    return r;
  }
};

/// Stokes drag of a sphere in a still fluid of viscosity mu [Pa s]: translational 6 pi mu a,
/// rotational 8 pi mu a^3.
struct StokesDrag {
  double viscosity_Pa_s = 1.8e-5;
  [[nodiscard]] LinearDrag linear_drag(const Particles& p, Index i, const StepContext&) const {
    const double a = p.radius()[i];
    return LinearDrag{6.0 * constants::pi * viscosity_Pa_s * a,
                      8.0 * constants::pi * viscosity_Pa_s * a * a * a, Vec3::Zero(), Vec3::Zero()};
  }
};

int main() {
  constexpr std::size_t count = 300;
  constexpr double radius_m = 5e-6;       // 10 um diameter (Table 1)
  constexpr double density_kg_m3 = 7870;  // carbonyl iron (Table 1)
  constexpr double time_step_s = 1e-7;    // Table 1
  constexpr double duration_s = 8e-3;
  const Domain box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};

  // The Table 1 contact law, passed explicitly: the library has no default contact parameters.
  const contact::LinearSpringDashpot::Parameters law{.normal_stiffness_N_m = 3.0,
                                                     .normal_damping_N_s_m = 1e-6,
                                                     .tangential_stiffness_N_m = 3.0,
                                                     .tangential_damping_N_s_m = 1e-6,
                                                     .friction_coefficient = 0.5};

  // Spheres at random, non-overlapping, at least 1 um from each other and the walls, at rest.
  const std::vector<double> radii(count, radius_m);
  const std::vector<Vec3> centres =
      random_packing(box, radii, RandomPackingOptions{.seed = 2025, .surface_clearance_m = 1e-6});
  Particles particles;
  for (const Vec3& x : centres) {
    particles.add({.position_m = x, .radius_m = radius_m, .density_kg_m3 = density_kg_m3});
  }

  using Search = neighbour::VerletList<neighbour::CellList>;
  using Physics = Forces<contact::LinearSpringDashpot, contact::PlaneWalls, Gravity, StokesDrag>;
  Simulation<VelocityVerlet, Search, Physics> sim{
      std::move(particles), box,
      Physics{contact::LinearSpringDashpot{law}, contact::PlaneWalls{law, box}, Gravity{},
              StokesDrag{}},
      SimulationOptions{.time_step_s = time_step_s}, Search{1e-6}};

  const EnergyLedger start = sim.energy();
  double largest_overlap_m = 0.0;
  auto track_overlap = [&](const Snapshot& s) {
    const auto x = s.particles.position();
    const auto r = s.particles.radius();
    for (const PairRecord& pair : s.pairs) {
      const double distance = s.domain.minimum_image(x[pair.j] - x[pair.i]).norm();
      largest_overlap_m = std::max(largest_overlap_m, r[pair.i] + r[pair.j] - distance);
    }
    for (Index i = 0; i < s.particles.size(); ++i) {
      largest_overlap_m = std::max(largest_overlap_m, r[i] - (x[i][axis::z] - box.lo()[axis::z]));
      largest_overlap_m = std::max(largest_overlap_m, r[i] - (box.hi()[axis::z] - x[i][axis::z]));
    }
  };
  auto progress = [](const Snapshot& s) {
    double mean_z = 0.0, kinetic = s.energy.kinetic_J();
    for (const Vec3& x : s.particles.position()) mean_z += x[axis::z];
    std::printf("  t = %4.1f ms  mean height %5.1f um  kinetic energy %.3e J\n", s.time_s * 1e3,
                1e6 * mean_z / static_cast<double>(s.particles.size()), kinetic);
  };

  const auto steps = static_cast<std::uint64_t>(std::llround(duration_s / time_step_s));
  std::printf(
      "dem_settling: %zu spheres of %.0f um settling in a %.0f um cell (periodic x, y; walls "
      "in z), dt = %.0e s, %llu steps\n",
      count, 2e6 * radius_m, 1e6 * box.length()[0], time_step_s,
      static_cast<unsigned long long>(steps));
  const auto clock_start = std::chrono::steady_clock::now();
  sim.run(steps, every(100, track_overlap), every(steps / 4, progress));
  const double wall_clock_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();

  const EnergyLedger end = sim.energy();
  double mean_z = 0.0, top = 0.0;
  for (const Vec3& x : sim.particles().position()) {
    mean_z += x[axis::z];
    top = std::max(top, x[axis::z]);
  }
  mean_z /= static_cast<double>(count);
  const double closure = end.total_J() - start.total_J();
  std::printf("particles          %zu\n", count);
  std::printf("steps              %llu (%.1f ms simulated)\n",
              static_cast<unsigned long long>(sim.step_count()), 1e3 * sim.time_s());
  std::printf("wall-clock         %.2f s (%.2f us per step)\n", wall_clock_s,
              1e6 * wall_clock_s / static_cast<double>(steps));
  std::printf("mean height        %.2f um (%.2f radii; highest centre %.2f um)\n", 1e6 * mean_z,
              mean_z / radius_m, 1e6 * top);
  std::printf("largest overlap    %.3e m (%.4f R), sampled every 100 steps\n", largest_overlap_m,
              largest_overlap_m / radius_m);
  std::printf("energy ledger      start: kinetic %.4e J, stored %.4e J (gravity + springs)\n",
              start.kinetic_J(), start.stored_J);
  std::printf(
      "                   end:   kinetic %.4e J, stored %.4e J, dissipated by contacts "
      "%.4e J, drag work %.4e J, wall work %.4e J\n",
      end.kinetic_J(), end.stored_J, end.dissipated_J, end.drag_work_J, end.boundary_work_J);
  std::printf(
      "                   closure (total now - total at start) %.3e J = %.2e of the "
      "initial potential energy\n",
      closure, std::abs(closure) / start.stored_J);
  return 0;
}
