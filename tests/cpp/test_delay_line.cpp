// The transport-delay ring: release times, capacity and reset (control/delay_line.hpp).
#include <gtest/gtest.h>

#include "dvf_rt/control/delay_line.hpp"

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
