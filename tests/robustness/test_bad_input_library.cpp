// Bad input to the library's public types (issue 8): every constructor, Parameters struct and
// setter fed one bad value (negative, zero where not allowed, NaN, infinity, out of range, an
// inverted box, a duplicate name) stops with an InvalidArgument naming the parameter, the value
// and the valid range. docs/robustness.md lists the table.
#include "bad_input_support.hpp"

#include <mrfluid/analysis/clusters.hpp>
#include <mrfluid/analysis/stress.hpp>
#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/contact/plane_walls.hpp>
#include <mrfluid/core/random_packing.hpp>
#include <mrfluid/fluid/added_mass.hpp>
#include <mrfluid/fluid/couette_flow.hpp>
#include <mrfluid/fluid/history_force.hpp>
#include <mrfluid/fluid/lubrication.hpp>
#include <mrfluid/fluid/rotational_drag.hpp>
#include <mrfluid/fluid/schiller_naumann.hpp>
#include <mrfluid/fluid/wall_lubrication.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/io/csv.hpp>
#include <mrfluid/io/manifest.hpp>
#include <mrfluid/magnetic/cuboid_magnet.hpp>
#include <mrfluid/magnetic/field_source.hpp>
#include <mrfluid/magnetic/image_sum.hpp>
#include <mrfluid/magnetic/minimum_image_sum.hpp>
#include <mrfluid/magnetic/mutual_dipoles.hpp>
#include <mrfluid/magnetic/runaway_overlap.hpp>
#include <mrfluid/magnetic/saturating_magnetization.hpp>
#include <mrfluid/magnetic/slab_ewald.hpp>
#include <mrfluid/magnetic/slab_ewald_sum.hpp>
#include <mrfluid/magnetic/wall_image_sum.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <filesystem>
#include <limits>
#include <vector>

using namespace mrfluid;
using mrfluid::test::BadInput;
using mrfluid::test::check_bad_inputs;

namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
constexpr double infinite = std::numeric_limits<double>::infinity();

const Domain open_box{Vec3::Constant(-1.0), Vec3::Constant(1.0), {false, false, false}};
const Domain paper_box{Vec3::Zero(), Vec3::Constant(1e-4), {true, true, false}};

contact::SpringDashpotParameters table1() {
  return {.normal_stiffness_N_m = 3.0, .normal_damping_N_s_m = 1e-6, .tangential_stiffness_N_m = 3.0,
          .tangential_damping_N_s_m = 1e-6, .friction_coefficient = 0.5};
}
const fluid::FluidProperties oil{.density_kg_m3 = 828.5, .viscosity_Pa_s = 0.01};

Particles one_particle() {
  Particles p;
  p.add({.position_m = Vec3::Zero(), .radius_m = 5e-6, .density_kg_m3 = 7870.0});
  return p;
}

using EmptySimulation = Simulation<VelocityVerlet, neighbour::AllPairs, Forces<>>;

}  // namespace

TEST_CASE("core: Domain, Particles, random_packing refuse bad values, naming them") {
  const std::vector<BadInput> table{
      {"Domain with hi_x = lo_x", [] { (void)Domain(Vec3::Zero(), Vec3(0, 1, 1), {false, false, false}); },
       "Domain hi_m[0]", "0", "a value > lo_m[0] = 0"},
      {"Domain with a NaN corner", [] { (void)Domain(Vec3(not_a_number, 0, 0), Vec3::Ones(), {false, false, false}); },
       "Domain lower corner lo_m", "(nan, 0, 0)", "finite components"},
      {"Domain with an infinite corner", [] { (void)Domain(Vec3::Zero(), Vec3(1, infinite, 1), {true, true, true}); },
       "Domain upper corner hi_m", "(1, inf, 1)", "finite components"},
      {"particle radius -1", [] { Particles().add({.radius_m = -1.0, .density_kg_m3 = 1.0}); },
       "particle 0 radius_m", "-1", "a finite number > 0"},
      {"particle radius 0", [] { Particles().add({.radius_m = 0.0, .density_kg_m3 = 1.0}); },
       "particle 0 radius_m", "0", "a finite number > 0"},
      {"particle radius NaN", [] { Particles().add({.radius_m = not_a_number, .density_kg_m3 = 1.0}); },
       "particle 0 radius_m", "nan", "a finite number > 0"},
      {"particle without density or mass", [] { Particles().add({.radius_m = 1.0}); },
       "particle 0 density_kg_m3 (or mass_kg)", "0", "a finite number > 0"},
      {"particle mass -2", [] { Particles().add({.radius_m = 1.0, .mass_kg = -2.0}); },
       "particle 0 mass_kg", "-2", "a finite number > 0"},
      {"particle mu_r 0.5", [] { Particles().add({.radius_m = 1.0, .density_kg_m3 = 1.0, .relative_permeability = 0.5}); },
       "particle 0 relative_permeability", "0.5", "a number >= 1"},
      {"particle infinite velocity",
       [] { Particles().add({.velocity_m_s = Vec3(0, 0, infinite), .radius_m = 1.0, .density_kg_m3 = 1.0}); },
       "particle 0 velocity_m_s", "(0, 0, inf)", "finite components"},
      {"particle centre beyond a wall",
       [] {
         Particles p;
         p.add({.position_m = Vec3(0, 0, 2e-4), .radius_m = 5e-6, .density_kg_m3 = 1.0});
         p.validate(paper_box);
       },
       "particle 0 position_m", "(0, 0, 0.0002)", "axis 2 in [0, 0.0001]"},
      {"random_packing with a negative clearance",
       [] { (void)random_packing(paper_box, std::vector<double>{1e-6}, {.surface_clearance_m = -1e-9}); },
       "RandomPackingOptions::surface_clearance_m", "-1e-09", "a finite number >= 0"},
      {"random_packing with a sphere thicker than the box",
       [] { (void)random_packing(paper_box, std::vector<double>{6e-5}, {}); },
       "random_packing radius_m[0]", "6e-05", "a sphere that fits between the bounded faces"},
      {"Particles::reorder with a repeated index",
       [] {
         Particles p = one_particle();
         p.add({.position_m = Vec3::Ones(), .radius_m = 5e-6, .density_kg_m3 = 7870.0});
         const std::vector<Index> order{0, 0};
         p.reorder(order);
       },
       "Particles::reorder order", "0", "a permutation of 0..1"},
  };
  CHECK(check_bad_inputs(table) == table.size());
}

