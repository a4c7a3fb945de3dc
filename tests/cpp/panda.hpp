// The shipped Panda as the arm tests use it: its URDF's kinematics to the TCP, the maker's
// acceleration and jerk limits (data/panda_limits.json), and its ready pose.
#pragma once

#include "dvf_rt/arm/arm_model.hpp"

namespace dvf_test {

inline dvf_rt::ArmModel panda(const dvf_rt::SE3& X_ET = dvf_rt::SE3{}) {
  dvf_rt::VecX accel(7), jerk(7);
  accel << 15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0;
  jerk << 7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0;
  return dvf_rt::ArmModel(
      dvf_rt::DeviceModel::from_urdf_file(DVF_TEST_PANDA_URDF, "panda_link0", "panda_hand_tcp"),
      X_ET, accel, jerk);
}

// [rad] the ready pose (rounded as the tests have always taken it)
inline dvf_rt::VecX ready() {
  dvf_rt::VecX q(7);
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}

}  // namespace dvf_test
