// The daemon's safety machine in simulated time (daemon/safety.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "dvf_rt/daemon/safety.hpp"

using namespace dvf_rt;

namespace {
// Inputs at time t with both streams last heard at `last`.
SafetyInputs fresh_at(double t, double last) {
  SafetyInputs in;
  in.now = t;
  in.has_joint = in.has_environment = true;
  in.t_joint = in.t_environment = last;
  return in;
}
}  // namespace

TEST(Safety, StartsDisarmedAndRefusesToArmWithoutFreshStreams) {
  SafetyMachine m({});
  EXPECT_EQ(m.state(), SafetyState::kDisarmed);
  SafetyInputs in;
  in.arm = true;
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.state(), SafetyState::kDisarmed);
  EXPECT_STREQ(m.reason(), "no joint sample yet");
  in = fresh_at(1.0, 0.9);  // the joint stream is 100 ms old
  in.arm = true;
  m.update(in);
  EXPECT_STREQ(m.reason(), "joint stream stale");
  in = fresh_at(1.0, 0.999);
  in.arm = true;
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.state(), SafetyState::kArmed);
}

TEST(Safety, StaleJointsGiveHoldWithinTheLimitPlusOneTickAndFreshDataRearms) {
  SafetyConfig config;
  SafetyMachine m(config);
  SafetyInputs in = fresh_at(0.0, 0.0);
  in.arm = true;
  m.update(in);
  ASSERT_EQ(m.state(), SafetyState::kArmed);
  const double dt = 1e-3, stop = 0.5;  // the joint stream stops at 0.5 s
  double entered = -1.0;
  for (int k = 1; k < 2000 && entered < 0.0; ++k) {
    SafetyInputs tick = fresh_at(k * dt, std::min(k * dt, stop));
    tick.t_environment = k * dt;
    m.update(tick);
    if (m.state() == SafetyState::kHold) entered = k * dt;
  }
  EXPECT_STREQ(m.reason(), "joint stream stale");
  ASSERT_GT(entered, stop);  // it entered HOLD at all, after the stop
  EXPECT_LE(entered - stop, config.joint_stale + dt + 1e-12);
  // fresh again: ARMED only after rearm_after of fresh data
  double armed = -1.0;
  for (int k = 0; k < 1000 && armed < 0.0; ++k) {
    const double t = 1.0 + k * dt;
    m.update(fresh_at(t, t));
    if (m.state() == SafetyState::kArmed) armed = t;
  }
  ASSERT_GT(armed, 1.0);
  EXPECT_NEAR(armed - 1.0, config.rearm_after, dt + 1e-12);
  EXPECT_EQ(m.hold_episodes(), 1);
}

TEST(Safety, NonFiniteInputsInARowAndAStalledLoopGiveHold) {
  SafetyMachine m({});
  SafetyInputs in = fresh_at(0.0, 0.0);
  in.arm = true;
  m.update(in);
  in = fresh_at(0.001, 0.001);
  in.bad_in_a_row = 2;
  m.update(in);
  EXPECT_EQ(m.state(), SafetyState::kArmed);
  in.bad_in_a_row = 3;
  m.update(in);
  EXPECT_EQ(m.state(), SafetyState::kHold);
  EXPECT_STREQ(m.reason(), "non-finite inputs in a row");

  SafetyMachine stalled({});
  in = fresh_at(0.0, 0.0);
  in.arm = true;
  stalled.update(in);
  in = fresh_at(0.2, 0.2);
  in.lateness = 0.1;  // the host stalled the loop for 100 ms
  stalled.update(in);
  EXPECT_EQ(stalled.state(), SafetyState::kHold);
  EXPECT_STREQ(stalled.reason(), "loop stalled past the stale limit");
}

TEST(Safety, DisarmAndStopWinOverEverything) {
  SafetyMachine m({});
  SafetyInputs in = fresh_at(0.0, 0.0);
  in.arm = true;
  m.update(in);
  in.arm = false;
  in.disarm = true;
  m.update(in);
  EXPECT_EQ(m.state(), SafetyState::kDisarmed);
  in.disarm = false;
  in.stop = true;
  m.update(in);
  EXPECT_EQ(m.state(), SafetyState::kStopped);
  in.stop = false;
  in.arm = true;
  EXPECT_FALSE(m.update(in));
  EXPECT_EQ(m.state(), SafetyState::kStopped);
}

TEST(Safety, AnotherDaemonOnTheBusRefusesArmingAndHoldsAnArmedOne) {
  SafetyMachine m({});
  SafetyInputs in = fresh_at(0.0, 0.0);
  in.arm = true;
  in.other_daemon = true;
  EXPECT_TRUE(m.update(in));  // refused, and says why
  EXPECT_EQ(m.state(), SafetyState::kDisarmed);
  EXPECT_STREQ(m.reason(), "another dvf-rtd on this bus");
  in.other_daemon = false;
  m.update(in);
  ASSERT_EQ(m.state(), SafetyState::kArmed);
  // one appears while armed: neither may drive
  SafetyInputs later = fresh_at(0.01, 0.01);
  later.other_daemon = true;
  m.update(later);
  EXPECT_EQ(m.state(), SafetyState::kHold);
  EXPECT_STREQ(m.reason(), "another dvf-rtd on this bus");
}