TEST_CASE("integrate: SimulationOptions, set_time_step and every() refuse bad values") {
  const std::vector<BadInput> table{
      {"time_step_s not set", [] { EmptySimulation(one_particle(), open_box, Forces<>{}, {}); },
       "SimulationOptions::time_step_s", "0", "a finite number > 0"},
      {"time_step_s NaN", [] { EmptySimulation(one_particle(), open_box, Forces<>{}, {.time_step_s = not_a_number}); },
       "SimulationOptions::time_step_s", "nan", "a finite number > 0"},
      {"time_step_safety 2",
       [] { EmptySimulation(one_particle(), open_box, Forces<>{}, {.time_step_s = 1e-7, .time_step_safety = 2.0}); },
       "SimulationOptions::time_step_safety", "2", "a number in [1e-06, 1]"},
      {"extra_neighbour_gap_m -1",
       [] { EmptySimulation(one_particle(), open_box, Forces<>{}, {.time_step_s = 1e-7, .extra_neighbour_gap_m = -1.0}); },
       "SimulationOptions::extra_neighbour_gap_m", "-1", "a finite number >= 0"},
      {"slow_interval_steps 0",
       [] { EmptySimulation(one_particle(), open_box, Forces<>{}, {.time_step_s = 1e-7, .slow_interval_steps = 0}); },
       "SimulationOptions::slow_interval_steps", "0", "an integer >= 1"},
      {"set_time_step(-1)",
       [] {
         EmptySimulation sim(one_particle(), open_box, Forces<>{}, {.time_step_s = 1e-7});
         sim.set_time_step(-1.0);
       },
       "SimulationOptions::time_step_s", "-1", "a finite number > 0"},
      {"a time step above the stability limit",
       [] {
         using Contact = Forces<contact::LinearSpringDashpot>;
         Particles two = one_particle();
         two.add({.position_m = Vec3(0.5, 0, 0), .radius_m = 5e-6, .density_kg_m3 = 7870.0});
         Simulation<VelocityVerlet, neighbour::AllPairs, Contact>(two, open_box,
                                                                Contact{contact::LinearSpringDashpot{table1()}},
                                                                {.time_step_s = 1e-3});
       },
       "SimulationOptions::time_step_s", "0.001", "s, the stability estimate"},
      {"every(0, f)", [] { (void)every(0, [](const Snapshot&) {}); }, "every(interval)", "0", "an integer >= 1"},
  };
  CHECK(check_bad_inputs(table) == table.size());
}

