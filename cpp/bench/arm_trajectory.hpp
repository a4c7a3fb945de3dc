// The arm rows' joint motion, shared by dvf-rt-bench and its Pinocchio baseline: about a start
// pose q0, a slow swing (0.05 rad at 0.7 Hz) and a beat (2 mrad at 40 rad/s) on every joint,
// each joint's phase its own, in closed form. The twist demanded at tick k is that of this
// motion, J(q_k) qd_k: well within the Panda's four limits (the motion itself keeps at most
// 0.30 rad/s, 4.2 rad/s^2, 133 rad/s^3).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace dvf_rt::bench {

// Tick k at 1 kHz: the joints q [rad], their velocity qd [rad/s] and acceleration qdd
// [rad/s^2]; q0 sets the joint count.
inline void arm_motion(int k, const Eigen::VectorXd& q0, Eigen::VectorXd* q, Eigen::VectorXd* qd,
                       Eigen::VectorXd* qdd) {
  constexpr double kDt = 1e-3, kSlow = 2.0 * M_PI * 0.7, kBeat = 40.0;
  const Eigen::Index n = q0.size();
  q->resize(n), qd->resize(n), qdd->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = kSlow * kDt * k + i, b = kBeat * kDt * k + 0.5 * i;
    (*q)[i] = q0[i] + 0.05 * std::sin(a) + 0.002 * std::sin(b);
    (*qd)[i] = 0.05 * kSlow * std::cos(a) + 0.002 * kBeat * std::cos(b);
    (*qdd)[i] = -0.05 * kSlow * kSlow * std::sin(a) - 0.002 * kBeat * kBeat * std::sin(b);
  }
}

}  // namespace dvf_rt::bench
