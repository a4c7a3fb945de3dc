#include "dvf_rt/control/proxy.hpp"

#include <cmath>

namespace dvf_rt {

uint32_t Proxy::step(const Vec6& V_b, double dt) noexcept {
  if (!(std::isfinite(dt) && dt > 0.0)) return kBadTiming;
  if (!V_b.allFinite()) return kProxyHeld;
  // eq. 28 over one step, then one polar iteration against round-off drift.
  SE3 next = g_ * se3_exp(dt * V_b);
  next.R = 0.5 * next.R * (3.0 * Mat3::Identity() - next.R.transpose() * next.R);
  const double drift = (next.R.transpose() * next.R - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (!is_finite(next) || !(drift < 1e-9)) return kProxyHeld;
  g_ = next;
  return kOk;
}

uint32_t Proxy::run(const Vec6& V_b, double dt, long steps) noexcept {
  uint32_t status = kOk;
  for (long k = 0; k < steps; ++k) status |= step(V_b, dt);
  return status;
}

}  // namespace dvf_rt
