// The simulated arm (sim/arm_sim.hpp) against closed forms on a one-joint arm (a servo's step
// response, its delay, its command filter), its reflexes on a command stream past each limit,
// and the cycle with an arm (cycle/rt_cycle.hpp) on the shipped Panda: the fixture brings the
// measured tool onto a fixed reference through the joints, within their limits, and says when
// the arm's state is missing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/sim/arm_sim.hpp"
#include "panda.hpp"

using namespace dvf_rt;
using dvf_test::panda;
using dvf_test::ready;

namespace {

// One revolute joint about z (gravity along -z: no load on it), a 2 kg bob 0.3 m out:
// M = I_zz + m r^2 = 0.01 + 0.18 kg m^2.
const char* kOneJoint = R"(<robot name="one">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0.3 0 0"/><mass value="2.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1.0" upper="1.0" velocity="2.0" effort="50"/></joint>
</robot>)";

ArmModel one_joint(double acceleration = 10.0, double jerk_limit = 1000.0) {
  VecX accel(1), jerk(1);
  accel << acceleration;
  jerk << jerk_limit;
  return ArmModel(DeviceModel::from_urdf_string(kOneJoint, "base", "arm", "test"), SE3{}, accel,
                  jerk);
}

VecX one(double v) { return VecX::Constant(1, v); }

// A command stream from rest to v within the limits: jerk-limited ramps, one value per period.
VecX ramp_value(double t, double v, double t_ramp) {
  const double s = t >= t_ramp ? 1.0 : 0.5 - 0.5 * std::cos(M_PI * t / t_ramp);
  return one(v * s);
}

}  // namespace

TEST(ArmSim, AServoedJointFollowsItsSecondOrderStepResponse) {
  // A velocity step v at t = 0, no delay or filter (limits wide enough for a step): the
  // servo's reference is q0 + v t, and e = q_d - q obeys M e'' + K_d e' + K_p e = 0 with
  // e(0) = 0, e'(0) = v; critically damped: e(t) = v t exp(-w t).
  const ArmModel arm = one_joint(1e6, 1e12);
  ArmServoConfig c;
  c.delay = 0.0;
  c.substeps = 200;  // the implicit integration's own error well under the tolerance
  ArmSim sim(arm, c, one(0.0));
  const double w = 2.0 * M_PI * c.bandwidth, v = 0.1;
  const VecX cmd = one(v);
  double peak = 0.0, worst = 0.0;
  for (int k = 1; k <= 300; ++k) {
    const double t = k / c.rate;
    sim.step(&cmd);
    ASSERT_EQ(sim.reflex(), kReflexNone);
    const double e = v * t * std::exp(-w * t);
    peak = std::max(peak, e);
    worst = std::max(worst, std::abs((v * t - sim.q()(0)) - e));
    EXPECT_NEAR(sim.q_desired()(0), v * t, 1e-12);
  }
  EXPECT_NEAR(peak, v / (w * std::exp(1.0)), 1e-6);
  EXPECT_LT(worst, 0.01 * peak);
  EXPECT_GT(worst, 0.0);
}

TEST(ArmSim, ACommandActsAfterTheDelayAndThroughTheFilter) {
  const ArmModel arm = one_joint(1e6, 1e12);
  ArmServoConfig c;
  c.delay = 0.003;
  ArmSim late(arm, c, one(0.0));
  const VecX cmd = one(0.1);
  for (int k = 0; k < 3; ++k) {
    late.step(&cmd);
    EXPECT_EQ(late.q()(0), 0.0) << k;
    EXPECT_EQ(late.qd_desired()(0), 0.0) << k;
  }
  late.step(&cmd);
  EXPECT_EQ(late.qd_desired()(0), 0.1);
  EXPECT_GT(late.q()(0), 0.0);

  // A first-order low-pass of cutoff f: about 1 - 1/e of a step after 1 / (2 pi f).
  c.delay = 0.0;
  c.filter_cutoff = 10.0;
  ArmSim filtered(arm, c, one(0.0));
  const int n = static_cast<int>(std::round(c.rate / (2.0 * M_PI * c.filter_cutoff)));
  for (int k = 0; k < n; ++k) filtered.step(&cmd);
  EXPECT_NEAR(filtered.qd_desired()(0) / 0.1, 1.0 - std::exp(-1.0), 0.02);
}

