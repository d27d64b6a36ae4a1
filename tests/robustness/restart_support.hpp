#pragma once
// The paper's composition (examples/paper_physics.hpp) with the Basset history force added, for
// the determinism and restart tests: every kind of state a checkpoint must carry is live in it
// (pair and wall contact histories, history-force memory, the Verlet list, the held magnetic
// forces and the solver's warm start).
#include "../../examples/paper_physics.hpp"

#include <mrfluid/fluid/history_force.hpp>

#include <cstddef>
#include <cstring>
#include <utility>
#include <vector>

namespace mrfluid::test {

/// `forces` with one more policy appended (copies of the others).
template <class... P, class Extra>
Forces<P..., Extra> with_policy(const Forces<P...>& forces, Extra extra) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return Forces<P..., Extra>{forces.template get<I>()..., std::move(extra)};
  }(std::index_sequence_for<P...>{});
}

using PaperHistory = fluid::BassetHistory<fluid::StillFluid>;
using PaperPhysicsWithHistory =
    decltype(with_policy(std::declval<const paper::Physics<fluid::StillFluid>&>(), std::declval<PaperHistory>()));
using PaperSimulationWithHistory = Simulation<VelocityVerlet, neighbour::VerletList<>, PaperPhysicsWithHistory>;
/// The history policy's index: the last one, after the paper's.
inline constexpr std::size_t kHistoryIndex = PaperPhysicsWithHistory::size - 1;

/// The still-fluid paper scene from `c` (particles placed from its seed), with BassetHistory and
/// a Verlet skin of `skin_m` (small skins rebuild the list every few tens of steps).
inline PaperSimulationWithHistory paper_simulation_with_history(const paper::Config& c, double skin_m) {
  const auto base = paper::make_simulation(paper::Scene::chain_formation, c, fluid::StillFluid{});
  const fluid::FluidProperties oil{.density_kg_m3 = paper::Config::fluid_density_kg_m3,
                                   .viscosity_Pa_s = paper::Config::viscosity_Pa_s};
  const SimulationOptions options{.time_step_s = c.time_step_s,
                                  .extra_neighbour_gap_m = analysis::required_neighbour_gap_m(base.particles()),
                                  .slow_interval_steps = c.magnetic_interval};
  return PaperSimulationWithHistory{base.particles(), base.domain(),
                                    with_policy(base.forces(), PaperHistory{oil, {.time_step_s = c.time_step_s}}),
                                    options, neighbour::VerletList<>{skin_m}};
}

/// The whole checkpointable state of a simulation, as bytes.
template <class Sim>
std::vector<std::byte> state_bytes(const Sim& sim) {
  OutArchive out;
  sim.save(out);
  return out.bytes();
}

/// True when two vectors of trivially copyable values are equal bit for bit (so -0.0 != 0.0 and
/// NaN == NaN of the same payload, unlike ==).
template <class T>
bool bitwise_equal(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size_bytes()) == 0);
}

/// Contact histories (tangential displacement, touching) and history-force memory equal bit
/// for bit, field by field.
template <class Sim>
bool same_history(const Sim& a, const Sim& b) {
  const auto& pa = a.template pair_states<0>();
  const auto& pb = b.template pair_states<0>();
  if (pa.size() != pb.size()) return false;
  for (std::size_t k = 0; k < pa.size(); ++k) {
    if (pa[k].touching != pb[k].touching ||
        std::memcmp(pa[k].tangential_displacement_m.data(), pb[k].tangential_displacement_m.data(), sizeof(Vec3)) != 0) {
      return false;
    }
  }
  const auto& ha = a.template particle_states<kHistoryIndex>();
  const auto& hb = b.template particle_states<kHistoryIndex>();
  if (ha.size() != hb.size()) return false;
  for (std::size_t i = 0; i < ha.size(); ++i) {
    if (!bitwise_equal<Vec3>(ha[i].tail_mode_m_s15, hb[i].tail_mode_m_s15) ||
        !bitwise_equal<Vec3>(ha[i].window_increment_m_s, hb[i].window_increment_m_s) ||
        ha[i].ring_head != hb[i].ring_head) {
      return false;
    }
  }
  return true;
}

}  // namespace mrfluid::test
