#include "dvf_rt/control/proxy.hpp"

namespace dvf_rt {

void Proxy::step(const Vec6& V_b, double dt) {
  g_ = g_ * se3_exp(dt * V_b);
  g_.R = 0.5 * g_.R * (3.0 * Mat3::Identity() - g_.R.transpose() * g_.R);
}

}  // namespace dvf_rt
