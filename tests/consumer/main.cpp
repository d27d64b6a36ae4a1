// A user's program: two spheres falling under a user-written gravity policy. Velocity Verlet is
// exact for a constant acceleration, so after n steps v_z = -g t and z = z0 - g t^2 / 2 to
// round-off; the program returns non-zero otherwise.
#include <mrfluid/core/domain.hpp>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <cstdio>

namespace {

/// Uniform gravity, a body force: F = m g (-z) [N]; g in m/s^2.
struct Gravity {
  double acceleration_m_s2 = 9.81;
  [[nodiscard]] mrfluid::BodyResult body_force(const mrfluid::Particles& particles,
                                               mrfluid::Index i,
                                               const mrfluid::StepContext& /*ctx*/) const {
    mrfluid::BodyResult result;
    result.force_N = mrfluid::Vec3(0.0, 0.0, -particles.mass()[i] * acceleration_m_s2);
    return result;
  }
};

}  // namespace

int main() {
  using mrfluid::Vec3;
  const mrfluid::Domain box{Vec3::Zero(), Vec3::Constant(1e-2), {true, true, false}};
  mrfluid::Particles particles;
  for (const double x : {2e-3, 7e-3}) {
    mrfluid::ParticleSpec sphere;
    sphere.position_m = Vec3(x, 5e-3, 9e-3);
    sphere.radius_m = 1e-4 * (x > 5e-3 ? 2.0 : 1.0);  // polydisperse
    sphere.density_kg_m3 = 7874.0;
    particles.add(sphere);
  }
  mrfluid::SimulationOptions options;
  options.time_step_s = 1e-4;
  mrfluid::Simulation<mrfluid::VelocityVerlet, mrfluid::neighbour::AllPairs,
                      mrfluid::Forces<Gravity>>
      sim{particles, box, mrfluid::Forces<Gravity>{Gravity{}}, options};
  sim.run(100);

  const double t = sim.time_s();
  const double g = 9.81;
  double error = 0.0;
  for (mrfluid::Index i = 0; i < sim.particles().size(); ++i) {
    error = std::fmax(error, std::fabs(sim.particles().velocity()[i].z() + g * t));
    error = std::fmax(error, std::fabs(sim.particles().position()[i].z() - (9e-3 - 0.5 * g * t * t)));
  }
  std::printf("mrfluid consumer: %zu spheres fell for %g s, largest error %.3g\n",
              static_cast<std::size_t>(sim.particles().size()), t, error);
  return error < 1e-12 ? 0 : 1;
}
