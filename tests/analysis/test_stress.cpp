// Virial stress against hand computations and the energy derivative of a dipole chain, the
// fluid and wall stresses, the scalar measures, the energy-ledger view, and the one-call
// snapshot analysis inside a real Simulation.
#include "analysis_test_support.hpp"

#include <doctest/doctest.h>
#include "approx.hpp"
#include <mrfluid/analysis/energy_ledger.hpp>
#include <mrfluid/analysis/measures.hpp>
#include <mrfluid/analysis/snapshot_analysis.hpp>
#include <mrfluid/analysis/stress.hpp>
#include <mrfluid/core/constants.hpp>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/magnetic/dipole.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace analysis_test;
using mrfluid::Index;
using mrfluid::Mat3;
using mrfluid::Vec3;
using mrfluid::test::relative;
namespace an = mrfluid::analysis;

namespace {
constexpr double degree = 3.14159265358979323846 / 180.0;
constexpr double volume_m3 = box_m * box_m * box_m;  // 1e-12 m^3

bool only_entry(const Mat3& s, int a, int b, double value, double tolerance) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double expected = (r == a && c == b) ? value : 0.0;
      if (std::abs(s(r, c) - expected) > tolerance) return false;
    }
  }
  return true;
}
}  // namespace

TEST_CASE("pair virial of one bond along z: +F d / V for attraction, -F d / V for repulsion") {
  // i below j, d = 10 um apart; F = 1 uN; V = 1e-12 m^3: |sigma_zz| = 1e-6 * 1e-5 / 1e-12 = 10 Pa.
  const auto p = spheres({Vec3(5e-5, 5e-5, 4.5e-5), Vec3(5e-5, 5e-5, 5.5e-5)});
  const auto domain = paper_box();
  const std::vector<an::PairForceRecord> attract{{0, 1, Vec3(0, 0, 1e-6)}};  // i pulled up to j
  const std::vector<an::PairForceRecord> repel{{0, 1, Vec3(0, 0, -1e-6)}};
  CHECK(only_entry(an::pair_virial_stress_Pa(p, domain, attract, volume_m3), 2, 2, 10.0, 1e-12));
  CHECK(only_entry(an::pair_virial_stress_Pa(p, domain, repel, volume_m3), 2, 2, -10.0, 1e-12));
  // The same pair stored the other way round (i above j, force on i downwards) is the same bond.
  const std::vector<an::PairForceRecord> swapped{{1, 0, Vec3(0, 0, -1e-6)}};
  CHECK(only_entry(an::pair_virial_stress_Pa(p, domain, swapped, volume_m3), 2, 2, 10.0, 1e-12));
}

TEST_CASE("pair virial of a tilted tension bond: sigma_xz = sigma_zx = F d sin cos / V, from PairRecords") {
  const double theta = 25 * degree, force = 2e-6;
  const Vec3 n(std::sin(theta), 0, std::cos(theta));
  const auto p = spheres({Vec3(5e-5, 5e-5, 4e-5), Vec3(Vec3(5e-5, 5e-5, 4e-5) + diameter_m * n)});
  std::vector<mrfluid::PairRecord> records{{0, 1, 0, 1, force * n}};
  const Mat3 s = an::pair_virial_stress_Pa(p, paper_box(), records, volume_m3);
  const double expected = force * diameter_m * std::sin(theta) * std::cos(theta) / volume_m3;
  CHECK(s(0, 2) == relative(expected, 1e-12));
  CHECK(s(2, 0) == relative(expected, 1e-12));
  CHECK(s(0, 0) == relative(force * diameter_m * std::sin(theta) * std::sin(theta) / volume_m3, 1e-12));
  CHECK(s(2, 2) == relative(force * diameter_m * std::cos(theta) * std::cos(theta) / volume_m3, 1e-12));
  CHECK(std::abs(s(1, 1)) < 1e-12);
}

