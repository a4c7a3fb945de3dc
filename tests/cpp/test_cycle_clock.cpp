// The real-time cycle on a fake clock: ticks alone define time, so the law runs every
// haptic_rate / control_rate ticks and the delay line releases on exact ticks, whatever the
// sample times that come in.
#include <gtest/gtest.h>

#include "dvf_rt/cycle/rt_cycle.hpp"

using namespace dvf_rt;

TEST(RtCycle, TimeIsTheTickCountAndTheLawRunsAtTheControlRate) {
  SE3 g_d;
  FixedSource source(g_d);
  CycleConfig config;
  config.haptic_rate = 1000.0;
  config.control_rate = 250.0;
  config.transport_delay = 0.006;
  RtCycle cycle(source, config, SE3{});
  CycleInput in;
  in.F_T << 0.0, 0.0, 0.0, 0.01, 0.0, 0.0;
  long runs = 0;
  for (long k = 0; k < 100; ++k) {
    const CycleOutput& out = cycle.update(in);
    EXPECT_EQ(out.tick, k);
    EXPECT_DOUBLE_EQ(out.t, k * 1e-3);
    EXPECT_EQ(out.control_ran, k % 4 == 0);
    runs += out.control_ran;
  }
  EXPECT_EQ(runs, 25);
}

TEST(RtCycle, DelayLineReleasesTheFirstCommandAtTheDelay) {
  SE3 g0;
  g0.p << 0.002, 0.0, 0.0;  // 2 mm from the fixed reference: the law commands a motion
  FixedSource source(SE3{});
  CycleConfig config;
  config.transport_delay = 0.007;
  RtCycle cycle(source, config, g0);
  for (long k = 0; k < 7; ++k) EXPECT_EQ(cycle.update({}).V_cmd_T.norm(), 0.0) << k;
  EXPECT_GT(cycle.update({}).V_cmd_T.norm(), 0.0);
}

TEST(RtCycle, RejectsATimingItCannotRun) {
  FixedSource source(SE3{});
  CycleConfig config;
  config.control_rate = 300.0;  // 1000 / 300 is not whole
  EXPECT_THROW(RtCycle(source, config, SE3{}), std::invalid_argument);
  config.control_rate = 200.0;
  config.transport_delay = 0.0005;
  EXPECT_THROW(RtCycle(source, config, SE3{}), std::invalid_argument);
}
