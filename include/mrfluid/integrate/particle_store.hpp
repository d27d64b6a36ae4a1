#pragma once
/// \file particle_store.hpp
/// Per-particle state of the body policies that declare a `particle_state_type` (wall contact
/// histories, history-force memory), one array per policy, indexed by particle slot; they move
/// with their particles when a Simulation reorders them (detail::permute_slots, particles.hpp).

#include "mrfluid/core/concepts.hpp"
#include "mrfluid/core/particles.hpp"

#include <span>
#include <tuple>
#include <vector>

namespace mrfluid {

namespace detail {
struct NoParticleState {};
template <class P>
struct particle_state_vector {
  using type = NoParticleState;
};
template <HasParticleState P>
struct particle_state_vector<P> {
  using type = std::vector<typename P::particle_state_type>;
};
}  // namespace detail

template <class... Policies>
class ParticleStore {
 public:
  void resize(std::size_t n) {
    std::apply([&](auto&... s) { (resize_one(s, n), ...); }, states_);
  }
  /// Moves every state with its particle (detail::permute_slots).
  void reorder(std::span<const Index> order) {
    std::apply([&](auto&... s) { (reorder_one(s, order), ...); }, states_);
  }
  template <std::size_t I>
  [[nodiscard]] auto& states() noexcept { return std::get<I>(states_); }
  template <std::size_t I>
  [[nodiscard]] const auto& states() const noexcept { return std::get<I>(states_); }

  void save(OutArchive& out) const {
    std::apply([&](const auto&... s) { (save_one(out, s), ...); }, states_);
  }
  void load(InArchive& in) {
    std::apply([&](auto&... s) { (load_one(in, s), ...); }, states_);
  }

 private:
  template <class S>
  static void resize_one(S& s, std::size_t n) {
    if constexpr (!std::is_same_v<S, detail::NoParticleState>) s.resize(n);
  }
  template <class S>
  static void reorder_one(S& s, std::span<const Index> order) {
    if constexpr (!std::is_same_v<S, detail::NoParticleState>) detail::permute_slots(s, order);
  }
  template <class S>
  static void save_one(OutArchive& out, const S& s) {
    if constexpr (!std::is_same_v<S, detail::NoParticleState>) out.write(s);
  }
  template <class S>
  static void load_one(InArchive& in, S& s) {
    if constexpr (!std::is_same_v<S, detail::NoParticleState>) in.read(s);
  }
  std::tuple<typename detail::particle_state_vector<Policies>::type...> states_;
};

}  // namespace mrfluid
