// The transport-delay ring: release times, capacity and reset (control/delay_line.hpp).
#include <gtest/gtest.h>

#include "dvf_rt/control/delay_line.hpp"
#include "dvf_rt/control/proxy.hpp"

using dvf_rt::DelayLine;
using dvf_rt::Vec6;

namespace {
Vec6 v(double x) { return Vec6::Constant(x); }
}  // namespace

TEST(DelayLine, ReleasesEachCommandExactlyDelayTicksLater) {
  DelayLine line(7, 5);  // delay longer than the period: two commands in flight
  for (long k = 0; k < 40; ++k) {
    if (k % 5 == 0) line.push(k, v(static_cast<double>(k)));
    const Vec6& active = line.release(k);
    const long issued = k < 7 ? -1 : ((k - 7) / 5) * 5;  // newest command released by k
    EXPECT_EQ(active(0), issued < 0 ? 0.0 : static_cast<double>(issued)) << "tick " << k;
  }
}

TEST(DelayLine, ZeroDelayActsAtOnce) {
  DelayLine line(0, 1);
  line.push(3, v(1.5));
  EXPECT_EQ(line.release(3)(0), 1.5);
}

TEST(DelayLine, ResetDropsWhatIsInFlight) {
  DelayLine line(10, 5);
  line.push(0, v(1.0));
  line.push(5, v(2.0));
  line.reset(v(-1.0));
  EXPECT_EQ(line.release(100)(0), -1.0);
}

TEST(DelayLine, RejectsAnImpossibleGeometry) {
  EXPECT_THROW(DelayLine(-1, 5), std::invalid_argument);
  EXPECT_THROW(DelayLine(3, 0), std::invalid_argument);
}

TEST(DelayLine, CarryIsTheProxyDrivenThroughTheCommandsInFlight) {
  // The Smith predictor: the pose the proxy will reach `delay` ticks ahead, from the commands
  // already issued, equals stepping a proxy tick by tick with what the line releases.
  DelayLine line(7, 5), copy(7, 5);
  dvf_rt::SE3 g;
  g.p << 0.01, 0.0, 0.02;
  const auto command = [](long k) {
    Vec6 V;
    V << 0.1 * k, -0.2, 0.05, 0.001 * k, 0.002, -0.003;
    return V;
  };
  for (long k = 0; k < 10; ++k) {
    if (k % 5 == 0) {
      line.push(k, command(k));
      copy.push(k, command(k));
    }
    line.release(k);
    copy.release(k);
  }
  const long k = 10;
  line.push(k, command(k));  // issued now: it acts only after the delay
  copy.push(k, command(k));
  const Vec6 active = copy.release(k - 1);
  Vec6 last;
  const dvf_rt::SE3 predicted = line.carry(g, k, 7, 1e-3, active, &last);
  dvf_rt::Proxy proxy(g);
  for (long j = k; j < k + 7; ++j) proxy.step(copy.release(j), 1e-3);
  EXPECT_LT((predicted.p - proxy.pose().p).norm(), 1e-15);
  EXPECT_LT((predicted.R - proxy.pose().R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(last, command(5));  // the newest in effect before this one arrives
}
