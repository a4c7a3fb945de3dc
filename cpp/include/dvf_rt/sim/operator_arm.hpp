// The operator's arm holding a device's stylus: a spring pulling the stylus back to where it
// started, which a scripted hand needs to stay in the device's workspace. The simulator and
// the virtual device peer (dvf-rt device) both push the stylus through it.
#pragma once

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

class OperatorArm {
 public:
  static constexpr double kDefaultStiffness = 2.0;  // [N/m]

  // Throws std::invalid_argument unless stiffness is finite and >= 0 and p_W_start finite.
  OperatorArm(const Vec3& p_W_start, double stiffness = kDefaultStiffness);

  // The hand's (m, f) at the tip in world axes (a WrenchProfile's sample) less the spring at
  // the stylus pose X_WS: in world axes (F_hand) and in the stylus frame (what the device
  // feels, body_wrench of it).
  Vec6 world_wrench(const Vec6& F_W_script, const SE3& X_WS) const;
  Vec6 stylus_wrench(const Vec6& F_W_script, const SE3& X_WS) const;

  double stiffness() const { return stiffness_; }
  const Vec3& start() const { return p_W_start_; }

 private:
  Vec3 p_W_start_;
  double stiffness_;
};

}  // namespace dvf_rt
