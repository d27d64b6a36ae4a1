#pragma once
/// \file pair_store.hpp
/// The current candidate pairs, in a fixed orientation (id_i < id_j) and sorted by a key (the
/// PairOrder: the pair of ids, or the pair of storage slots), with each stateful pair policy's
/// state stored beside them in parallel arrays. When the neighbour search rebuilds, the new list
/// is sorted and merged with the old one in one linear pass, so states survive rebuilds,
/// reordering and periodic wraps, and no per-contact lookup ever happens.
///
/// The order is the pair loop's, so it is the order in which each particle's pair forces add
/// up. By ids, a reorder of the particles leaves every sum bit for bit; but where the ids are
/// not in spatial order (random placement), the loop then jumps through memory: at 1e6
/// particles sorted in cell order it ran 1.7x slower than with ids in spatial order
/// (docs/performance.md, "Scale"). By storage slots, the loop follows the particles' memory
/// whatever their ids; a reorder re-sorts the pairs (and their states) by the new slots, and
/// the sums change in their rounding.
///
/// A rebuild costs O(pairs) and, once the list has reached its size (twice: the arrays
/// alternate), allocates nothing: the ids are dense in practice (0..N-1), so the new list is
/// sorted by a counting sort on id_i (a few partners per id, put in order by id_j in place)
/// rather than a comparison sort, and it is written into spare arrays kept from the rebuild
/// before, which are then swapped in. (At 1e6 particles, fresh arrays took their page faults at
/// every rebuild: the contact step ran 16-23% slower; docs/performance.md, "Scale".) Ids spread
/// over more than 2N + 1024 values fall back to std::sort; the order is the same.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/neighbour/search.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace mrfluid {

/// The order of the candidate pairs, which is the order of the pair loop and of the sums of
/// each particle's pair forces (SimulationOptions::pair_order).
enum class PairOrder : std::uint8_t {
  /// By the pair of particle ids (id_i, id_j): a reorder of the particles leaves every pair
  /// force sum bit for bit. Fast where the ids are in spatial order (a lattice, a sorted file).
  ids,
  /// By the pair of storage slots (lower, higher): the loop follows the particles' memory
  /// whatever their ids, which pays at large N with a sort (sort_interval_steps). A reorder
  /// re-sorts the pairs; the sums then change in their rounding.
  storage,
};

/// One candidate pair, with the total force the pair policies exerted on i at the last pass.
struct PairRecord {
  Index i = 0;
  Index j = 0;
  ParticleId id_i = 0;  ///< id_i < id_j
  ParticleId id_j = 0;
  Vec3 force_i_N = Vec3::Zero();
  /// 1 when the last pass had the pair within reach of its policies (their states may be set);
  /// 0 when it was beyond: the states are default and force_i_N is zero, so a pair that stays
  /// beyond costs the pass no writes.
  std::uint32_t in_reach = 1;
  /// Bit I is set while pair policy I's state remembers something (P::remembers, for the
  /// policies that model SkipsIdlePairs; a clear bit means a default state): the pass skips
  /// the state of a pair that the policy does not act on and that it does not remember.
  std::uint32_t remembered = 0;
};
static_assert(sizeof(PairRecord) == 2 * sizeof(Index) + 2 * sizeof(ParticleId) + sizeof(Vec3) + 8,
              "PairRecord must have no implicit padding (it is written bitwise)");

template <>
struct bitwise_serializable<PairRecord> : std::true_type {};

