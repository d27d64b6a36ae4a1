// The contact scene timed in a translation unit that never includes fluid/ or magnetic/.
#include "simulation_timing.hpp"

namespace {
struct LeanBuildLaw : mrfluid::contact::LinearSpringDashpot {
  using LinearSpringDashpot::LinearSpringDashpot;
};
}  // namespace

pay_only::Timing pay_only::time_lean_build(std::size_t n, std::uint64_t steps) {
  return time_simulation<LeanBuildLaw>(n, steps);
}
