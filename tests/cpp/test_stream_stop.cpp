// A stream stops (joint or environment): the safety machine and the real-time cycle together
// in simulated time, as the daemon's tick runs them, over 100 seeded trials: HOLD within the
// stale limit plus one tick, the reason said, and the command ramping to zero within the
// acceleration limits from there, the proxy then at rest.
#include <gtest/gtest.h>

#include <random>

#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/daemon/safety.hpp"
#include "dvf_rt/reference/surface.hpp"

using namespace dvf_rt;

TEST(StreamStop, HoldInTimeAndTheCommandRampsToRestIn100Trials) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> when(0.3, 0.8), push(-0.2, 0.2);
  const Sphere sphere(Vec3::Zero(), 0.015, 0.005, 20.0);
  int passed = 0;
  for (int trial = 0; trial < 100; ++trial) {
    SurfaceSource source(sphere);
    CycleConfig config;
    SE3 g0;
    g0.p << 0.0, 0.0, 0.017;
    RtCycle cycle(source, config, g0);
    SafetyConfig safety_config;
    SafetyMachine safety(safety_config);
    const bool joints_stop = trial % 2 == 0;
    const double t_stop = when(rng);
    CycleInput in;
    in.F_T << 0.0, 0.0, 0.0, push(rng), push(rng), 0.0;  // the hand drags the tool
    const double dt = cycle.dt(), T = dt * cycle.ticks_per_control();
    double t_hold = -1.0;
    Vec6 V_prev = Vec6::Zero();
    bool ok = true;
    for (long k = 0; k < 1500; ++k) {
      const double t = k * dt;
      SafetyInputs s;
      s.now = t;
      s.has_joint = s.has_environment = true;
      s.t_joint = joints_stop ? std::min(t, t_stop) : t;
      s.t_environment = joints_stop ? t : std::min(t, t_stop);
      s.arm = k == 0;
      safety.update(s);
      cycle.set_hold(safety.state() != SafetyState::kArmed);
      if (t_hold < 0.0 && safety.state() == SafetyState::kHold) {
        t_hold = t;
        const double limit =
            joints_stop ? safety_config.joint_stale : safety_config.environment_stale;
        ok &= t_hold - t_stop <= limit + dt + 1e-12;
        ok &= std::string(safety.reason()) ==
              (joints_stop ? "joint stream stale" : "environment stale");
      }
      const CycleOutput& out = cycle.update(in);
      if (out.control_ran && t_hold >= 0.0) {
        // within the acceleration limits of the last command, and never speeding up
        const Vec6 dV = out.V_cmd_T - V_prev;
        ok &= dV.head<3>().norm() <= config.controller.alpha_max * T * (1 + 1e-9);
        ok &= dV.tail<3>().norm() <= config.controller.a_max * T * (1 + 1e-9);
        ok &= out.V_cmd_T.norm() <= V_prev.norm() + 1e-15;
      }
      if (out.control_ran) V_prev = out.V_cmd_T;
    }
    ok &= t_hold > 0.0 && V_prev.norm() == 0.0;  // at rest by the end
    passed += ok;
  }
  EXPECT_EQ(passed, 100);
}