TEST(ArmSim, ACommandPastALimitStopsTheArm) {
  const ArmModel arm = one_joint();  // 2 rad/s, 10 rad/s^2, 1000 rad/s^3, [-1, 1] rad
  ArmServoConfig c;
  const double dt = 1.0 / c.rate;
  // Within every limit: a jerk-limited ramp to 1 rad/s over 0.3 s (peak 5.2 rad/s^2,
  // 183 rad/s^3), then held: no reflex until the reference reaches the position limit.
  ArmSim sim(arm, c, one(-0.8));
  int k = 0;
  for (; k < 2000 && sim.reflex() == kReflexNone; ++k) {
    const VecX cmd = ramp_value(k * dt, 1.0, 0.3);
    sim.step(&cmd);
  }
  EXPECT_EQ(sim.reflex(), kReflexPosition);
  // it passed 1 rad after 0.15 + 1.65 s of the stream
  EXPECT_NEAR(k * dt, 1.95, 0.01);
  // stopped: the reference frozen, the joint brought to rest near it
  for (int j = 0; j < 500; ++j) sim.step(nullptr);
  EXPECT_LT(std::abs(sim.qd()(0)), 1e-3);
  EXPECT_LT(std::abs(sim.q()(0) - sim.q_desired()(0)), 1e-3);
  EXPECT_EQ(sim.qd_desired()(0), 0.0);

  const auto reflex_of = [&](auto&& stream, int ticks) {
    ArmSim s(arm, c, one(0.0));
    for (int i = 0; i < ticks; ++i) {
      const VecX cmd = stream(i * dt);
      s.step(&cmd);
    }
    return s.reflex();
  };
  EXPECT_EQ(reflex_of([&](double t) { return ramp_value(t, 0.5, 0.3); }, 400), kReflexNone);
  EXPECT_TRUE(reflex_of([&](double t) { return ramp_value(t, 2.5, 1.0); }, 1100) & kReflexVelocity);
  EXPECT_TRUE(reflex_of([&](double t) { return ramp_value(t, 0.5, 0.05); }, 100) &
              kReflexAcceleration);  // peak 15.7 rad/s^2
  // a step of 5 mrad/s: 5 rad/s^2 over one period, within; its jerk 5000 rad/s^3 is not
  EXPECT_EQ(reflex_of([&](double t) { return one(t > 0.0 ? 0.005 : 0.0); }, 3), kReflexJerk);
  ArmSim bad(arm, c, one(0.0));
  const VecX nan = one(std::numeric_limits<double>::quiet_NaN());
  bad.step(&nan);
  EXPECT_EQ(bad.reflex(), kReflexBadCommand);
  EXPECT_TRUE(bad.q().allFinite());
  bad.recover();
  EXPECT_EQ(bad.reflex(), kReflexNone);
}

TEST(ArmSim, TheEncodersAreQuantised) {
  const ArmModel arm = one_joint();
  ArmServoConfig c;
  c.quantization = 1e-4;
  ArmSim sim(arm, c, one(0.12345678));
  for (int k = 0; k < 200; ++k) {
    const VecX cmd = ramp_value(k / c.rate, 0.3, 0.2);
    sim.step(&cmd);
    const double steps = sim.measured_position()(0) / c.quantization;
    EXPECT_NEAR(steps, std::round(steps), 1e-6);
    EXPECT_LE(std::abs(sim.measured_position()(0) - sim.q()(0)), 0.5 * c.quantization + 1e-12);
  }
}

TEST(ArmSim, RefusesABadConfiguration) {
  const ArmModel arm = one_joint();
  ArmServoConfig c;
  c.bandwidth = 300.0;  // past rate / 4
  EXPECT_THROW(ArmSim(arm, c, one(0.0)), std::invalid_argument);
  c = ArmServoConfig{};
  c.delay = 0.0015;  // not whole periods
  EXPECT_THROW(ArmSim(arm, c, one(0.0)), std::invalid_argument);
  EXPECT_THROW(ArmSim(arm, ArmServoConfig{}, one(1.5)), std::invalid_argument);  // past 1 rad
}

