// A sender's clock onto the run clock by the smallest delay seen (daemon/clock_map.hpp).
#include <gtest/gtest.h>

#include <random>

#include "dvf_rt/daemon/clock_map.hpp"

TEST(ClockMap, RecoversTheOffsetPlusTheSmallestDelayUnderJitter) {
  dvf_rt::ClockMap map;
  std::mt19937 rng(7);
  std::exponential_distribution<double> jitter(1.0 / 2e-4);  // 0.2 ms mean
  const double offset = -1.7e9, min_delay = 5e-5;
  double mapped = 0.0, t_sample = 0.0;
  for (int k = 0; k < 5000; ++k) {
    t_sample = 1e-3 * k;
    const double t_recv = t_sample + min_delay + jitter(rng);
    mapped = map.map(t_sample - offset, t_recv);
  }
  // Mapped times sit at the sampling instant plus the smallest delay, not the jitter.
  EXPECT_NEAR(mapped - t_sample, min_delay, 2e-5);
}

TEST(ClockMap, FollowsASenderClockThatRunsSlow) {
  dvf_rt::ClockMap map(1e-4);
  double err = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = 1e-3 * k;
    const double sender = t * (1.0 - 5e-5);  // 50 ppm slow
    err = map.map(sender, t) - t;
  }
  EXPECT_LT(std::abs(err), 1e-5);
}
