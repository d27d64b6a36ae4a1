// A host simulator's own neighbour list, plugged in two ways: (1) a host type with its own pair
// type, adapted by specialising neighbour::search_traits; (2) neighbour::ExternalList reading a
// span of pairs and a "changed" flag. Both drive a Simulation to the same trajectory as AllPairs.
#include "neighbour_sim_support.hpp"

#include <doctest/doctest.h>
#include <mrfluid/integrate/simulation.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/host_list.hpp>

#include <cstdint>
#include <span>
#include <vector>

using mrfluid::Domain;
using mrfluid::Particles;
using mrfluid::Simulation;
using mrfluid::Vec3;
using mrfluid::VelocityVerlet;
using mrfluid::neighbour::AllPairs;
using mrfluid::neighbour::ExternalList;
using mrfluid::neighbour::ExternalPairs;
using mrfluid::neighbour::Pair;
using namespace neighbour_test;

// ---- (1) a host simulator's own type, unaware of mrfluid --------------------------------------
namespace hostsim {

/// The host's own pair type.
struct Contact {
  std::uint32_t first = 0;
  std::uint32_t second = 0;
};

/// The host's neighbour table: rebuilds itself (here by brute force, looping j < i, with its own
/// periodic wrap by std::round) when asked, and counts its builds.
struct NeighbourTable {
  std::vector<Contact> contacts;
  std::vector<Pair> mrfluid_pairs;  ///< what the traits below hand to mrfluid
  bool force_rebuild = true;
  int builds = 0;

  void build(std::span<const Vec3> x, std::span<const double> r, const Vec3& box_m,
             const std::array<bool, 3>& periodic, double gap_m) {
    contacts.clear();
    for (std::uint32_t i = 0; i < x.size(); ++i) {
      for (std::uint32_t j = 0; j < i; ++j) {
        Vec3 s = x[i] - x[j];
        for (int a = 0; a < 3; ++a) {
          if (periodic[static_cast<std::size_t>(a)]) s[a] -= box_m[a] * std::round(s[a] / box_m[a]);
        }
        const double reach = r[i] + r[j] + gap_m;
        if (s.squaredNorm() < reach * reach) contacts.push_back({i, j});
      }
    }
    ++builds;
    force_rebuild = false;
  }
};

}  // namespace hostsim

// The adapter: three functions, no change to the host type or to mrfluid.
namespace mrfluid::neighbour {
template <>
struct search_traits<hostsim::NeighbourTable> {
  static bool update(hostsim::NeighbourTable& t, const Particles& p, const Domain& d, double gap_m) {
    t.build(p.position(), p.radius(), d.length(), d.periodicity(), gap_m);
    t.mrfluid_pairs.clear();
    for (const auto& c : t.contacts) t.mrfluid_pairs.push_back({c.first, c.second});
    return true;
  }
  static std::span<const Pair> pairs(const hostsim::NeighbourTable& t) { return t.mrfluid_pairs; }
  static void invalidate(hostsim::NeighbourTable& t) { t.force_rebuild = true; }
};
}  // namespace mrfluid::neighbour

static_assert(mrfluid::neighbour::NeighbourSearch<hostsim::NeighbourTable>);
static_assert(mrfluid::neighbour::NeighbourSearch<ExternalList>);
static_assert(!mrfluid::neighbour::NeighbourSearch<int>);
static_assert(!mrfluid::neighbour::NeighbourSearch<hostsim::Contact>);

namespace {
using Physics = mrfluid::Forces<SoftRepulsion>;
constexpr double box_m = 75e-6;
}  // namespace

