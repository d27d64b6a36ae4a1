#pragma once
/// \file flow.hpp
/// Background (undisturbed) flows, prescribed: the coupling is one-way, particles do not change
/// the flow (docs/fluid.md says what that leaves out).
///
/// A flow is any class with these `const` members (concept `BackgroundFlow`), x [m], t [s]:
///
/// | expression                        | type | meaning                                          |
/// |-----------------------------------|------|--------------------------------------------------|
/// | `f.velocity(x, t)`                | Vec3 | u(x, t) [m/s]                                    |
/// | `f.velocity_gradient(x, t)`       | Mat3 | G_ij = du_i / dx_j [1/s]                         |
/// | `f.material_derivative(x, t)`     | Vec3 | Du/Dt = du/dt + (u . grad) u = du/dt + G u [m/s^2] |
/// | `F::is_still` (optional)          | bool | true: u = 0 everywhere, policies skip the flow   |
///
/// Derived here: the fluid angular velocity Omega = (1/2) curl u, which rotational drag relaxes
/// towards, and the rate of change of u seen along a path moving at v,
/// du/dt|_v = Du/Dt + G (v - u).
///
/// This header holds `StillFluid` and `UserFlow` (a user's callable returning a FlowSample);
/// simple shear between the z walls is `CouetteFlow` (couette_flow.hpp).

#include "mrfluid/core/types.hpp"

#include <concepts>
#include <type_traits>
#include <utility>

namespace mrfluid::fluid {

/// Everything a policy may ask of a flow at one point and time.
struct FlowSample {
  Vec3 velocity_m_s = Vec3::Zero();                ///< u [m/s]
  Mat3 velocity_gradient_1_s = Mat3::Zero();       ///< G_ij = du_i/dx_j [1/s]
  Vec3 material_derivative_m_s2 = Vec3::Zero();    ///< Du/Dt [m/s^2]
};

template <class F>
concept BackgroundFlow = requires(const F& f, const Vec3& x, double t) {
  { f.velocity(x, t) } -> std::convertible_to<Vec3>;
  { f.velocity_gradient(x, t) } -> std::convertible_to<Mat3>;
  { f.material_derivative(x, t) } -> std::convertible_to<Vec3>;
};

/// True for flows that declare `static constexpr bool is_still = true` (u = 0 everywhere).
template <class F>
inline constexpr bool is_still_v = [] {
  if constexpr (requires { F::is_still; }) {
    return static_cast<bool>(F::is_still);
  } else {
    return false;
  }
}();

/// Omega = (1/2) curl u [rad/s] from the velocity gradient G_ij = du_i/dx_j.
[[nodiscard]] inline Vec3 half_vorticity(const Mat3& gradient_1_s) noexcept {
  return 0.5 * Vec3(gradient_1_s(2, 1) - gradient_1_s(1, 2), gradient_1_s(0, 2) - gradient_1_s(2, 0),
                    gradient_1_s(1, 0) - gradient_1_s(0, 1));
}

/// du/dt along a path through x moving at v [m/s^2]: Du/Dt + G (v - u).
template <BackgroundFlow F>
[[nodiscard]] Vec3 rate_along_path(const F& flow, const Vec3& x_m, const Vec3& v_m_s, double t_s) {
  const Vec3 u = flow.velocity(x_m, t_s);
  return flow.material_derivative(x_m, t_s) + flow.velocity_gradient(x_m, t_s) * (v_m_s - u);
}

/// Fluid at rest everywhere. Policies over a still fluid compile the flow away.
struct StillFluid {
  static constexpr bool is_still = true;
  [[nodiscard]] Vec3 velocity(const Vec3&, double) const noexcept { return Vec3::Zero(); }
  [[nodiscard]] Mat3 velocity_gradient(const Vec3&, double) const noexcept { return Mat3::Zero(); }
  [[nodiscard]] Vec3 material_derivative(const Vec3&, double) const noexcept { return Vec3::Zero(); }
};

/// A flow given by a user's callable `FlowSample f(const Vec3& x_m, double t_s)` returning u, its
/// gradient and its material derivative at (x, t). The callable must be consistent (the library
/// cannot check that G is the gradient of u); it should be cheap, since each query calls it once.
/// Example, solid-body rotation about z at rate w: u = w e_z x x, G = w [[0,-1,0],[1,0,0],[0,0,0]],
/// Du/Dt = G u = -w^2 (x, y, 0).
template <class F>
  requires std::is_invocable_r_v<FlowSample, const F&, const Vec3&, double>
class UserFlow {
 public:
  explicit UserFlow(F sample) : sample_(std::move(sample)) {}

  [[nodiscard]] FlowSample sample(const Vec3& x_m, double t_s) const { return sample_(x_m, t_s); }
  [[nodiscard]] Vec3 velocity(const Vec3& x_m, double t_s) const { return sample_(x_m, t_s).velocity_m_s; }
  [[nodiscard]] Mat3 velocity_gradient(const Vec3& x_m, double t_s) const {
    return sample_(x_m, t_s).velocity_gradient_1_s;
  }
  [[nodiscard]] Vec3 material_derivative(const Vec3& x_m, double t_s) const {
    return sample_(x_m, t_s).material_derivative_m_s2;
  }

 private:
  F sample_;
};

static_assert(BackgroundFlow<StillFluid> && is_still_v<StillFluid>);

}  // namespace mrfluid::fluid