TEST_CASE("pair virial across the periodic x face uses the minimum image, or an explicit separation") {
  // i at x = 1 um, j at x = L - 4 um: the minimum image is r_x = -5 um, not +95 um.
  const auto p = spheres({Vec3(1e-6, 5e-5, 5e-5), Vec3(box_m - 4e-6, 5e-5, 5e-5)});
  const std::vector<an::PairForceRecord> r{{0, 1, Vec3(-1e-6, 0, 0)}};  // towards j: attraction
  CHECK(only_entry(an::pair_virial_stress_Pa(p, paper_box(), r, volume_m3), 0, 0, 1e-6 * 5e-6 / volume_m3, 1e-12));
  // A periodic image one box further (r_x = -5 um - L), as a long-range sum would report it.
  const std::vector<an::ImagePairForceRecord> image{{0, 1, Vec3(-5e-6 - box_m, 0, 0), Vec3(-1e-9, 0, 0)}};
  CHECK(only_entry(an::pair_virial_stress_Pa(p, paper_box(), image, volume_m3), 0, 0,
                   1e-9 * (5e-6 + box_m) / volume_m3, 1e-15));
  const std::vector<an::PairForceRecord> bad{{0, 7, Vec3::Zero()}};
  CHECK_THROWS_WITH_AS((void)an::pair_virial_stress_Pa(p, paper_box(), bad, volume_m3),
                       doctest::Contains("records[0]"), mrfluid::InvalidArgument);
  CHECK_THROWS_AS((void)an::pair_virial_stress_Pa(p, paper_box(), r, 0.0), mrfluid::InvalidArgument);
}

TEST_CASE("a pair force written as two body forces gives the pair virial; the body part's origin shift") {
  const auto p = spheres({Vec3(3e-5, 4e-5, 2e-5), Vec3(3.6e-5, 4.5e-5, 2.7e-5)});
  const Vec3 f(3e-7, -2e-7, 5e-7);
  const std::vector<an::PairForceRecord> pair{{0, 1, f}};
  const std::vector<Vec3> body{f, -f};
  const Mat3 from_pair = an::pair_virial_stress_Pa(p, closed_box(), pair, volume_m3);
  for (const Vec3& reference : {Vec3(0, 0, 0), Vec3(5e-5, 5e-5, 5e-5), Vec3(-1e-3, 2e-4, 7e-5)}) {
    const Mat3 from_body = an::body_force_virial_stress_Pa(p, body, reference, volume_m3);
    CHECK((from_body - from_pair).norm() < 1e-12 * from_pair.norm());
  }
  // A net force: moving the reference by c adds (1/V) (sum F) c^T.
  const std::vector<Vec3> net{Vec3(1e-6, 0, 0), Vec3(2e-6, 0, 0)};
  const Vec3 c(0, 0, 3e-5);
  const Mat3 shift = an::body_force_virial_stress_Pa(p, net, c, volume_m3) -
                     an::body_force_virial_stress_Pa(p, net, Vec3::Zero(), volume_m3);
  CHECK(only_entry(shift, 0, 2, 3e-6 * 3e-5 / volume_m3, 1e-9));
  CHECK_THROWS_AS((void)an::body_force_virial_stress_Pa(p, std::vector<Vec3>{f}, c, volume_m3),
                  mrfluid::InvalidArgument);
}

TEST_CASE("slab: per-particle totals of image-summed pair forces give the pair virial's z columns") {
  // Periodic in x and y: every lateral image of j sits at the same height, so a force summed over
  // images carries one z separation, and the body form -(1/V) sum_i F_i (x_i - x_ref)^T of the
  // per-particle totals equals the image-by-image pair virial in its columns b = z (xz, yz, zz),
  // for any x_ref. Columns along periodic axes differ (they need each image's own separation).
  const auto p = spheres({Vec3(1e-5, 2e-5, 1.5e-5), Vec3(8e-5, 3e-5, 4e-5), Vec3(4e-5, 9e-5, 7e-5),
                          Vec3(6e-5, 5e-5, 2.5e-5), Vec3(2e-5, 7e-5, 8.5e-5)});
  const std::vector<Vec3> moment{Vec3(1e-12, 0, 3e-12), Vec3(0, 2e-12, 2e-12), Vec3(-1e-12, 1e-12, 4e-12),
                                 Vec3(0, 0, 3e-12), Vec3(2e-12, -1e-12, 1e-12)};
  const auto box = paper_box();
  const auto x = p.position();
  std::vector<an::ImagePairForceRecord> records;
  std::vector<Vec3> total(p.size(), Vec3::Zero());
  for (Index i = 0; i < p.size(); ++i) {
    for (Index j = i; j < p.size(); ++j) {
      for (int nx = -3; nx <= 3; ++nx) {
        for (int ny = -3; ny <= 3; ++ny) {
          if (i == j && nx == 0 && ny == 0) continue;
          const Vec3 r = x[j] + Vec3(nx * box_m, ny * box_m, 0.0) - x[i];
          const Vec3 f = mrfluid::magnetic::dipole_pair_force(r, moment[i], moment[j]);
          records.push_back({i, j, r, f});
          total[i] += f;
          total[j] -= f;
        }
      }
    }
  }
  const Mat3 pair = an::pair_virial_stress_Pa(p, box, records, volume_m3);
  for (const Vec3& reference : {Vec3(0, 0, 0), Vec3(5e-5, 5e-5, 5e-5), Vec3(-3e-4, 1e-4, 2e-4)}) {
    const Mat3 body = an::body_force_virial_stress_Pa(p, total, reference, volume_m3);
    for (int a = 0; a < 3; ++a) CHECK(std::abs(body(a, 2) - pair(a, 2)) < 1e-10 * pair.norm());
  }
  CHECK(std::abs(pair(0, 2)) > 0.0);
}