TEST_CASE("a host type adapted through search_traits gives AllPairs' pairs and trajectory") {
  const Domain d{Vec3::Zero(), Vec3(box_m, box_m, box_m), {true, true, true}};
  const auto gas = random_gas(60, d, 99);
  hostsim::NeighbourTable table;
  mrfluid::neighbour::search_traits<hostsim::NeighbourTable>::update(table, gas, d, 0.3e-6);
  AllPairs all;
  all.update(gas, d, 0.3e-6);
  CHECK(normalized(mrfluid::neighbour::search_traits<hostsim::NeighbourTable>::pairs(table)) ==
        normalized(all.pairs()));

  Simulation<VelocityVerlet, AllPairs, Physics> reference{gas, d, Physics{}, gas_options()};
  Simulation<VelocityVerlet, hostsim::NeighbourTable, Physics> hosted{gas, d, Physics{},
                                                                      gas_options()};
  std::size_t interacting = 0;
  for (int k = 0; k < 200; ++k) {
    reference.step();
    hosted.step();
    for (const auto& rec : reference.pairs()) interacting += rec.force_i_N.squaredNorm() > 0.0;
  }
  CHECK(interacting > 50);
  CHECK(hosted.search().builds == 201);  // once per force evaluation, as this host chose
  const auto [dx, dv] = largest_difference(reference, hosted);
  CHECK(dx <= 1e-12 * box_m);
  CHECK(dv <= 1e-12 * 0.5);
}

TEST_CASE("ExternalList: the host's span and changed flag, checked on every change") {
  const Domain d{Vec3::Zero(), Vec3::Constant(20e-6), {true, true, false}};
  const Particles p = make_particles({Vec3::Constant(5e-6), Vec3::Constant(8e-6),
                                      Vec3::Constant(15e-6)},
                                     {2e-6, 2e-6, 2e-6});
  std::vector<Pair> host_pairs{{0, 1}, {1, 2}};
  ExternalPairs source{host_pairs, true, 1e-6};
  ExternalList list(source);
  CHECK(list.update(p, d, 0.5e-6));  // first sight: a change
  CHECK_FALSE(source.changed);       // consumed
  CHECK(list.required_gap_m() == 0.5e-6);
  CHECK(list.pairs().size() == 2);
  CHECK_FALSE(list.update(p, d, 0.5e-6));  // the host changed nothing
  host_pairs.push_back({0, 2});
  source.pairs = host_pairs;
  source.changed = true;
  CHECK(list.update(p, d, 0.5e-6));
  CHECK(list.pairs().size() == 3);
  list.invalidate();
  CHECK(list.update(p, d, 0.5e-6));  // e.g. after a checkpoint load
  CHECK_FALSE(list.update(p, d, 0.5e-6));

  // A list too short for the force set's range, or with a bad index, is an InvalidArgument.
  CHECK_THROWS_WITH_AS(list.update(p, d, 2e-6), doctest::Contains("covered_gap_m = 1e-06"),
                       mrfluid::InvalidArgument);
  host_pairs.push_back({1, 3});
  source.pairs = host_pairs;
  source.changed = true;
  CHECK_THROWS_WITH_AS(list.update(p, d, 0.5e-6), doctest::Contains("(1, 3)"),
                       mrfluid::InvalidArgument);
  host_pairs.back() = {2, 2};
  source.pairs = host_pairs;
  CHECK_THROWS_AS(list.update(p, d, 0.5e-6), mrfluid::InvalidArgument);
}

TEST_CASE("a Simulation on an ExternalList follows AllPairs' trajectory") {
  const Domain d{Vec3::Zero(), Vec3::Constant(box_m), {true, true, true}};
  const auto gas = random_gas(40, d, 123);
  // This host keeps every pair, once: a list that never changes and covers any range.
  std::vector<Pair> every_pair;
  for (std::uint32_t i = 0; i < gas.size(); ++i) {
    for (std::uint32_t j = i + 1; j < gas.size(); ++j) every_pair.push_back({j, i});
  }
  ExternalPairs source{every_pair, true};
  Simulation<VelocityVerlet, AllPairs, Physics> reference{gas, d, Physics{}, gas_options()};
  Simulation<VelocityVerlet, ExternalList, Physics> hosted{gas, d, Physics{}, gas_options(),
                                                           ExternalList(source)};
  for (int k = 0; k < 200; ++k) {
    reference.step();
    hosted.step();
  }
  CHECK(hosted.search().required_gap_m() == SoftRepulsion{}.range_m);
  const auto [dx, dv] = largest_difference(reference, hosted);
  CHECK(dx <= 1e-12 * box_m);
  CHECK(dv <= 1e-12 * 0.5);
}
