// Hard case 5 (issue 8): degenerate inputs to the paper's physics (Table 1 contact with the walls,
// Schiller-Naumann drag, added mass, rotational drag, mutual dipoles in the slab Ewald sum, the
// runaway detector; hard_cases_support.hpp), each with its documented outcome:
//  - zero particles and one particle run (one: its moment is alpha H_ext with the isolated sum);
//  - a particle exactly on a periodic face is wrapped (image counter +1, same unwrapped position),
//    and a contact across the face acts through the minimum image with F = k delta;
//  - a sphere touching a wall at t = 0 feels nothing, one pressed into it k delta, one whose
//    centre lies on the wall stops the run with the wall error;
//  - two particles at the same position, and a box thinner than one diameter: clear errors;
//  - a particle that tunnels through a wall: a SimulationError with the step and its id.
#include "approx.hpp"
#include "hard_cases_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/magnetic/isolated_sum.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <string>

using namespace hard_cases;
using mrfluid::test::relative;

namespace {

constexpr double kCell_m = 1e-4;
const Domain kPaperCell{Vec3::Zero(), Vec3::Constant(kCell_m), {true, true, false}};

using PaperMagnetics = StrongFieldMagnetics<magnetic::LinearMagnetization>;
using PaperPhysics =
    Forces<contact::LinearSpringDashpot, contact::PlaneWalls, fluid::SchillerNaumannDrag<>,
           fluid::AddedMass<>, fluid::RotationalDrag<>, PaperMagnetics, Detector>;
using PaperSim = Simulation<VelocityVerlet, neighbour::VerletList<>, PaperPhysics>;

PaperPhysics paper_physics(const Domain& box, double polarization_T = 0.3) {
  const auto law = table1_contact();
  return PaperPhysics{contact::LinearSpringDashpot{law},
                      contact::PlaneWalls{law, box},
                      fluid::SchillerNaumannDrag<>{kOil},
                      fluid::AddedMass<>{kOil},
                      fluid::RotationalDrag<>{kOil},
                      PaperMagnetics{magnetic::paper_magnets(polarization_T)},
                      Detector{}};
}
PaperSim paper_sim(Particles p, const Domain& box = kPaperCell) {
  return PaperSim{std::move(p),
                  box,
                  paper_physics(box),
                  {.time_step_s = kTableTimeStep_s},
                  neighbour::VerletList<>{0.1 * kRadius_m}};
}
Index add_iron(Particles& p, const Vec3& x, const Vec3& v = Vec3::Zero()) {
  return p.add({.position_m = x,
                .velocity_m_s = v,
                .radius_m = kRadius_m,
                .density_kg_m3 = kIronDensity_kg_m3,
                .relative_permeability = kIronPermeability});
}

}  // namespace

TEST_CASE("degenerate: zero particles and one particle run with the paper's physics") {
  PaperSim empty = paper_sim(Particles{});
  empty.run(20);
  CHECK(empty.step_count() == 20);
  CHECK(empty.energy().total_J() == 0.0);

  Particles one;
  add_iron(one, Vec3(5e-5, 5e-5, 1e-5));
  PaperSim sim = paper_sim(one);
  sim.run(100);
  CHECK(all_finite(sim.particles()));
  CHECK(sim.forces().get<5>().last_solve().converged);
  // Pulled toward the nearer (lower) magnet (docs/magnetics.md).
  CHECK(sim.particles().velocity()[0].z() < 0.0);

  // With the isolated sum a lone sphere's moment is exactly alpha H_ext (no other dipoles).
  using Isolated = magnetic::MutualDipoles<magnetic::CuboidMagnets, magnetic::LinearMagnetization,
                                           magnetic::IsolatedSum<magnetic::VolumeAveragedDipole>>;
  const auto magnets = magnetic::paper_magnets(0.3);
  Simulation<VelocityVerlet, neighbour::AllPairs, Forces<Isolated>> lone{
      one, kPaperCell, Forces<Isolated>{Isolated{magnets}}, {.time_step_s = kTableTimeStep_s}};
  const double beta = (kIronPermeability - 1) / (kIronPermeability + 2);
  const double alpha = 4.0 * constants::pi * std::pow(kRadius_m, 3) * beta;
  const Vec3 expected = alpha * magnets.H(one.position()[0]);
  CHECK((lone.particles().magnetic_moment()[0] - expected).norm() <= 1e-12 * expected.norm());
}

TEST_CASE(
    "degenerate: a particle exactly on a periodic face is wrapped; a contact across the face acts "
    "through it") {
  Particles p;
  add_iron(p, Vec3(kCell_m, 5e-5, 5e-5));  // on the upper x face: wraps to x = 0
  const double overlap = 0.01 * 2 * kRadius_m;
  add_iron(p, Vec3(kCell_m - (2 * kRadius_m - overlap), 5e-5, 5e-5));  // touches it across the face
  add_iron(p, Vec3(0.0, 0.0, 5e-5));  // on the lower x and y faces: stays, image 0
  using Physics = Forces<contact::LinearSpringDashpot>;
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> sim{
      p,
      kPaperCell,
      Physics{contact::LinearSpringDashpot{table1_contact()}},
      {.time_step_s = kTableTimeStep_s}};
  const Particles& s = sim.particles();
  CHECK(s.position()[0].x() == 0.0);
  CHECK(s.image()[0].x() == 1);
  CHECK((s.unwrapped_position(0, sim.domain()) - p.position()[0]).norm() == 0.0);
  CHECK(s.position()[2].x() == 0.0);
  CHECK(s.image()[2].x() == 0);
  // Initial evaluation (dt = 0, at rest): the spring alone, F = k delta, pushing 0 to +x, 1 to -x.
  CHECK(s.force()[0].x() == relative(kTableStiffness_N_m * overlap, 1e-9));
  CHECK(s.force()[1].x() == relative(-kTableStiffness_N_m * overlap, 1e-9));
  sim.run(200);
  CHECK(all_finite(sim.particles()));
  CHECK(sim.particles().velocity()[0].x() > 0.0);
}

