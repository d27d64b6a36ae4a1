#pragma once
/// \file pair_store.hpp
/// The current candidate pairs, in a fixed orientation (id_i < id_j) and sorted by the pair of
/// ids, with each stateful pair policy's state stored beside them in parallel arrays. When the
/// neighbour search rebuilds, the new list is sorted and merged with the old one in one linear
/// pass, so states survive rebuilds, reordering and periodic wraps, and no per-contact lookup
/// ever happens.

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/neighbour/search.hpp"

#include <algorithm>
#include <cstdint>
#include <tuple>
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
  /// beyond costs the pass no writes. A whole word, so that the record has no padding.
  std::uint64_t in_reach = 1;
};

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
}  // namespace detail

template <class... Policies>
class PairStore {
 public:
  [[nodiscard]] std::size_t size() const noexcept { return records_.size(); }
  [[nodiscard]] std::span<const PairRecord> records() const noexcept { return records_; }
  [[nodiscard]] std::span<PairRecord> records() noexcept { return records_; }

  template <std::size_t I>
  [[nodiscard]] auto& states() noexcept { return std::get<I>(states_); }
  template <std::size_t I>
  [[nodiscard]] const auto& states() const noexcept { return std::get<I>(states_); }

  /// Replaces the pairs with `candidates`, carrying every state whose pair of ids persists.
  void rebuild(std::span<const neighbour::Pair> candidates, const Particles& particles) {
    const auto id = particles.id();
    std::vector<PairRecord> fresh;
    fresh.reserve(candidates.size());
    for (const auto& c : candidates) {
      Index i = c.i;
      Index j = c.j;
      if (id[i] > id[j]) std::swap(i, j);
      fresh.push_back(PairRecord{i, j, id[i], id[j], Vec3::Zero(), 1});  // states may carry over
    }
    std::sort(fresh.begin(), fresh.end(), key_less);
    merge_states(fresh, std::index_sequence_for<Policies...>{});
    records_ = std::move(fresh);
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
  }

 private:
  static bool key_less(const PairRecord& a, const PairRecord& b) noexcept {
    return a.id_i < b.id_i || (a.id_i == b.id_i && a.id_j < b.id_j);
  }

  template <std::size_t... I>
  void merge_states(const std::vector<PairRecord>& fresh, std::index_sequence<I...>) {
    (merge_one<I>(fresh), ...);
  }
  template <std::size_t I>
  void merge_one(const std::vector<PairRecord>& fresh) {
    auto& old_states = std::get<I>(states_);
    if constexpr (!std::is_same_v<std::decay_t<decltype(old_states)>, detail::NoPairState>) {
      std::decay_t<decltype(old_states)> merged(fresh.size());
      std::size_t a = 0;
      for (std::size_t b = 0; b < fresh.size(); ++b) {
        while (a < records_.size() && key_less(records_[a], fresh[b])) ++a;
        if (a < records_.size() && !key_less(fresh[b], records_[a])) merged[b] = old_states[a];
      }
      old_states = std::move(merged);
    }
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
};

}  // namespace mrfluid