TEST_CASE("kinetic stress: -(1/V) sum m v'v' relative to the local fluid velocity") {
  const double v0 = 1e-3;
  mrfluid::Particles p;
  add_sphere(p, Vec3(5e-5, 5e-5, 2e-5), radius_m, Vec3(v0, 0, 0));
  add_sphere(p, Vec3(5e-5, 5e-5, 8e-5), radius_m, Vec3(-v0, 0, 0));
  const double m = p.mass()[0];
  CHECK(only_entry(an::kinetic_stress_Pa(p, volume_m3), 0, 0, -2 * m * v0 * v0 / volume_m3, 1e-18));
  // Moving with a Couette flow u_x = gamma_dot (z - z_mid), gamma_dot = -v0 / 3e-5 m: no kinetic stress.
  const double gamma_dot = -v0 / 3e-5;
  auto couette = [&](const Vec3& x) { return Vec3(gamma_dot * (x.z() - 5e-5), 0, 0); };
  CHECK(an::kinetic_stress_Pa(p, volume_m3, couette).norm() < 1e-25);
}

TEST_CASE("fluid stress of simple shear: xz = zx = mu gamma_dot; wall shear stress = F_x / A") {
  const Mat3 s = an::simple_shear_fluid_stress_Pa(0.01, 1000.0);  // the paper's oil at 0.1 m/s over 0.1 mm
  CHECK(s(0, 2) == relative(10.0, 1e-15));
  CHECK(s(2, 0) == relative(10.0, 1e-15));
  CHECK((s - s(0, 2) * (Mat3() << 0, 0, 1, 0, 0, 0, 1, 0, 0).finished()).norm() == 0.0);
  CHECK(an::wall_area_m2(paper_box()) == relative(1e-8, 1e-15));
  CHECK(an::wall_shear_stress_Pa(-1e-6, 1e-8) == relative(-100.0, 1e-15));
  CHECK_THROWS_WITH_AS((void)an::wall_shear_stress_Pa(1e-6, 0.0), doctest::Contains("wall_area_m2 = 0"),
                       mrfluid::InvalidArgument);
  an::StressBreakdown b;
  b.contact_Pa(0, 2) = 1.0;
  b.magnetic_Pa(0, 2) = 2.0;
  b.drag_Pa(0, 2) = 4.0;
  b.kinetic_Pa(0, 2) = 8.0;
  b.fluid_Pa = s;
  CHECK(b.total_Pa()(0, 2) == 25.0);
  CHECK(b.particles_Pa()(0, 2) == 15.0);
}