namespace detail {
struct NoPairState {};
template <class P>
struct pair_state_vector {
  using type = NoPairState;
};
template <HasPairState P>
struct pair_state_vector<P> {
  using type = std::vector<typename P::pair_state_type>;
};

/// The order of the pair store: by id_i, then by id_j.
inline bool pair_ids_less(const PairRecord& a, const PairRecord& b) noexcept {
  return a.id_i < b.id_i || (a.id_i == b.id_i && a.id_j < b.id_j);
}

/// A record's sort key under `order`: (id_i, id_j), or (lower slot, higher slot).
struct PairKey {
  std::int64_t first = 0;
  std::int64_t second = 0;
};
inline PairKey pair_key(const PairRecord& r, PairOrder order) noexcept {
  if (order == PairOrder::ids)
    return {static_cast<std::int64_t>(r.id_i), static_cast<std::int64_t>(r.id_j)};
  return {static_cast<std::int64_t>(std::min(r.i, r.j)),
          static_cast<std::int64_t>(std::max(r.i, r.j))};
}
inline bool pair_key_less(const PairRecord& a, const PairRecord& b, PairOrder order) noexcept {
  const PairKey x = pair_key(a, order);
  const PairKey y = pair_key(b, order);
  return x.first < y.first || (x.first == y.first && x.second < y.second);
}

/// Puts items[k] for every k of [0, count) into `sorted`, in the order of key(items[k]) (a
/// PairKey, distinct for distinct items): a counting sort on the first key where it lies in
/// [0, dense_range) (the items are counted by it, placed in their run in one pass,
/// and each run, a particle's few partners, is sorted by the second key in place), so O(count +
/// range); std::sort otherwise (dense_range 0). The order is the same either way.
template <class T, class Key>
void sort_by_pair_key(std::size_t count, const auto& item, Key key, std::size_t dense_range,
                      std::vector<T>& sorted, std::vector<std::size_t>& run_start) {
  auto less = [&](const T& a, const T& b) {
    const PairKey x = key(a);
    const PairKey y = key(b);
    return x.first < y.first || (x.first == y.first && x.second < y.second);
  };
  if (dense_range == 0) {
    sorted.clear();
    sorted.reserve(count);
    for (std::size_t k = 0; k < count; ++k) sorted.push_back(item(k));
    std::sort(sorted.begin(), sorted.end(), less);
    return;
  }
  // run_start[f + 1] counts the items whose first key is f; the prefix sum makes run_start[f]
  // the first slot of run f, and it advances as the run is filled.
  run_start.assign(dense_range + 1, 0);
  for (std::size_t k = 0; k < count; ++k)
    ++run_start[static_cast<std::size_t>(key(item(k)).first) + 1];
  for (std::size_t f = 1; f < run_start.size(); ++f) run_start[f] += run_start[f - 1];
  sorted.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const T t = item(k);
    sorted[run_start[static_cast<std::size_t>(key(t).first)]++] = t;
  }
  // run_start[f] is now the end of run f, so run f is [run_start[f - 1], run_start[f]).
  std::size_t begin = 0;
  for (std::size_t f = 0; f + 1 < run_start.size(); ++f) {
    const std::size_t end = run_start[f];
    for (std::size_t m = begin + 1; m < end;
         ++m) {  // insertion sort by the second key: a run is short
      const T t = sorted[m];
      const std::int64_t second = key(t).second;
      std::size_t hole = m;
      for (; hole > begin && key(sorted[hole - 1]).second > second; --hole)
        sorted[hole] = sorted[hole - 1];
      sorted[hole] = t;
    }
    begin = end;
  }
}

/// The range of the first keys of pair records under `order` for a counting sort, or 0 where
/// they are too spread for one: slots are always below N; ids are dense where non-negative and
/// at most 2N + 1024 (always, for ids that Particles hands out).
inline std::size_t dense_key_range(std::span<const ParticleId> id, PairOrder order) {
  if (id.empty()) return 0;
  if (order == PairOrder::storage) return id.size();
  const auto [lowest, highest] = std::minmax_element(id.begin(), id.end());
  const bool dense = *lowest >= 0 && *highest <= static_cast<ParticleId>(2 * id.size() + 1024);
  return dense ? static_cast<std::size_t>(*highest) + 1 : 0;
}

/// The record of candidate c, oriented so that id_i < id_j; its states may carry over.
inline PairRecord oriented_record(const neighbour::Pair& c, std::span<const ParticleId> id) noexcept {
  Index i = c.i;
  Index j = c.j;
  if (id[i] > id[j]) std::swap(i, j);
  return PairRecord{i, j, id[i], id[j], Vec3::Zero(), 1, 0};
}

