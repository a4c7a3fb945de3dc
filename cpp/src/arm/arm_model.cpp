#include "dvf_rt/arm/arm_model.hpp"

#include <string>
#include <utility>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {
namespace {

void check_positive(const VecX& v, int dof, const std::string& what) {
  require(v.size() == dof && v.allFinite() && (v.array() > 0.0).all(),
          "ArmModel: " + what + " must hold " + std::to_string(dof) + " finite values > 0");
}

}  // namespace

ArmModel::ArmModel(DeviceModel chain, const SE3& X_ET, const VecX& acceleration, const VecX& jerk)
    : chain_(std::move(chain)), X_ET_(X_ET) {
  const int n = chain_.dof();
  require(n > 0, "ArmModel: the chain has no moving joint");
  require(chain_.lower().allFinite() && chain_.upper().allFinite(),
          "ArmModel: every joint needs position limits (a continuous joint has none)");
  require((chain_.lower().array() < chain_.upper().array()).all(),
          "ArmModel: a joint's lower position limit must be below its upper one");
  check_positive(chain_.velocity_limit(), n, "the URDF's velocity limits");
  check_positive(acceleration, n, "acceleration [rad/s^2]");
  check_positive(jerk, n, "jerk [rad/s^3]");
  require(is_finite(X_ET), "ArmModel: X_ET must be finite");
  check_pose(X_ET.matrix(), "ArmModel: X_ET");
  limits_ = {chain_.lower(), chain_.upper(), chain_.velocity_limit(), acceleration, jerk};
}

SE3 arm_tool_pose(const ArmModel& arm, DeviceData& data, const VecX& q) {
  return device_fk(arm.chain(), data, q) * arm.X_ET();
}

SE3 arm_tool_jacobian(const ArmModel& arm, DeviceData& data, const VecX& q, Mat6X* J_T) {
  const SE3 X_WT = device_jacobian(arm.chain(), data, q, J_T) * arm.X_ET();
  // Ad_{X_TW} = [[R^T, 0], [-R^T p^, R^T]] (eq. 4 of the inverse), applied block-wise.
  const Mat3 Rt = X_WT.R.transpose();
  for (int j = 0; j < J_T->cols(); ++j) {
    const Vec3 w = J_T->col(j).head<3>();
    const Vec3 v = J_T->col(j).tail<3>();
    J_T->col(j).head<3>() = Rt * w;
    J_T->col(j).tail<3>() = Rt * (v - X_WT.p.cross(w));
  }
  return X_WT;
}

}  // namespace dvf_rt
