// PairStore: its rebuild orders the candidate pairs by id pair (id_i < id_j), by the counting
// sort for dense ids and by std::sort otherwise, each checked against an independent ordering
// (std::map keyed by the id pair); the states of the pairs that persist are carried, those of
// new pairs are default, through rebuilds whose candidates come in any order and size, and
// after the particles are reordered, in either PairOrder (ids, storage slots), through a change
// of order and a checkpoint loaded into a store of the other order. The reference is the pair
// set itself, not the code under test.
#include <doctest/doctest.h>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/core/random.hpp>
#include <mrfluid/core/serialization.hpp>
#include <mrfluid/integrate/pair_store.hpp>

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

using namespace mrfluid;

namespace {

/// A pair policy that only has a state: the store carries it, nothing else reads it.
struct TaggedPairs {
  struct Tag {
    std::int64_t value = -1;  ///< -1: default (a new pair)
  };
  using pair_state_type = Tag;
};

using IdPair = std::pair<ParticleId, ParticleId>;

/// n random candidate pairs among `count` slots, each unordered pair once, in random order and
/// random orientation (as a neighbour search may give them).
std::vector<neighbour::Pair> random_candidates(std::uint32_t count, std::size_t n, std::mt19937_64& rng) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> seen;
  std::vector<neighbour::Pair> out;
  std::uniform_int_distribution<std::uint32_t> slot(0, count - 1);
  while (out.size() < n) {
    const std::uint32_t a = slot(rng);
    const std::uint32_t b = slot(rng);
    if (a == b || seen.count({std::min(a, b), std::max(a, b)}) != 0) continue;
    seen[{std::min(a, b), std::max(a, b)}] = true;
    out.push_back(rng() % 2 == 0 ? neighbour::Pair{a, b} : neighbour::Pair{b, a});
  }
  return out;
}

/// The expected records: the candidates' id pairs in std::map order, with their slots.
std::map<IdPair, std::pair<Index, Index>> expected_order(const std::vector<neighbour::Pair>& candidates,
                                                         const std::vector<ParticleId>& id) {
  std::map<IdPair, std::pair<Index, Index>> order;
  for (const auto& c : candidates) {
    const bool swap = id[c.i] > id[c.j];
    const Index i = swap ? c.j : c.i;
    const Index j = swap ? c.i : c.j;
    order[{id[i], id[j]}] = {i, j};
  }
  return order;
}

void check_records(const std::vector<PairRecord>& records, const std::vector<neighbour::Pair>& candidates,
                   const std::vector<ParticleId>& id) {
  const auto order = expected_order(candidates, id);
  REQUIRE(records.size() == order.size());
  std::size_t k = 0;
  for (const auto& [ids, slots] : order) {
    CHECK(records[k].id_i == ids.first);
    CHECK(records[k].id_j == ids.second);
    CHECK(records[k].i == slots.first);
    CHECK(records[k].j == slots.second);
    CHECK(records[k].in_reach == 1);
    CHECK(records[k].force_i_N == Vec3::Zero());
    ++k;
  }
}

Particles particles_in_a_row(std::size_t n) {
  Particles p;
  for (std::size_t k = 0; k < n; ++k) {
    p.add({.position_m = Vec3(1e-5 * static_cast<double>(k), 0, 0),
           .velocity_m_s = Vec3::Zero(),
           .angular_velocity_rad_s = Vec3::Zero(),
           .radius_m = 4e-6,
           .density_kg_m3 = 7870});
  }
  return p;
}

}  // namespace

TEST_CASE("sorted_pair_records orders by id pair: counting sort (dense ids) and std::sort (others)") {
  std::mt19937_64 rng(5);
  const std::uint32_t count = 300;
  std::vector<ParticleId> dense(count);
  std::iota(dense.begin(), dense.end(), 0);
  std::shuffle(dense.begin(), dense.end(), rng);  // storage order is not id order
  std::vector<ParticleId> sparse(count);          // spread over 1e6 values: std::sort
  std::vector<ParticleId> negative(count);        // negative ids: std::sort
  for (std::uint32_t k = 0; k < count; ++k) {
    sparse[k] = 3400 * dense[k] + 7;
    negative[k] = dense[k] - 150;
  }
  std::vector<PairRecord> records;
  std::vector<std::size_t> scratch;
  // The same buffers through sizes that grow and shrink (their old contents must not leak).
  for (const std::size_t n : {2000u, 40u, 0u, 900u, 2500u}) {
    const auto candidates = random_candidates(count, n, rng);
    for (const auto* ids : {&dense, &sparse, &negative}) {
      CAPTURE(n);
      detail::sorted_pair_records(candidates, *ids, records, scratch);
      check_records(records, candidates, *ids);
    }
  }
  // Every pair of the particle with id 0: one run holds them all (a long insertion sort).
  const auto slot_of_zero = static_cast<std::uint32_t>(std::find(dense.begin(), dense.end(), 0) - dense.begin());
  std::vector<neighbour::Pair> star;
  for (std::uint32_t k = 0; k < count; ++k) {
    if (k != slot_of_zero) star.push_back({k, slot_of_zero});
  }
  std::shuffle(star.begin(), star.end(), rng);
  detail::sorted_pair_records(star, dense, records, scratch);
  check_records(records, star, dense);
}