/// Writes the candidates (each pair once) into `records`, oriented (id_i < id_j) and sorted by
/// their key under `order`, reusing the capacity of `records` and `run_start` (scratch):
/// O(pairs + N) by a counting sort (sort_by_pair_key).
inline void sorted_pair_records(std::span<const neighbour::Pair> candidates,
                                std::span<const ParticleId> id, std::vector<PairRecord>& records,
                                std::vector<std::size_t>& run_start,
                                PairOrder order = PairOrder::ids) {
  sort_by_pair_key(
      candidates.size(), [&](std::size_t k) { return oriented_record(candidates[k], id); },
      [order](const PairRecord& r) { return pair_key(r, order); }, dense_key_range(id, order),
      records, run_start);
}

}  // namespace detail

template <class... Policies>
class PairStore {
  static_assert(sizeof...(Policies) <= 32, "PairRecord::remembered has one bit per policy (32)");

 public:
  [[nodiscard]] std::size_t size() const noexcept { return records_.size(); }
  [[nodiscard]] std::span<const PairRecord> records() const noexcept { return records_; }
  [[nodiscard]] std::span<PairRecord> records() noexcept { return records_; }

  template <std::size_t I>
  [[nodiscard]] auto& states() noexcept { return std::get<I>(states_); }
  template <std::size_t I>
  [[nodiscard]] const auto& states() const noexcept { return std::get<I>(states_); }

  /// The order of the pairs (the pair loop's); set before the first rebuild, or the pairs are
  /// re-sorted.
  void set_order(PairOrder order) {
    order_ = order;
    resort();
  }
  [[nodiscard]] PairOrder order() const noexcept { return order_; }

  /// Replaces the pairs with `candidates` (each pair once), carrying every state whose pair of
  /// ids persists. Out of line: inlined into the force evaluation, its sorts and merges made
  /// the compiler stop inlining the pair loop's minimum image (a sheared contact step 7% slower).
  [[gnu::noinline]] void rebuild(std::span<const neighbour::Pair> candidates, const Particles& particles) {
    detail::sorted_pair_records(candidates, particles.id(), spare_records_, run_start_, order_);
    merge_states(spare_records_, std::index_sequence_for<Policies...>{});
    records_.swap(spare_records_);
  }

  /// Refreshes the storage indices after particles were reordered (ids unchanged); in storage
  /// order, the pairs and their states are then sorted by the new slots.
  void reindex(const Particles& particles) {
    std::vector<Index> slot_of_id;  // ids are dense from 0 in practice; fall back to a search
    const auto id = particles.id();
    ParticleId max_id = 0;
    for (const auto v : id) max_id = std::max(max_id, v);
    slot_of_id.assign(static_cast<std::size_t>(max_id) + 1, 0);
    for (Index k = 0; k < id.size(); ++k) slot_of_id[static_cast<std::size_t>(id[k])] = k;
    for (auto& r : records_) {
      r.i = slot_of_id[static_cast<std::size_t>(r.id_i)];
      r.j = slot_of_id[static_cast<std::size_t>(r.id_j)];
    }
    resort();
  }

  void save(OutArchive& out) const {
    out.write(records_);
    save_states(out, std::index_sequence_for<Policies...>{});
  }
  /// Restores what save wrote, re-sorted if it was written in the other order.
  void load(InArchive& in) {
    in.read(records_);
    load_states(in, std::index_sequence_for<Policies...>{});
    refresh_remembered(std::index_sequence_for<Policies...>{});
    resort();
  }

  /// The bit of pair policy I in PairRecord::remembered.
  template <std::size_t I>
  static constexpr std::uint32_t remembered_bit = std::uint32_t{1} << I;

 private:
  bool key_less(const PairRecord& a, const PairRecord& b) const noexcept {
    return detail::pair_key_less(a, b, order_);
  }