// With enable_timeout, the console's enabling device must be held: arming is refused without
// it, its release (no ENABLE for longer than the timeout) gives HOLD within one tick of the
// timeout, and holding it again re-arms after rearm_after; without it, nothing of this applies.
TEST(Safety, TheEnablingDeviceMustBeHeldToArmAndItsReleaseHolds) {
  SafetyConfig config;
  config.enable_timeout = 0.1;
  SafetyMachine m(config);
  SafetyInputs in = fresh_at(1.0, 1.0);
  in.arm = true;
  EXPECT_TRUE(m.update(in));
  EXPECT_EQ(m.state(), SafetyState::kDisarmed);
  EXPECT_STREQ(m.reason(), "enabling device released");
  in.has_enable = true;
  in.t_enable = 0.85;  // heard 150 ms ago: released
  m.update(in);
  EXPECT_EQ(m.state(), SafetyState::kDisarmed);
  in.t_enable = 0.95;
  EXPECT_TRUE(m.update(in));
  ASSERT_EQ(m.state(), SafetyState::kArmed);
  const double dt = 1e-3, released = 1.2;  // ENABLE every 20 ms until 1.2 s
  double entered = -1.0;
  for (int k = 1; k < 1000 && entered < 0.0; ++k) {
    const double t = 1.0 + k * dt;
    SafetyInputs tick = fresh_at(t, t);
    tick.has_enable = true;
    tick.t_enable = std::min(std::floor(t / 0.02) * 0.02, released);
    m.update(tick);
    if (m.state() == SafetyState::kHold) entered = t;
  }
  ASSERT_GT(entered, released);  // it entered HOLD at all, after the release
  EXPECT_STREQ(m.reason(), "enabling device released");
  EXPECT_GT(entered - released, config.enable_timeout);
  EXPECT_LE(entered - released, config.enable_timeout + dt + 1e-12);
  double armed = -1.0;
  for (int k = 0; k < 1000 && armed < 0.0; ++k) {  // held again from 2 s
    const double t = 2.0 + k * dt;
    SafetyInputs tick = fresh_at(t, t);
    tick.has_enable = true;
    tick.t_enable = t;
    m.update(tick);
    if (m.state() == SafetyState::kArmed) armed = t;
  }
  ASSERT_GT(armed, 0.0);
  EXPECT_NEAR(armed - 2.0, config.rearm_after, dt + 1e-12);
  SafetyMachine none({});  // enable_timeout 0: no enabling device needed
  in = fresh_at(1.0, 1.0);
  in.arm = true;
  none.update(in);
  EXPECT_EQ(none.state(), SafetyState::kArmed);
}

TEST(Safety, WithAnArmItsStaleStateOrItsFaultGivesHoldAndItsFirstStateIsNeededToArm) {
  SafetyConfig config;
  SafetyMachine m(config);
  SafetyInputs in = fresh_at(0.0, 0.0);
  in.with_arm = true;
  in.arm = true;
  m.update(in);
  EXPECT_EQ(m.state(), SafetyState::kDisarmed);
  EXPECT_STREQ(m.reason(), "no arm state yet");
  in.has_arm = true;
  m.update(in);
  ASSERT_EQ(m.state(), SafetyState::kArmed);
  // the arm's states stop at 0.5 s: HOLD within arm_stale and one tick
  const double dt = 1e-3, stop = 0.5;
  double entered = -1.0;
  for (int k = 1; k < 2000 && entered < 0.0; ++k) {
    SafetyInputs tick = fresh_at(k * dt, k * dt);
    tick.with_arm = tick.has_arm = true;
    tick.t_arm = std::min(k * dt, stop);
    m.update(tick);
    if (m.state() == SafetyState::kHold) entered = k * dt;
  }
  EXPECT_STREQ(m.reason(), "arm state stale");
  ASSERT_GT(entered, stop);
  EXPECT_LE(entered - stop, config.arm_stale + dt + 1e-12);
  // fresh, then the arm's own fault: HOLD at once, with its reason
  for (int k = 0; k < 200; ++k) {
    SafetyInputs tick = fresh_at(1.0 + k * dt, 1.0 + k * dt);
    tick.with_arm = tick.has_arm = true;
    tick.t_arm = tick.now;
    m.update(tick);
  }
  ASSERT_EQ(m.state(), SafetyState::kArmed);
  SafetyInputs fault = fresh_at(1.2, 1.2);
  fault.with_arm = fault.has_arm = true;
  fault.t_arm = 1.2;
  fault.arm_fault = "arm parted";
  EXPECT_TRUE(m.update(fault));
  EXPECT_EQ(m.state(), SafetyState::kHold);
  EXPECT_STREQ(m.reason(), "arm parted");
}

// The limits below are found by mutation testing (scripts/mutate.py, docs/mutation.md): each
// test kills mutants the ones above let live.

