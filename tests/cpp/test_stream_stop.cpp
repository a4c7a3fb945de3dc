// A stream stops (joint or environment): the safety machine and the real-time cycle together
// in simulated time, as the daemon's tick runs them, over 100 seeded trials: HOLD within the
// stale limit plus one tick, the reason said, and the command ramping to zero within the
// acceleration limits from there, the proxy then at rest.
#include <gtest/gtest.h>

#include <random>

#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/daemon/safety.hpp"
#include "dvf_rt/reference/measured_environment.hpp"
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

// safety.environment_stale_action = "freeze": the environment stream stops while ARMED and
// resumes later. The daemon stays ARMED and says so; past the stale limit the reference is the
// sphere where the last state put it then, still (V_d = 0); every command within the
// acceleration limits; a fresh state makes it live again. 100 seeded trials.
TEST(StreamStop, AFrozenReferenceWhenConfiguredIn100Trials) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> when(0.3, 0.6), push(-0.2, 0.2), gap(0.1, 0.3);
  const double r0 = 0.015, dr = 0.005, w = 20.0;
  const auto state_at = [&](double t) {
    EnvironmentState s;
    s.kind = EnvironmentKind::kSphere;
    s.t_env = t;
    s.num_params = 4;
    s.params[3] = r0 + dr * std::sin(w * t);
    s.dparams[3] = dr * w * std::cos(w * t);
    s.ddparams[3] = -dr * w * w * std::sin(w * t);
    return s;
  };
  int passed = 0;
  for (int trial = 0; trial < 100; ++trial) {
    SafetyConfig safety_config;
    safety_config.environment_stale_action = EnvironmentStaleAction::kFreeze;
    MeasuredEnvironment environment;
    environment.set_horizon(environment_horizon(safety_config));
    CycleConfig config;
    SE3 g0;
    g0.p << 0.0, 0.0, 0.017;
    RtCycle cycle(environment, config, g0);
    SafetyMachine safety(safety_config);
    const double t_stop = when(rng), t_resume = t_stop + gap(rng);
    CycleInput in;
    in.F_T << 0.0, 0.0, 0.0, push(rng), push(rng), 0.0;
    const double dt = cycle.dt(), T = dt * cycle.ticks_per_control();
    // The last state sent (500 Hz) and where its Taylor polynomial puts the radius at the stale
    // limit: the frozen sphere (not the true one then: 50 ms at 20 rad/s is 0.8 mm off).
    const EnvironmentState last = state_at(std::floor(t_stop / 0.002) * 0.002);
    const double h = safety_config.environment_stale, until = last.t_env + h;
    const double r_frozen = last.params[3] + last.dparams[3] * h + 0.5 * last.ddparams[3] * h * h;
    double t_env = -1.0, t_said = -1.0, t_live = -1.0;
    Vec6 V_prev = Vec6::Zero();
    bool ok = true, frozen_seen = false;
    for (long k = 0; k < 1500; ++k) {
      const double t = k * dt;
      if (k % 2 == 0 && (t < t_stop || t >= t_resume)) {  // 500 Hz states
        environment.set_state(state_at(t));
        t_env = t;
      }
      SafetyInputs s;
      s.now = t;
      s.has_joint = s.has_environment = true;
      s.t_joint = t;
      s.t_environment = t_env;
      s.arm = k == 0;
      safety.update(s);
      ok &= safety.state() == SafetyState::kArmed;
      const std::string why = safety.reason();
      if (t_said < 0.0 && why == "environment stale: reference frozen") t_said = t;
      if (t_said >= 0.0 && t_live < 0.0 && why == "environment fresh: reference live again")
        t_live = t;
      cycle.set_hold(safety.state() != SafetyState::kArmed);
      const CycleOutput& out = cycle.update(in);
      if (out.control_ran) {
        const Vec6 dV = out.V_cmd_T - V_prev;
        ok &= dV.head<3>().norm() <= config.controller.alpha_max * T * (1 + 1e-9);
        ok &= dV.tail<3>().norm() <= config.controller.a_max * T * (1 + 1e-9);
        V_prev = out.V_cmd_T;
        const Reference& ref = out.control.reference;
        if (t > until + dt && t < t_resume) {  // on the frozen sphere, which does not move
          frozen_seen = true;
          ok &= std::abs(ref.g_d.p.norm() - r_frozen) < 1e-9;
          ok &= ref.V_d.norm() < 1e-12;
        }
        if (t > t_resume + 0.05) {  // live again: on the beating sphere (within the 5 ms a
          // control period's forecast looks ahead, at its 0.1 m/s), moving with it
          ok &= std::abs(ref.g_d.p.norm() - state_at(t).params[3]) < 1e-3;
          ok &= ref.V_d.norm() > 0.0;
        }
      }
    }
    ok &= frozen_seen && t_said > 0.0 && t_said - until <= dt + 1e-12 && t_live >= t_resume;
    passed += ok;
  }
  EXPECT_EQ(passed, 100);
}