TEST_CASE("contact and fluid policies refuse bad parameters, naming the field") {
  const std::vector<BadInput> table{
      {"contact stiffness not set", [] { contact::LinearSpringDashpot{contact::SpringDashpotParameters{}}; },
       "LinearSpringDashpot::Parameters::normal_stiffness_N_m", "nan (not set)", "a finite number > 0"},
      {"contact stiffness 0",
       [] {
         auto p = table1();
         p.normal_stiffness_N_m = 0.0;
         contact::LinearSpringDashpot{p};
       },
       "LinearSpringDashpot::Parameters::normal_stiffness_N_m", "0", "a finite number > 0"},
      {"negative damping",
       [] {
         auto p = table1();
         p.normal_damping_N_s_m = -1e-6;
         contact::LinearSpringDashpot{p};
       },
       "LinearSpringDashpot::Parameters::normal_damping_N_s_m", "-1e-06", "a finite number >= 0"},
      {"infinite friction",
       [] {
         auto p = table1();
         p.friction_coefficient = infinite;
         contact::PlaneWalls(p, paper_box);
       },
       "PlaneWalls::Parameters::friction_coefficient", "inf", "a finite number >= 0"},
      {"walls inverted",
       [] { contact::PlaneWalls(table1(), {.z_m = 1.0}, {.z_m = 0.0}); },
       "PlaneWalls upper wall z_m", "0", "a height above the lower wall's, 1 m"},
      {"walls on a domain periodic in z",
       [] { contact::PlaneWalls(table1(), Domain(Vec3::Zero(), Vec3::Ones(), {true, true, true})); },
       "PlaneWalls domain periodic z", "true", ""},
      {"wall moving out of its plane",
       [] { contact::PlaneWalls(table1(), paper_box, Vec3::Zero(), Vec3(0.1, 0, 0.1)); },
       "[z]", "0.1", ""},
      {"fluid density 0", [] { fluid::SchillerNaumannDrag<>{{.density_kg_m3 = 0.0, .viscosity_Pa_s = 0.01}}; },
       "FluidProperties::density_kg_m3", "0", "a finite number > 0"},
      {"fluid viscosity -0.01", [] { fluid::AddedMass<>{{.density_kg_m3 = 828.5, .viscosity_Pa_s = -0.01}}; },
       "FluidProperties::viscosity_Pa_s", "-0.01", "a finite number > 0"},
      {"fluid viscosity NaN", [] { fluid::RotationalDrag<>{{.density_kg_m3 = 828.5, .viscosity_Pa_s = not_a_number}}; },
       "FluidProperties::viscosity_Pa_s", "nan", "a finite number > 0"},
      {"Couette walls inverted", [] { fluid::CouetteFlow({.wall_speed_m_s = 0.1, .z_lower_m = 1.0, .z_upper_m = 0.0}); },
       "CouetteFlow::z_upper_m", "0", ""},
      {"Couette wall speed NaN", [] { fluid::CouetteFlow({.wall_speed_m_s = not_a_number, .z_lower_m = 0.0, .z_upper_m = 1.0}); },
       "CouetteFlow::wall_speed_m_s", "nan", "a finite number"},
      {"Basset history without dt", [] { fluid::BassetHistory<>(oil, {}); },
       "BassetHistory::time_step_s", "0", "a finite number > 0"},
      {"Basset history horizon 1", [] { fluid::BassetHistory<>(oil, {.time_step_s = 1e-7, .tail_horizon_windows = 1.0}); },
       "tail_horizon_windows", "1", "a number in [10, 1e+15]"},
      {"lubrication minimum gap 0", [] { fluid::Lubrication(oil, {.minimum_gap_m = 0.0, .maximum_gap_m = 1e-6}); },
       "Lubrication::minimum_gap_m", "0", "a finite number > 0"},
      {"wall lubrication maximum gap below the minimum",
       [] { fluid::WallLubrication(oil, {.minimum_gap_m = 1e-7, .maximum_gap_m = 1e-8}); },
       "WallLubrication::maximum_gap_m", "1e-08", ""},
  };
  CHECK(check_bad_inputs(table) == table.size());
}

