#include "dvf_rt/sim/operator_arm.hpp"

#include <cmath>

#include "dvf_rt/common/check.hpp"
#include "dvf_rt/sim/wrench_profile.hpp"

namespace dvf_rt {

OperatorArm::OperatorArm(const Vec3& p_W_start, double stiffness)
    : p_W_start_(p_W_start), stiffness_(stiffness) {
  require(std::isfinite(stiffness) && stiffness >= 0.0,
          "OperatorArm: stiffness must be finite and >= 0 [N/m]");
  require(p_W_start.allFinite(), "OperatorArm: start must be finite [m]");
}

Vec6 OperatorArm::world_wrench(const Vec6& F_W_script, const SE3& X_WS) const {
  Vec6 F = F_W_script;
  F.tail<3>() -= stiffness_ * (X_WS.p - p_W_start_);
  return F;
}

Vec6 OperatorArm::stylus_wrench(const Vec6& F_W_script, const SE3& X_WS) const {
  return body_wrench(X_WS, world_wrench(F_W_script, X_WS));
}

}  // namespace dvf_rt