/// The key a record must be sorted by in `order`, computed here on its own.
std::pair<std::int64_t, std::int64_t> expected_key(const PairRecord& r, PairOrder order) {
  if (order == PairOrder::ids) return {r.id_i, r.id_j};
  return {static_cast<std::int64_t>(std::min(r.i, r.j)),
          static_cast<std::int64_t>(std::max(r.i, r.j))};
}

TEST_CASE("PairStore::rebuild carries the states of persisting pairs, by id, across rebuilds and reorders") {
  for (const PairOrder start_order : {PairOrder::ids, PairOrder::storage}) {
    CAPTURE(static_cast<int>(start_order));
    std::mt19937_64 rng(8);
    const std::uint32_t count = 200;
    Particles particles = particles_in_a_row(count);
    PairStore<TaggedPairs> store;
    store.set_order(start_order);
    // The states as they should be: a tag per id pair, set after each rebuild.
    std::map<IdPair, std::int64_t> tags;
    std::int64_t next_tag = 0;
    for (int round = 0; round < 16; ++round) {
      CAPTURE(round);
      if (round % 4 ==
          3) {  // reorder the particles (ids move with them), as Simulation::reorder does
        std::vector<Index> order(count);
        std::iota(order.begin(), order.end(), Index{0});
        std::shuffle(order.begin(), order.end(), rng);
        particles.reorder(order);
        store.reindex(particles);
      }
      const PairOrder other = store.order() == PairOrder::ids ? PairOrder::storage : PairOrder::ids;
      if (round == 6) store.set_order(other);  // the records and their states re-sorted in place
      if (round == 10) {  // a checkpoint read back into a store of the other order
        OutArchive saved;
        store.save(saved);
        PairStore<TaggedPairs> loaded;
        loaded.set_order(other);
        InArchive in(saved.bytes());
        loaded.load(in);
        CHECK(in.at_end());
        store = std::move(loaded);
      }
      const auto keys_sorted = [&] {
        const auto r = store.records();
        for (std::size_t k = 1; k < r.size(); ++k) {
          if (!(expected_key(r[k - 1], store.order()) < expected_key(r[k], store.order())))
            return false;
        }
        return true;
      };
      CHECK(keys_sorted());
      // Keep about half of the present pairs (in their present slots) and add new ones.
      const auto id = particles.id();
      std::vector<ParticleId> slot_of_id(count);
      for (Index k = 0; k < count; ++k) slot_of_id[static_cast<std::size_t>(id[k])] = k;
      std::map<std::pair<std::uint32_t, std::uint32_t>, bool> chosen;
      std::vector<neighbour::Pair> candidates;
      for (const auto& [ids, tag] : tags) {
        if (rng() % 2 == 0) continue;
        const auto a = static_cast<std::uint32_t>(slot_of_id[static_cast<std::size_t>(ids.first)]);
        const auto b = static_cast<std::uint32_t>(slot_of_id[static_cast<std::size_t>(ids.second)]);
        chosen[{std::min(a, b), std::max(a, b)}] = true;
        candidates.push_back({a, b});
      }
      for (const auto& c : random_candidates(count, 300, rng)) {
        if (chosen.count({std::min(c.i, c.j), std::max(c.i, c.j)}) != 0) continue;
        chosen[{std::min(c.i, c.j), std::max(c.i, c.j)}] = true;
        candidates.push_back(c);
      }
      std::shuffle(candidates.begin(), candidates.end(), rng);

      store.rebuild(candidates, particles);

      std::map<IdPair, std::int64_t> next;
      const auto records = store.records();
      auto& states = store.states<0>();
      REQUIRE(states.size() == records.size());
      REQUIRE(records.size() == candidates.size());
      for (std::size_t k = 0; k < records.size(); ++k) {
        const IdPair ids{records[k].id_i, records[k].id_j};
        if (k > 0)
          CHECK(expected_key(records[k - 1], store.order()) <
                expected_key(records[k], store.order()));
        CHECK(id[records[k].i] == ids.first);
        CHECK(id[records[k].j] == ids.second);
        const auto old = tags.find(ids);
        CHECK(states[k].value == (old == tags.end() ? -1 : old->second));
        states[k].value = next_tag;  // the pass would update the state here
        next[ids] = next_tag++;
      }
      tags = std::move(next);
    }
    CHECK(store.order() == start_order);  // changed at round 6 and back at round 10
  }
}