TEST(RtCycleWithArm, TheFixtureBringsTheMeasuredToolOntoItsReferenceThroughTheJoints) {
  // A fixed reference 3 mm and 0.02 rad from the tool at the Panda's ready pose; a perfect
  // servo (each command integrated exactly). The tool converges, every tick's command keeps
  // the four limits (differences of the commands, independent of the solve's own bounds),
  // and the twist the cycle reports is the joints' J qd at the measured pose.
  const ArmModel arm = panda();
  DeviceDataPtr data = make_device_data(arm.chain());
  VecX q = ready();
  const SE3 X_WT0 = arm_tool_pose(arm, *data, q);
  Vec6 offset;
  offset << 0.02, -0.01, 0.0, 0.003, 0.0, -0.001;
  const SE3 X_WD = X_WT0 * se3_exp(offset);
  FixedSource source(X_WD);
  CycleConfig config;
  config.control_rate = 1000.0;
  RtCycle cycle(source, config, arm, q);
  const ArmLimits& lim = arm.limits();
  VecX qd_prev = VecX::Zero(7), qdd_prev = VecX::Zero(7);
  Mat6X J(6, 7);
  for (int k = 0; k < 3000; ++k) {
    CycleInput in;
    in.q_arm = q.data();
    const CycleOutput& out = cycle.update(in);
    ASSERT_EQ(out.status & kArmStale, 0u);
    arm_tool_jacobian(arm, *data, q, &J);
    EXPECT_LT((out.V_cmd_T - J * out.qd_arm).norm(), 1e-12);
    const VecX qdd = (out.qd_arm - qd_prev) / config.joints.dt;
    const VecX jerk = (qdd - qdd_prev) / config.joints.dt;
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(out.qd_arm(i)), lim.velocity(i)) << k;
      ASSERT_LE(std::abs(qdd(i)), lim.acceleration(i) * (1.0 + 1e-9)) << k << " joint " << i;
      ASSERT_LE(std::abs(jerk(i)), lim.jerk(i) * (1.0 + 1e-9)) << k << " joint " << i;
    }
    qdd_prev = qdd;
    qd_prev = out.qd_arm;
    q += out.qd_arm * config.joints.dt;
  }
  const SE3 X_WT = arm_tool_jacobian(arm, *data, q, &J);
  EXPECT_LT(se3_log(X_WD.inverse() * X_WT).norm(), 1e-6);
  EXPECT_LT((J * qd_prev).norm(), 1e-6);  // at rest; the joints may still centre in the null space
}

TEST(RtCycleWithArm, AnArmSomeTicksBehindItsCommandsIsNotPartedFromThemAndABlockedOneIs) {
  // The fixture's approach to a reference 3 mm off (as above), its arm's state that of the
  // commands 8 ticks back (a driver behind its stream) or held where it started (blocked).
  const ArmModel arm = panda();
  DeviceDataPtr data = make_device_data(arm.chain());
  const VecX q0 = ready();
  Vec6 offset;
  offset << 0.0, 0.0, 0.0, 0.003, 0.0, 0.0;
  FixedSource source(arm_tool_pose(arm, *data, q0) * se3_exp(offset));
  CycleConfig config;
  config.control_rate = 1000.0;
  RtCycle behind(source, config, arm, q0), blocked(source, config, arm, q0);
  constexpr int kBehind = 8;
  std::vector<VecX> integral(1, q0);
  double largest_lag = 0.0;
  for (int k = 0; k < 200; ++k) {
    CycleInput in;
    const VecX& late = integral[std::max(0, static_cast<int>(integral.size()) - 1 - kBehind)];
    in.q_arm = late.data();
    integral.push_back(integral.back() + behind.update(in).qd_arm * config.joints.dt);
    in.q_arm = q0.data();
    blocked.update(in);
    largest_lag = std::max(largest_lag, behind.arm_parting(1));
    // the state is the integral of kBehind + 1 ticks back (the last command's included)
    ASSERT_LT(behind.arm_parting(kBehind + 2), 1e-15) << k;
  }
  EXPECT_GT(largest_lag, 1e-4);  // it did lag the newest integral
  // a blocked arm is off every integral of the trail
  EXPECT_GT(blocked.arm_parting(RtCycle::kArmTrail), 1e-4);
}

TEST(RtCycleWithArm, AMissingOrBadArmStateIsSaidAndTheLastOneUsed) {
  const ArmModel arm = panda();
  FixedSource source(SE3{});
  RtCycle cycle(source, CycleConfig{}, arm, ready());
  const SE3 start = cycle.pose();
  EXPECT_NE(cycle.update({}).status & kArmStale, 0u);
  VecX bad = ready();
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  CycleInput in;
  in.q_arm = bad.data();
  const CycleOutput& out = cycle.update(in);
  EXPECT_NE(out.status & kArmStale, 0u);
  EXPECT_TRUE(out.qd_arm.allFinite());
  EXPECT_EQ((cycle.pose().matrix() - start.matrix()).norm(), 0.0);
  VecX good = ready();
  in.q_arm = good.data();
  EXPECT_EQ(cycle.update(in).status & kArmStale, 0u);
}

TEST(RtCycleWithArm, RefusesAStartOutsideTheArmOrAMismatchedPeriod) {
  const ArmModel arm = panda();
  FixedSource source(SE3{});
  VecX q = ready();
  q(3) = 0.5;  // joint 4's range ends at -0.07 rad
  EXPECT_THROW(RtCycle(source, CycleConfig{}, arm, q), std::invalid_argument);
  CycleConfig config;
  config.joints.dt = 0.002;
  EXPECT_THROW(RtCycle(source, config, arm, ready()), std::invalid_argument);
}