TEST(Safety, AStreamAsOldAsItsLimitIsStillFreshAndOneJustOlderIsNot) {
  // limits of 1/64 s and a clock at 1 s: every age below is exact in binary
  const double limit = 1.0 / 64, now = 1.0, older = limit + std::ldexp(1.0, -20);
  SafetyConfig config;
  config.joint_stale = config.arm_stale = config.stall_limit = config.enable_timeout = limit;
  auto aged = [&](double joint, double arm, double lateness, double enable) {
    SafetyInputs in = fresh_at(now, now);
    in.t_joint = now - joint;
    in.with_arm = in.has_arm = true;
    in.t_arm = now - arm;
    in.lateness = lateness;
    in.has_enable = true;
    in.t_enable = now - enable;
    in.arm = true;
    return in;
  };
  SafetyMachine at_the_limit(config);
  at_the_limit.update(aged(limit, limit, limit, limit));
  EXPECT_EQ(at_the_limit.state(), SafetyState::kArmed) << at_the_limit.reason();
  const struct {
    SafetyInputs in;
    const char* reason;
  } past[] = {
      {aged(older, 0, 0, 0), "joint stream stale"},
      {aged(0, older, 0, 0), "arm state stale"},
      {aged(0, 0, older, 0), "loop stalled past the stale limit"},
      {aged(0, 0, 0, older), "enabling device released"},
  };
  for (const auto& c : past) {
    SafetyMachine m(config);
    m.update(aged(0, 0, 0, 0));
    ASSERT_EQ(m.state(), SafetyState::kArmed);
    m.update(c.in);
    EXPECT_EQ(m.state(), SafetyState::kHold) << c.reason;
    EXPECT_STREQ(m.reason(), c.reason);
  }
}

TEST(Safety, HoldRearmsAtTheTickRearmAfterOfFreshDataEnds) {
  SafetyConfig config;
  config.rearm_after = 0.125;  // exact in binary, as are the times below
  SafetyMachine m(config);
  SafetyInputs in = fresh_at(1.0, 1.0);
  in.arm = true;
  m.update(in);
  m.update(fresh_at(1.5, 1.0));  // the joints half a second old
  ASSERT_EQ(m.state(), SafetyState::kHold);
  m.update(fresh_at(2.0, 2.0));  // fresh from 2 s
  m.update(fresh_at(2.0625, 2.0625));
  EXPECT_EQ(m.state(), SafetyState::kHold);
  EXPECT_TRUE(m.update(fresh_at(2.125, 2.125)));
  EXPECT_EQ(m.state(), SafetyState::kArmed);
}

TEST(Safety, AnUpdateSaysItChangedSomethingOnlyWhenItDid) {
  SafetyMachine m({});
  EXPECT_FALSE(m.update(fresh_at(0.0, 0.0)));  // no arm request: nothing to do
  SafetyInputs in = fresh_at(0.001, 0.001);
  in.disarm = true;
  EXPECT_TRUE(m.update(in));  // said once ("disarm requested")...
  in.now = 0.002;
  EXPECT_FALSE(m.update(in));  // ... and not again
  in = fresh_at(0.003, 0.003);
  in.arm = true;
  EXPECT_TRUE(m.update(in));
  EXPECT_FALSE(m.update(fresh_at(0.004, 0.004)));  // ARMED and quiet
  // HOLD on a stale environment, then the joints stale too: the reason follows the first
  // fault in the machine's order, and the change is said
  SafetyInputs stale = fresh_at(0.2, 0.2);
  stale.t_environment = 0.1;
  EXPECT_TRUE(m.update(stale));
  EXPECT_STREQ(m.reason(), "environment stale");
  stale.now = 0.201;
  EXPECT_FALSE(m.update(stale));  // the same fault: nothing new
  stale.t_joint = 0.15;
  EXPECT_TRUE(m.update(stale));
  EXPECT_STREQ(m.reason(), "joint stream stale");
  EXPECT_FALSE(m.update(fresh_at(0.3, 0.3)));  // fresh again, waiting rearm_after
  EXPECT_EQ(m.state(), SafetyState::kHold);
  // DISARMED -> ARMED -> HOLD: two transitions (a reason's change is none)
  EXPECT_EQ(m.transitions(), 2);
  EXPECT_EQ(m.hold_episodes(), 1);
}

TEST(Safety, TheStaleActionsParseByTheirNamesAndNothingElse) {
  for (auto action : {EnvironmentStaleAction::kHold, EnvironmentStaleAction::kFreeze,
                      EnvironmentStaleAction::kRetract}) {
    const std::string name = environment_stale_action_name(action);
    auto parsed = action == EnvironmentStaleAction::kHold ? EnvironmentStaleAction::kRetract
                                                          : EnvironmentStaleAction::kHold;
    EXPECT_TRUE(parse_environment_stale_action(name, &parsed)) << name;
    EXPECT_EQ(parsed, action) << name;
  }
  EXPECT_EQ(std::string(environment_stale_action_name(EnvironmentStaleAction::kFreeze)), "freeze");
  auto kept = EnvironmentStaleAction::kFreeze;
  EXPECT_FALSE(parse_environment_stale_action("stop", &kept));
  EXPECT_EQ(kept, EnvironmentStaleAction::kFreeze);
}
