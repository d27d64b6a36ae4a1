// The contact scene timed in a translation unit that includes the whole library's physics (the
// paper scene's headers: fluid/, magnetic/, analysis/), though the scene uses none of it.
#include "paper_physics.hpp"
#include "simulation_timing.hpp"

namespace {
struct FullBuildLaw : mrfluid::contact::LinearSpringDashpot {
  using LinearSpringDashpot::LinearSpringDashpot;
};
}  // namespace

pay_only::Timing pay_only::time_full_build(std::size_t n, std::uint64_t steps) {
  return time_simulation<FullBuildLaw>(n, steps);
}
