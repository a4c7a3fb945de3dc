// The virtual device under a scripted hand, sample by sample: the test bench of the wrench
// estimator (eq. 29), which reads `q_meas` and must give back `F_S` / `F_B`.
#pragma once

#include <vector>

#include "dvf_rt/device/virtual_device.hpp"
#include "dvf_rt/sim/wrench_profile.hpp"

namespace dvf_rt {

// One row per sample period of the device (its own rate); matrices row-major.
struct DeviceRun {
  long n = 0;
  int dof = 0;
  std::vector<double> t;       // [s] device time of the sample
  std::vector<double> q;       // [rad] true joints, n x dof
  std::vector<double> q_meas;  // [rad] encoder readings, n x dof
  std::vector<double> F_S;     // [N m, N] the hand's wrench, stylus frame, n x 6
  std::vector<double> F_B;     // [N m, N] the same about the base origin, base axes, n x 6
  std::vector<double> X_BS;    // stylus pose in the base, n x 16
};

// Runs `device` for `duration` [s] under the hand (world axes = base axes, at the stylus).
// Throws for a bad duration.
DeviceRun run_device(VirtualDevice& device, const WrenchProfileConfig& hand, double duration);

}  // namespace dvf_rt
