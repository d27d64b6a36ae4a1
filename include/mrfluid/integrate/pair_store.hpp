#pragma once
/// \file pair_store.hpp
/// The current candidate pairs, in a fixed orientation (id_i < id_j) and sorted by the pair of
/// ids, with each stateful pair policy's state stored beside them in parallel arrays. When the
/// neighbour search rebuilds, the new list is sorted and merged with the old one in one linear
/// pass, so states survive rebuilds, reordering and periodic wraps, and no per-contact lookup
/// ever happens.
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

/// The record of candidate c, oriented so that id_i < id_j; its states may carry over.
inline PairRecord oriented_record(const neighbour::Pair& c, std::span<const ParticleId> id) noexcept {
  Index i = c.i;
  Index j = c.j;
  if (id[i] > id[j]) std::swap(i, j);
  return PairRecord{i, j, id[i], id[j], Vec3::Zero(), 1, 0};
}

/// Writes the candidates (each pair once) into `records`, oriented and sorted by pair_ids_less,
/// reusing its capacity and that of `run_start` (scratch). Where the ids are non-negative and
/// span at most 2N + 1024 values (always, for ids that Particles hands out), a counting sort:
/// the pairs are counted by id_i, placed in their id_i's run in one pass, and each run (a
/// particle's few partners) is sorted by id_j in place, so O(pairs + ids). Otherwise std::sort.
/// The order is the same either way (the id pairs are distinct).
inline void sorted_pair_records(std::span<const neighbour::Pair> candidates,
                                std::span<const ParticleId> id, std::vector<PairRecord>& records,
                                std::vector<std::size_t>& run_start) {
  const auto [lowest, highest] = std::minmax_element(id.begin(), id.end());
  const bool dense = !id.empty() && *lowest >= 0 &&
                     *highest <= static_cast<ParticleId>(2 * id.size() + 1024);
  if (!dense) {
    records.clear();
    records.reserve(candidates.size());
    for (const auto& c : candidates) records.push_back(oriented_record(c, id));
    std::sort(records.begin(), records.end(), pair_ids_less);
    return;
  }
  // run_start[k + 1] counts the pairs whose lower id is k; the prefix sum makes run_start[k]
  // the first slot of run k, and it advances as the run is filled.
  run_start.assign(static_cast<std::size_t>(*highest) + 2, 0);
  for (const auto& c : candidates) ++run_start[static_cast<std::size_t>(std::min(id[c.i], id[c.j])) + 1];
  for (std::size_t k = 1; k < run_start.size(); ++k) run_start[k] += run_start[k - 1];
  records.resize(candidates.size());
  for (const auto& c : candidates) {
    const PairRecord r = oriented_record(c, id);
    records[run_start[static_cast<std::size_t>(r.id_i)]++] = r;
  }
  // run_start[k] is now the end of run k, so run k is [run_start[k - 1], run_start[k]).
  std::size_t begin = 0;
  for (std::size_t k = 0; k + 1 < run_start.size(); ++k) {
    const std::size_t end = run_start[k];
    for (std::size_t m = begin + 1; m < end; ++m) {  // insertion sort by id_j: a run is short
      const PairRecord r = records[m];
      std::size_t hole = m;
      for (; hole > begin && records[hole - 1].id_j > r.id_j; --hole) records[hole] = records[hole - 1];
      records[hole] = r;
    }
    begin = end;
  }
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

  /// Replaces the pairs with `candidates` (each pair once), carrying every state whose pair of
  /// ids persists.
  void rebuild(std::span<const neighbour::Pair> candidates, const Particles& particles) {
    detail::sorted_pair_records(candidates, particles.id(), spare_records_, run_start_);
    merge_states(spare_records_, std::index_sequence_for<Policies...>{});
    records_.swap(spare_records_);
  }

  /// Refreshes the storage indices after particles were reordered (ids unchanged).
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
  }

  void save(OutArchive& out) const {
    out.write(records_);
    save_states(out, std::index_sequence_for<Policies...>{});
  }
  void load(InArchive& in) {
    in.read(records_);
    load_states(in, std::index_sequence_for<Policies...>{});
    refresh_remembered(std::index_sequence_for<Policies...>{});
  }

  /// The bit of pair policy I in PairRecord::remembered.
  template <std::size_t I>
  static constexpr std::uint32_t remembered_bit = std::uint32_t{1} << I;

 private:
  static bool key_less(const PairRecord& a, const PairRecord& b) noexcept {
    return detail::pair_ids_less(a, b);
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

  std::vector<PairRecord> records_;
  std::tuple<typename detail::pair_state_vector<Policies>::type...> states_;
  // Scratch of rebuild (not state: never saved): the arrays swapped out at the last rebuild, and
  // the counting sort's run starts, one per id.
  std::vector<PairRecord> spare_records_;
  std::tuple<typename detail::pair_state_vector<Policies>::type...> spare_states_;
  std::vector<std::size_t> run_start_;
};

}  // namespace mrfluid