  /// Puts the records, and every policy's states with them, in the order of their keys (after
  /// a reorder in storage order, a change of order, or a load); nothing to do when they are.
  [[gnu::noinline]] void resort() {
    const auto less = [&](const PairRecord& a, const PairRecord& b) { return key_less(a, b); };
    if (std::is_sorted(records_.begin(), records_.end(), less)) return;
    // A counting sort where the first keys are dense (slots and Particles' ids always are).
    std::int64_t smallest_first = 0;
    std::int64_t largest_first = 0;
    for (const PairRecord& r : records_) {
      smallest_first = std::min(smallest_first, detail::pair_key(r, order_).first);
      largest_first = std::max(largest_first, detail::pair_key(r, order_).first);
    }
    const bool dense = smallest_first >= 0 &&
                       largest_first <= 4 * static_cast<std::int64_t>(records_.size()) + 1024;
    const std::size_t range = dense ? static_cast<std::size_t>(largest_first) + 1 : 0;
    std::vector<std::size_t>
        permutation;  // position k of the sorted list holds record permutation[k]
    detail::sort_by_pair_key(
        records_.size(), [](std::size_t k) { return k; },
        [&](std::size_t k) { return detail::pair_key(records_[k], order_); }, range, permutation,
        run_start_);
    std::vector<PairRecord> sorted(records_.size());
    for (std::size_t k = 0; k < permutation.size(); ++k) sorted[k] = records_[permutation[k]];
    records_.swap(sorted);
    std::apply([&](auto&... states) { (permute_states(states, permutation), ...); }, states_);
  }
  template <class States>
  static void permute_states(States& states, const std::vector<std::size_t>& permutation) {
    if constexpr (!std::is_same_v<States, detail::NoPairState>) {
      States sorted(states.size());
      for (std::size_t k = 0; k < permutation.size(); ++k) sorted[k] = states[permutation[k]];
      states.swap(sorted);
    }
  }

  template <std::size_t... I>
  void merge_states(std::vector<PairRecord>& fresh, std::index_sequence<I...>) {
    (merge_one<I>(fresh), ...);
  }
  /// Carries policy I's states (and their remembered bits) of the pairs that persist.
  template <std::size_t I>
  void merge_one(std::vector<PairRecord>& fresh) {
    auto& old_states = std::get<I>(states_);
    if constexpr (!std::is_same_v<std::decay_t<decltype(old_states)>, detail::NoPairState>) {
      using State = typename std::decay_t<decltype(old_states)>::value_type;
      auto& merged = std::get<I>(spare_states_);  // the arrays of the rebuild before: no allocation
      merged.resize(fresh.size());
      std::size_t a = 0;
      for (std::size_t b = 0; b < fresh.size(); ++b) {
        while (a < records_.size() && key_less(records_[a], fresh[b])) ++a;
        const bool persists = a < records_.size() && !key_less(fresh[b], records_[a]);
        merged[b] = persists ? old_states[a] : State{};
        if (persists) fresh[b].remembered |= records_[a].remembered & remembered_bit<I>;
      }
      old_states.swap(merged);
    }
  }
  /// Sets the remembered bits from the states (after a load: a checkpoint written before the
  /// bits existed holds zero there).
  template <std::size_t... I>
  void refresh_remembered(std::index_sequence<I...>) {
    for (auto& r : records_) r.remembered = 0;
    (
        [&] {
          using P = std::tuple_element_t<I, std::tuple<Policies...>>;
          if constexpr (SkipsIdlePairs<P>) {
            const auto& s = std::get<I>(states_);
            for (std::size_t k = 0; k < records_.size(); ++k) {
              if (P::remembers(s[k])) records_[k].remembered |= remembered_bit<I>;
            }
          }
        }(),
        ...);
  }
  template <std::size_t... I>
  void save_states(OutArchive& out, std::index_sequence<I...>) const {
    (
        [&] {
          const auto& s = std::get<I>(states_);
          if constexpr (!std::is_same_v<std::decay_t<decltype(s)>, detail::NoPairState>) out.write(s);
        }(),
        ...);
  }
  template <std::size_t... I>
  void load_states(InArchive& in, std::index_sequence<I...>) {
    (
        [&] {
          auto& s = std::get<I>(states_);
          if constexpr (!std::is_same_v<std::decay_t<decltype(s)>, detail::NoPairState>) in.read(s);
        }(),
        ...);
  }

  PairOrder order_ = PairOrder::ids;
  std::vector<PairRecord> records_;
  std::tuple<typename detail::pair_state_vector<Policies>::type...> states_;
  // Scratch of rebuild (not state: never saved): the arrays swapped out at the last rebuild, and
  // the counting sort's run starts, one per id.
  std::vector<PairRecord> spare_records_;
  std::tuple<typename detail::pair_state_vector<Policies>::type...> spare_states_;
  std::vector<std::size_t> run_start_;
};

}  // namespace mrfluid
