// A robot arm for the fixture to act on (the paper's admittance-type manipulator): a URDF's
// chain read as the device's is (device/model.hpp: urdfdom, KDL), a tool frame T fixed on its
// flange E, and the joint limits a URDF lacks (acceleration, jerk: the maker's figures).
// The fixture's robot state g (eq. 19) is the tool's measured pose X_WT = FK(q) X_ET.
#pragma once

#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

struct ArmLimits {
  VecX lower, upper;  // [rad] position (the URDF's)
  VecX velocity;      // [rad/s] (the URDF's)
  VecX acceleration;  // [rad/s^2]
  VecX jerk;          // [rad/s^3]
};

class ArmModel {
 public:
  // `chain` from the arm's base (the world W) to its flange E; `X_ET` the tool on the flange.
  // Throws std::invalid_argument unless every joint has finite position and velocity limits
  // and `acceleration` and `jerk` hold dof() finite values > 0.
  ArmModel(DeviceModel chain, const SE3& X_ET, const VecX& acceleration, const VecX& jerk);

  int dof() const { return chain_.dof(); }
  const DeviceModel& chain() const { return chain_; }
  const SE3& X_ET() const { return X_ET_; }
  const ArmLimits& limits() const { return limits_; }

 private:
  DeviceModel chain_;
  SE3 X_ET_;
  ArmLimits limits_;
};

// The tool's pose X_WT = FK(q) X_ET (allocation-free, into `data`: make_device_data(chain())).
SE3 arm_tool_pose(const ArmModel& arm, DeviceData& data, const VecX& q);
// The same and the tool's body Jacobian, rotation first: V^b_T = J_T qd with
// J_T = Ad_{X_WT^-1} J_s (eq. 4; J_s the chain's spatial Jacobian), 6 x dof().
SE3 arm_tool_jacobian(const ArmModel& arm, DeviceData& data, const VecX& q, Mat6X* J_T);

}  // namespace dvf_rt