TEST_CASE("degenerate: spheres touching, pressed into, and centred on a wall at t = 0") {
  const auto law = table1_contact();
  using Physics = Forces<contact::PlaneWalls>;
  using Sim = Simulation<VelocityVerlet, neighbour::AllPairs, Physics>;
  Particles p;
  add_iron(p, Vec3(5e-5, 5e-5, kRadius_m));                   // touching the lower wall
  add_iron(p, Vec3(2e-5, 2e-5, kCell_m - 0.99 * kRadius_m));  // 1% of a radius into the upper one
  Sim sim{p,
          kPaperCell,
          Physics{contact::PlaneWalls{law, kPaperCell}},
          {.time_step_s = kTableTimeStep_s}};
  CHECK(sim.particles().force()[0].norm() == 0.0);
  CHECK(sim.particles().force()[1].z() == relative(-kTableStiffness_N_m * 0.01 * kRadius_m, 1e-9));
  sim.run(100);
  CHECK(all_finite(sim.particles()));

  Particles on_wall;
  add_iron(on_wall,
           Vec3(5e-5, 5e-5, 0.0));  // centre on the wall: inside the domain, but overlap = R
  CHECK_THROWS_WITH_AS(Sim(on_wall, kPaperCell, Physics{contact::PlaneWalls{law, kPaperCell}},
                           {.time_step_s = kTableTimeStep_s}),
                       doctest::Contains("particle centre reached a wall"), SimulationError);
}

TEST_CASE("degenerate: two particles at the same position are a clear error naming both") {
  Particles p;
  add_iron(p, Vec3(5e-5, 5e-5, 5e-5));
  add_iron(p, Vec3(2e-5, 2e-5, 2e-5));
  add_iron(p, Vec3(5e-5, 5e-5, 5e-5));
  try {
    PaperSim sim = paper_sim(p);
    FAIL("expected a SimulationError");
  } catch (const SimulationError& e) {
    MESSAGE(std::string(e.what()));
    CHECK(e.step() == 0);
    CHECK(std::string(e.what()).find("coincident") != std::string::npos);
    CHECK(std::string(e.what()).find("particles 0, 2") != std::string::npos);
  }
}

TEST_CASE("degenerate: a box thinner than one diameter is a clear error") {
  const Domain thin{Vec3::Zero(), Vec3(kCell_m, kCell_m, 1.6 * kRadius_m), {true, true, false}};
  Particles p;
  add_iron(p, Vec3(5e-5, 5e-5, 0.8 * kRadius_m));
  CHECK_THROWS_WITH_AS(paper_sim(p, thin), doctest::Contains("radius_m"), InvalidArgument);
  CHECK_THROWS_WITH_AS(paper_sim(p, thin), doctest::Contains("axis 2"), InvalidArgument);
  // The random placement says so too.
  const std::vector<double> radii(1, kRadius_m);
  CHECK_THROWS_WITH_AS(random_packing(thin, radii, {}),
                       doctest::Contains("fits between the bounded faces"), InvalidArgument);
}

TEST_CASE(
    "degenerate: a particle that tunnels through a wall is stopped with the step and its id") {
  // 150 m/s at dt = 1e-7 s: 15 um per step, 1.5 diameters: the wall spring never catches it.
  Particles p;
  add_iron(p, Vec3(5e-5, 5e-5, 5e-5));
  add_iron(p, Vec3(2e-5, 2e-5, 1.2e-5), Vec3(0, 0, -150.0));
  PaperSim sim = paper_sim(p);
  try {
    sim.run(10);
    FAIL("expected a SimulationError");
  } catch (const SimulationError& e) {
    MESSAGE(std::string(e.what()));
    CHECK(e.step() == 1);
    CHECK(std::string(e.what()).find("(t = 1e-07 s)") != std::string::npos);
    CHECK(std::string(e.what()).find("tunnelled through a wall") != std::string::npos);
    CHECK(std::string(e.what()).find("particle 1") != std::string::npos);
  }
  // Walls inside the domain: a centre past the wall plane is caught by the wall law's flag.
  const Domain tall{Vec3(0, 0, -kCell_m), Vec3(kCell_m, kCell_m, 2 * kCell_m), {true, true, false}};
  using Physics = Forces<contact::PlaneWalls>;
  Particles q;
  add_iron(q, Vec3(5e-5, 5e-5, 1.2e-5), Vec3(0, 0, -150.0));
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> walled{
      q,
      tall,
      Physics{contact::PlaneWalls{table1_contact(), {.z_m = 5e-6}, {.z_m = 1.5e-4}}},
      {.time_step_s = kTableTimeStep_s}};
  CHECK_THROWS_WITH_AS(walled.run(10), doctest::Contains("step 1"), SimulationError);
  Simulation<VelocityVerlet, neighbour::AllPairs, Physics> again{
      q,
      tall,
      Physics{contact::PlaneWalls{table1_contact(), {.z_m = 5e-6}, {.z_m = 1.5e-4}}},
      {.time_step_s = kTableTimeStep_s}};
  CHECK_THROWS_WITH_AS(again.run(10), doctest::Contains("particle centre reached a wall"),
                       SimulationError);
}