TEST_CASE("tilted infinite dipole chain: sigma_xz is the energy derivative, sigma_zx the PHYSICS.md formula") {
  // Point dipoles m = 4 pi a^3 beta H0 along z on an affinely tilted chain (bond length d / cos),
  // forces from PHYSICS.md's dipole-pair formula, summed over neighbours k = 1..K of one
  // particle, in the volume per particle V = (4/3 pi a^3) / phi: the stress of a chain suspension.
  const double a = radius_m, d = diameter_m, phi = 0.1, beta = (3000.0 - 1) / (3000.0 + 2), H0 = 1e5;
  const double mu0 = mrfluid::constants::mu0, pi = mrfluid::constants::pi;
  const double m = 4 * pi * a * a * a * beta * H0;
  const double volume = 4.0 / 3.0 * pi * a * a * a / phi;
  const auto p = spheres({Vec3(5e-5, 5e-5, 5e-5), Vec3(5e-5, 5e-5, 6e-5)});  // positions unused
  auto dipole_force_on_i = [&](const Vec3& r) {  // equal moments m e_z; r = x_j - x_i
    const double dist = r.norm();
    const Vec3 n = r / dist, mi(0, 0, m);
    const double mn = mi.dot(n);
    return Vec3(-3 * mu0 / (4 * pi * std::pow(dist, 4)) * (2 * mn * mi + m * m * n - 5 * mn * mn * n));
  };
  auto pair_energy = [&](const Vec3& r) {  // mu0 / (4 pi r^3) (m.m - 3 (m.n)^2)
    const double dist = r.norm();
    return mu0 / (4 * pi * dist * dist * dist) * (m * m - 3 * std::pow(m * r.z() / dist, 2));
  };
  constexpr int K = 4000;
  for (const double theta_deg : {10.0, 17.6, 30.0}) {
    const double theta = theta_deg * degree;
    const Vec3 bond = d / std::cos(theta) * Vec3(std::sin(theta), 0, std::cos(theta));
    std::vector<an::ImagePairForceRecord> records;
    for (int k = 1; k <= K; ++k) records.push_back({0, 1, k * bond, dipole_force_on_i(k * bond)});
    const Mat3 s = an::pair_virial_stress_Pa(p, paper_box(), records, volume);
    // PHYSICS.md: sigma(theta) = (9/8) zeta(3) phi mu0 beta^2 H0^2 sin cos^4 (5 cos^2 - 3).
    const double c = std::cos(theta), sn = std::sin(theta);
    const double physics_md = 9.0 / 8.0 * mrfluid::constants::zeta3 * phi * mu0 * beta * beta * H0 * H0 *
                              sn * std::pow(c, 4) * (5 * c * c - 3);
    CHECK(s(2, 0) == relative(physics_md, 1e-6));  // K = 4000: tail ~ 1/(2 K^2)
    // Independent: (1/V) dU/dgamma under the affine shear x -> x + gamma z, by central differences.
    auto energy = [&](double gamma) {
      double u = 0.0;
      for (int k = 1; k <= K; ++k) {
        Vec3 r = k * bond;
        r.x() += gamma * r.z();
        u += pair_energy(r);
      }
      return u;
    };
    const double h = 1e-6;
    const double dU_dgamma = (energy(h) - energy(-h)) / (2 * h) / volume;
    CHECK(s(0, 2) == relative(dU_dgamma, 1e-6));
    // ... which is the (5 cos^2 - 1) form, not PHYSICS.md's.
    CHECK(s(0, 2) == relative(physics_md * (5 * c * c - 1) / (5 * c * c - 3), 1e-6));
  }
}

TEST_CASE("mean speed and largest relative overlap, from pairs and from bonds") {
  mrfluid::Particles p;
  add_sphere(p, Vec3(1e-6, 5e-5, 5e-5), radius_m, Vec3(3e-3, 4e-3, 0));    // |v| = 5 mm/s
  add_sphere(p, Vec3(box_m - 8e-6, 5e-5, 5e-5), radius_m, Vec3(0, 0, -1e-3));  // 9 um across the face: 10% overlap
  add_sphere(p, Vec3(5e-5, 5e-5, 5e-5));
  add_sphere(p, Vec3(5e-5, 5e-5, 5e-5 + 0.97 * diameter_m));                  // 3% overlap
  CHECK(an::mean_speed_m_s(p) == relative(6e-3 / 4, 1e-14));
  CHECK(an::mean_speed_m_s(mrfluid::Particles{}) == 0.0);
  const auto records = every_pair(p);
  CHECK(an::max_overlap_rel(p, paper_box(), records) == relative(0.1, 1e-9));
  CHECK(an::max_overlap_rel(an::contact_bonds_all_pairs(p, paper_box())) == relative(0.1, 1e-9));
  CHECK(an::max_overlap_rel(p, closed_box(), records) == relative(0.03, 1e-9));
  const auto apart = spheres({Vec3(2e-5, 2e-5, 2e-5), Vec3(6e-5, 6e-5, 6e-5)});
  CHECK(an::max_overlap_rel(apart, paper_box(), every_pair(apart)) == 0.0);
}

TEST_CASE("energy ledger view: columns, values and the closure error") {
  mrfluid::EnergyLedger initial;
  initial.kinetic_translational_J = 2.0;
  mrfluid::EnergyLedger now;
  now.kinetic_translational_J = 0.5;
  now.kinetic_rotational_J = 0.125;
  now.kinetic_added_mass_J = 0.125;
  now.stored_J = 0.25;
  now.dissipated_J = 0.5;
  now.drag_work_J = -0.5;  // total = 0.5 + 0.25 + 0.25 + 0.5 + 0.5 = 2.0: closed
  const auto v = an::energy_ledger_values(now);
  REQUIRE(an::energy_ledger_columns.size() == v.size());
  CHECK(an::energy_ledger_columns[2] == "kinetic_added_mass_J");
  CHECK(v[2] == 0.125);
  CHECK(an::energy_ledger_columns[8] == "total_J");
  CHECK(v[7] == 0.75);
  CHECK(v[8] == 2.0);
  CHECK(an::energy_closure_error_rel(initial, now) == 0.0);
  now.dissipated_J = 0.6;  // 0.1 J appeared from nowhere; scale max(2, 2.1)
  CHECK(an::energy_closure_error_rel(initial, now) == relative(0.1 / 2.1, 1e-12));
  CHECK(an::energy_closure_error_rel(mrfluid::EnergyLedger{}, mrfluid::EnergyLedger{}) == 0.0);
}

