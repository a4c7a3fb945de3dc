#include "dvf_rt/sim/device_run.hpp"

#include <cmath>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {

DeviceRun run_device(VirtualDevice& device, const WrenchProfileConfig& profile, double duration) {
  const double rate = device.rate();
  require(std::isfinite(duration) && duration >= 0.0 && duration * rate < 1e9,
          "run_device: duration must be >= 0 [s] and at most 1e9 samples");
  WrenchProfile hand(profile);
  DeviceRun run;
  run.n = std::lround(duration * rate);
  run.dof = static_cast<int>(device.q().size());
  const size_t n = static_cast<size_t>(run.n), dof = static_cast<size_t>(run.dof);
  run.t.resize(n);
  run.q.resize(n * dof);
  run.q_meas.resize(n * dof);
  run.F_S.resize(n * 6);
  run.F_B.resize(n * 6);
  run.X_BS.resize(n * 16);
  for (size_t k = 0; k < n; ++k) {
    const SE3 X_BS = device.stylus_pose();
    const Vec6 F_world = hand.sample(device.time(), 1.0 / rate, SE3::identity());
    const Vec6 F_S = body_wrench(X_BS, F_world);
    // F_B about the base origin: F_S = Ad_{X_BS}^T F_B.
    const Vec6 F_B = adjoint(X_BS.inverse()).transpose() * F_S;
    run.t[k] = device.time();
    const VecX meas = device.measured();
    for (size_t i = 0; i < dof; ++i) {
      run.q[k * dof + i] = device.q()(i);
      run.q_meas[k * dof + i] = meas(i);
    }
    for (int i = 0; i < 6; ++i) {
      run.F_S[k * 6 + i] = F_S(i);
      run.F_B[k * 6 + i] = F_B(i);
    }
    const Mat4 G = X_BS.matrix();
    for (int i = 0; i < 16; ++i) run.X_BS[k * 16 + i] = G(i / 4, i % 4);
    device.step(F_S);
  }
  return run;
}

}  // namespace dvf_rt