TEST_CASE("magnetic, neighbour, analysis and io types refuse bad values, naming them") {
  using magnetic::CuboidMagnet;
  const std::vector<BadInput> table{
      {"magnet side 0", [] { CuboidMagnet(Vec3::Zero(), Vec3(1e-4, 0.0, 1e-4), Vec3(0, 0, 0.3)); },
       "CuboidMagnet side_lengths_m[1]", "0", "a finite number > 0"},
      {"magnet polarization NaN", [] { CuboidMagnet(Vec3::Zero(), Vec3::Constant(1e-4), Vec3(0, 0, not_a_number)); },
       "CuboidMagnet polarization_T", "(0, 0, nan)", "finite components"},
      {"paper magnets at infinite J", [] { (void)magnetic::paper_magnets(infinite); },
       "paper_magnets polarization_T", "inf", "a finite number"},
      {"uniform field infinite", [] { magnetic::UniformField(Vec3(infinite, 0, 0)); },
       "UniformField field_A_m", "(inf, 0, 0)", "finite components"},
      {"solver tolerance 0", [] { magnetic::MutualSolverParameters{.relative_tolerance = 0.0}.validate(); },
       "MutualSolverParameters::relative_tolerance", "0", "a number in [1e-15, 0.1]"},
      {"solver max_iterations 0", [] { magnetic::MutualSolverParameters{.max_iterations = 0}.validate(); },
       "MutualSolverParameters::max_iterations", "0", "an integer >= 1"},
      {"MutualDipoles::set_parameters with tolerance 1",
       [] {
         magnetic::MutualDipoles<magnetic::UniformField> m{magnetic::UniformField(Vec3(0, 0, 1e4))};
         m.set_parameters({.relative_tolerance = 1.0});
       },
       "MutualSolverParameters::relative_tolerance", "1", "a number in [1e-15, 0.1]"},
      {"runaway threshold 0", [] { magnetic::RunawayOverlapDetector<>({.overlap_fraction_threshold = 0.0}); },
       "RunawayOverlapParameters::overlap_fraction_threshold", "0", "a number in [1e-12, 1]"},
      {"runaway check every 0 steps", [] { magnetic::RunawayOverlapDetector<>({.check_every_steps = 0}); },
       "RunawayOverlapParameters::check_every_steps", "0", "an integer >= 1"},
      {"runaway repeat factor 1", [] { magnetic::RunawayOverlapDetector<>({.repeat_factor = 1.0}); },
       "RunawayOverlapParameters::repeat_factor", "1", "a number in [1"},
      {"runaway stiffness -3", [] { magnetic::RunawayOverlapDetector<>({.contact_stiffness_N_m = -3.0}); },
       "RunawayOverlapParameters::contact_stiffness_N_m", "-3", "a number in [0, 1e+300]"},
      {"saturation magnetization 0", [] { magnetic::FrohlichKennelly({.saturation_magnetization_A_m = 0.0}); },
       "FrohlichKennelly saturation_magnetization_A_m", "0", "a finite number > 0"},
      {"image radius -1", [] { magnetic::ImageSum<>({.image_radius_m = -1.0}); },
       "ImageSum::Parameters::image_radius_m", "-1", "a finite number > 0"},
      {"minimum-image cutoff NaN", [] { magnetic::MinimumImageSum<>({.cutoff_m = not_a_number}); },
       "MinimumImageSum::Parameters::cutoff_m", "nan", "a number in [0, 1e+300]"},
      {"slab Ewald period 0", [] { magnetic::SlabEwald(0.0, 1e-4); }, "SlabEwald period_x_m", "0", "a finite number > 0"},
      {"slab Ewald tolerance 0.1", [] { magnetic::SlabEwaldSum<>({.tolerance = 0.1}); },
       "SlabEwaldParameters::tolerance", "0.1", "a number in [1e-15, 0.001]"},
      {"slab Ewald table of 1 cell", [] { magnetic::SlabEwaldSum<>({.table_cells_per_period = 1}); },
       "SlabEwaldParameters::table_cells_per_period", "1", "0 (direct Ewald sums) or an integer >= 2"},
      {"wall permeability 0.5", [] { magnetic::WallImageSum<>({.wall_relative_permeability = 0.5}); },
       "WallImageParameters::wall_relative_permeability", "0.5", "a value >= 1"},
      {"Verlet skin 0", [] { neighbour::VerletList<>(0.0); }, "VerletList skin_m", "0", "a finite number > 0"},
      {"Verlet skin -1e-7", [] { neighbour::VerletList<>(-1e-7); }, "VerletList skin_m", "-1e-07", "a finite number > 0"},
      {"cluster gap fraction 2", [] { (void)analysis::required_neighbour_gap_m(one_particle(), 2.0); },
       "gap_fraction", "2", "a number in [0, 1]"},
      {"wall stress over area 0", [] { (void)analysis::wall_shear_stress_Pa(1e-9, 0.0); },
       "wall_shear_stress_Pa wall_area_m2", "0", "a finite number > 0"},
      {"CSV with no columns", [] { io::CsvWriter(std::filesystem::temp_directory_path() / "mrfluid-never.csv", {}); },
       "CsvWriter columns", "(none)", "at least one column name"},
      {"CSV column with a comma",
       [] { io::CsvWriter(std::filesystem::temp_directory_path() / "mrfluid-never.csv", {"a,b"}); },
       "CsvWriter columns[0]", "'a,b'", "a non-empty name without commas"},
      {"manifest key set twice", [] { io::RunManifest().set("seed_x", 1.0).set("seed_x", 2.0); },
       "RunManifest key", "'seed_x'", "a parameter name not already set"},
  };
  CHECK(check_bad_inputs(table) == table.size());
  // The CSV rows refused their columns before creating any file.
  CHECK_FALSE(std::filesystem::exists(std::filesystem::temp_directory_path() / "mrfluid-never.csv"));
}
