// Neighbour search: the cost to build a candidate list and to visit it, for CellList, VerletList
// and (up to 1e4 particles) AllPairs, at the paper's volume fraction: monodisperse spheres of
// radius 5 um filling 19 % of a periodic cube, placed by random sequential addition (no overlap).
//
//   build:  one update() from scratch (VerletList: invalidate() first); items = particles
//   check:  VerletList update() that finds no particle moved beyond skin/2; items = particles
//   visit:  every listed pair, minimum-image distance, counted if within range; items = pairs
//   pair store rebuild: PairStore<LinearSpringDashpot>::rebuild from the Verlet list (orient,
//           sort by id pair, carry the contact histories); items = pairs. O(pairs) and no
//           allocation after the first (integrate/pair_store.hpp), so flat items/s in N.
//
// Range: surface gaps below 1 um (0.2 R); the Verlet skin is 1 um (0.2 R).
#include <benchmark/benchmark.h>

#include <mrfluid/contact/linear_spring_dashpot.hpp>
#include <mrfluid/core/constants.hpp>
#include <mrfluid/core/domain.hpp>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/neighbour/all_pairs.hpp>
#include <mrfluid/neighbour/cell_list.hpp>
#include <mrfluid/integrate/pair_store.hpp>
#include <mrfluid/neighbour/verlet_list.hpp>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

namespace {

using mrfluid::Domain;
using mrfluid::Particles;
using mrfluid::Vec3;

constexpr double radius_m = 5e-6;
constexpr double volume_fraction = 0.19;
constexpr double gap_m = 1e-6;  ///< near-contact range [m], 0.2 R (RSA leaves no contacts)
constexpr double skin_m = 1e-6;

struct Scene {
  Domain domain;
  Particles particles;
};

/// Random sequential addition of n spheres in a periodic cube at the target volume fraction,
/// with a coarse grid of candidate neighbours (setup only, not timed).
Scene make_scene(std::size_t n) {
  const double sphere_volume = 4.0 / 3.0 * mrfluid::constants::pi * radius_m * radius_m * radius_m;
  const double box = std::cbrt(static_cast<double>(n) * sphere_volume / volume_fraction);
  Domain d{Vec3::Zero(), Vec3::Constant(box), {true, true, true}};
  const auto cells = static_cast<int>(std::max(1.0, std::floor(box / (2.0 * radius_m))));
  const double edge = box / cells;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(cells * cells * cells));
  auto cell_of = [&](double c) { return std::min(cells - 1, static_cast<int>(c / edge)); };
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Particles p;
  std::vector<Vec3> placed;
  while (placed.size() < n) {
    const Vec3 c(unit(rng) * box, unit(rng) * box, unit(rng) * box);
    const int cx = cell_of(c[0]), cy = cell_of(c[1]), cz = cell_of(c[2]);
    bool free = true;
    for (int dz = -1; dz <= 1 && free; ++dz) {
      for (int dy = -1; dy <= 1 && free; ++dy) {
        for (int dx = -1; dx <= 1 && free; ++dx) {
          const int gx = (cx + dx + cells) % cells, gy = (cy + dy + cells) % cells,
                    gz = (cz + dz + cells) % cells;
          for (const std::size_t k : grid[static_cast<std::size_t>(gx + cells * (gy + cells * gz))]) {
            if (d.minimum_image(c - placed[k]).norm() < 2.0 * radius_m) {
              free = false;
              break;
            }
          }
        }
      }
    }
    if (!free) continue;
    grid[static_cast<std::size_t>(cx + cells * (cy + cells * cz))].push_back(placed.size());
    placed.push_back(c);
    mrfluid::ParticleSpec s;
    s.position_m = c;
    s.radius_m = radius_m;
    s.density_kg_m3 = 7874.0;
    p.add(s);
  }
  return {d, std::move(p)};
}

const Scene& scene(std::size_t n) {
  static std::map<std::size_t, Scene> cache;  // benchmark-only: built once per size
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, make_scene(n)).first;
  return it->second;
}