namespace {
/// A test pair law: a linear spring in overlap, F_i = -k delta n (repulsion), no reach beyond contact.
struct TestSpring {
  double stiffness_N_m = 3.0;
  [[nodiscard]] double interaction_gap(const mrfluid::Particles&) const { return 0.0; }
  [[nodiscard]] mrfluid::PairResult pair_force(const mrfluid::PairKinematics& k, const mrfluid::StepContext&) const {
    mrfluid::PairResult r;
    if (k.overlap_m > 0) r.force_i_N = -stiffness_N_m * k.overlap_m * k.normal;
    return r;
  }
};
}  // namespace

TEST_CASE("inside a Simulation: snapshot pairs with the 8% extra range give the all-pairs clusters and the hand virial") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, box_m);
  mrfluid::Particles p;
  for (int k = 0; k < 150; ++k) add_sphere(p, Vec3(u(rng), u(rng), radius_m + (box_m - diameter_m) * u(rng) / box_m));
  mrfluid::SimulationOptions options;
  options.time_step_s = 1e-9;
  options.on_unstable_time_step = mrfluid::TimeStepCheck::ignore;
  options.extra_neighbour_gap_m = an::required_neighbour_gap_m(p);
  using Sim = mrfluid::Simulation<mrfluid::VelocityVerlet, mrfluid::neighbour::AllPairs, mrfluid::Forces<TestSpring>>;
  Sim sim{p, paper_box(), mrfluid::Forces<TestSpring>{TestSpring{}}, options};
  const mrfluid::Snapshot snap = sim.snapshot();
  const auto from_pairs = an::analyse_snapshot(snap);
  an::AnalysisOptions brute;
  brute.all_pairs = true;
  const auto reference = an::analyse_snapshot(snap, brute);
  CHECK(from_pairs.bonds.size() == reference.bonds.size());
  CHECK(from_pairs.clusters.cluster_of_particle == reference.clusters.cluster_of_particle);
  CHECK(from_pairs.clusters.n_clusters() > 3);
  CHECK(from_pairs.max_overlap_rel == reference.max_overlap_rel);
  CHECK(from_pairs.max_overlap_rel == relative(an::max_overlap_rel(snap.particles, snap.domain, snap.pairs), 1e-15));
  // The pair virial of the simulation's recorded forces equals the spring law evaluated here.
  Mat3 hand = Mat3::Zero();
  const auto x = snap.particles.position();
  for (Index i = 0; i < snap.particles.size(); ++i) {
    for (Index j = i + 1; j < snap.particles.size(); ++j) {
      Vec3 r = x[j] - x[i];
      for (int k = 0; k < 2; ++k) r[k] -= box_m * std::round(r[k] / box_m);
      const double overlap = diameter_m - r.norm();
      if (overlap > 0) hand += (-3.0 * overlap * r.normalized()) * r.transpose();
    }
  }
  hand /= volume_m3;
  const Mat3 virial = an::pair_virial_stress_Pa(snap.particles, snap.domain, snap.pairs, volume_m3);
  CHECK(hand.norm() > 0.0);
  CHECK((virial - hand).norm() < 1e-12 * hand.norm());
  CHECK(hand(2, 2) < 0.0);  // overlaps push apart: compressive
  // The same law evaluated on all pairs by the O(N^2) helper.
  auto spring = [](const Vec3& r, Index, Index) -> Vec3 {
    const double overlap = diameter_m - r.norm();
    return overlap > 0 ? Vec3(-3.0 * overlap * r.normalized()) : Vec3::Zero();
  };
  const Mat3 all_pairs = an::all_pairs_virial_stress_Pa(snap.particles, snap.domain, spring, volume_m3);
  CHECK((all_pairs - hand).norm() < 1e-12 * hand.norm());
  // Without the extra range the list holds only overlapping pairs and misses near-contacts.
  options.extra_neighbour_gap_m = 0.0;
  Sim short_range{p, paper_box(), mrfluid::Forces<TestSpring>{TestSpring{}}, options};
  CHECK(an::contact_bonds(short_range.snapshot()).size() < reference.bonds.size());
}
