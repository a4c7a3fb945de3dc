// What the bindings' input checks keep Python from reaching: NaN poses and twists inside the
// loop. The controller and the proxy must stay finite and within their limits regardless.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dvf_rt/control/controller.hpp"
#include "dvf_rt/control/proxy.hpp"

using namespace dvf_rt;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ControllerConfig limited() {
  ControllerConfig c;
  c.v_max = 0.05;
  c.w_max = 1.0;
  c.a_max = 2.0;
  c.alpha_max = 20.0;
  return c;
}
}  // namespace

TEST(Controller, NonFinitePoseGivesTheStopRampWithEveryTermZeroed) {
  Controller ctrl(limited(), 0.005);
  SE3 g;
  g.p << 0.01, 0.0, 0.0;
  ControllerOutput out;
  for (int k = 0; k < 20; ++k) ctrl.update(g, SE3{}, Vec6::Zero(), {}, Vec6::Zero(), 0.005, out);
  const Vec6 last = out.V_cmd;
  ASSERT_GT(last.norm(), 0.0);
  SE3 bad = g;
  bad.p(1) = kNaN;
  ctrl.update(bad, SE3{}, Vec6::Zero(), {}, Vec6::Zero(), 0.005, out);
  EXPECT_TRUE(out.status & kUnsafeCommand);
  EXPECT_TRUE(out.V_cmd.allFinite());
  EXPECT_TRUE(out.terms.V_fb.allFinite() && out.terms.log_e.allFinite());
  EXPECT_TRUE(within_limits(ctrl.config(), out.V_cmd, last, 0.005));
  EXPECT_LT(out.V_cmd.norm(), last.norm());  // slowing down, not jumping to zero
}

TEST(Controller, StopRampReachesRestWithinTheAccelerationLimit) {
  const ControllerConfig c = limited();
  Vec6 V;
  V << 0.5, 0.0, 0.0, 0.04, 0.0, 0.0;
  int steps = 0;
  while (V.norm() > 0.0 && steps < 1000) {
    const Vec6 next = stop_ramp(c, V, 0.005);
    EXPECT_TRUE(within_limits(c, next, V, 0.005));
    V = next;
    ++steps;
  }
  EXPECT_EQ(V.norm(), 0.0);
  // |w| = 0.5 rad/s at 20 rad/s^2 over 5 ms periods needs 5 steps; one more for round-off.
  EXPECT_LE(steps, 6);
}

TEST(Proxy, RefusesANonFiniteTwistAndKeepsItsPose) {
  SE3 g0;
  g0.p << 0.01, 0.02, 0.03;
  Proxy proxy(g0);
  Vec6 V = Vec6::Zero();
  V(2) = kNaN;
  EXPECT_EQ(proxy.step(V, 1e-3), kProxyHeld);
  V(2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(proxy.step(V, 1e-3), kProxyHeld);
  EXPECT_EQ(proxy.pose().p, g0.p);
  EXPECT_EQ(proxy.pose().R, g0.R);
}