template <class Search>
void visit_pairs(benchmark::State& state, const Search& search, const Scene& s) {
  const auto x = s.particles.position();
  const auto r = s.particles.radius();
  const auto pairs = search.pairs();
  for (auto _ : state) {
    std::size_t touching = 0;
    double sum_m = 0.0;
    for (const auto& q : pairs) {
      const double distance = s.domain.minimum_image(x[q.j] - x[q.i]).norm();
      sum_m += distance;
      touching += distance < r[q.i] + r[q.j] + gap_m;
    }
    benchmark::DoNotOptimize(sum_m);
    benchmark::DoNotOptimize(touching);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(pairs.size()));
  state.counters["pairs"] = static_cast<double>(pairs.size());
}

template <class Search>
void build(benchmark::State& state, Search search) {
  const Scene& s = scene(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    search.invalidate();
    benchmark::DoNotOptimize(search.update(s.particles, s.domain, gap_m));
    benchmark::DoNotOptimize(search.pairs().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
  state.counters["pairs"] = static_cast<double>(search.pairs().size());
}

template <class Search>
void visit(benchmark::State& state, Search search) {
  const Scene& s = scene(static_cast<std::size_t>(state.range(0)));
  search.update(s.particles, s.domain, gap_m);
  visit_pairs(state, search, s);
}

void BM_CellList_Build(benchmark::State& state) { build(state, mrfluid::neighbour::CellList{}); }
void BM_CellList_Visit(benchmark::State& state) { visit(state, mrfluid::neighbour::CellList{}); }
void BM_VerletList_Build(benchmark::State& state) {
  build(state, mrfluid::neighbour::VerletList<>(skin_m));
}
void BM_VerletList_Visit(benchmark::State& state) {
  visit(state, mrfluid::neighbour::VerletList<>(skin_m));
}
void BM_VerletList_Check(benchmark::State& state) {
  const Scene& s = scene(static_cast<std::size_t>(state.range(0)));
  mrfluid::neighbour::VerletList<> verlet(skin_m);
  verlet.update(s.particles, s.domain, gap_m);
  for (auto _ : state) benchmark::DoNotOptimize(verlet.update(s.particles, s.domain, gap_m));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
void BM_PairStore_Rebuild(benchmark::State& state) {
  const Scene& s = scene(static_cast<std::size_t>(state.range(0)));
  mrfluid::neighbour::VerletList<> verlet(skin_m);
  verlet.update(s.particles, s.domain, gap_m);
  mrfluid::PairStore<mrfluid::contact::LinearSpringDashpot> store;
  store.rebuild(verlet.pairs(), s.particles);  // the first one sizes the arrays
  for (auto _ : state) {
    store.rebuild(verlet.pairs(), s.particles);
    benchmark::DoNotOptimize(store.records().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(store.size()));
  state.counters["pairs"] = static_cast<double>(store.size());
}
void BM_AllPairs_Build(benchmark::State& state) { build(state, mrfluid::neighbour::AllPairs{}); }
void BM_AllPairs_Visit(benchmark::State& state) { visit(state, mrfluid::neighbour::AllPairs{}); }

}  // namespace

BENCHMARK(BM_CellList_Build)->RangeMultiplier(10)->Range(100, 100000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
BENCHMARK(BM_CellList_Visit)->RangeMultiplier(10)->Range(100, 100000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
BENCHMARK(BM_VerletList_Build)->RangeMultiplier(10)->Range(100, 100000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
BENCHMARK(BM_VerletList_Check)->RangeMultiplier(10)->Range(100, 100000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
BENCHMARK(BM_VerletList_Visit)->RangeMultiplier(10)->Range(100, 100000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
BENCHMARK(BM_PairStore_Rebuild)->RangeMultiplier(10)->Range(100, 100000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
BENCHMARK(BM_AllPairs_Build)->RangeMultiplier(10)->Range(100, 10000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
BENCHMARK(BM_AllPairs_Visit)->RangeMultiplier(10)->Range(100, 10000)->Unit(benchmark::kMicrosecond)->MinTime(0.2);
