// The admittance-type proxy (paper eq. 28): a first-order system on SE(3), g' = g V^b.
#pragma once

#include <cstdint>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// g_{k+1} = g_k exp(V^b dt): exact for a body velocity held over the step, and it stays on
// SE(3). Each step also removes the round-off drift of the product R_k exp(...) with one
// polar (Newton) iteration R <- R (3 I - R^T R) / 2, so R stays orthonormal to ~1e-15
// however many steps are taken. A step that cannot be taken (non-finite or non-positive dt,
// a non-finite twist, a result off SE(3)) leaves the pose as it was and says so: the pose is
// finite and a rotation always.
class Proxy {
 public:
  explicit Proxy(const SE3& g0 = SE3::identity()) : g_(g0) {}
  const SE3& pose() const { return g_; }
  void reset(const SE3& g0) { g_ = g0; }
  // kOk, kBadTiming (dt not finite and > 0) or kProxyHeld (the step was refused).
  uint32_t step(const Vec6& V_b, double dt) noexcept;
  // `steps` steps of the same twist; the flags of all of them.
  uint32_t run(const Vec6& V_b, double dt, long steps) noexcept;

 private:
  SE3 g_;
};

}  // namespace dvf_rt
