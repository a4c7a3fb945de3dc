// adaptive_window against its definition, checked window by window, on quantized encoder
// samples (where a residual of exactly one step is common) in a ring that wraps.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dvf_rt/device/estimator.hpp"

using namespace dvf_rt;

namespace {
// The longest m whose line from y_m to y_0 passes within band of every y_i, 0 < i < m.
int by_definition(const std::vector<double>& back, int windows, double band) {
  int best = 1;
  for (int m = 2; m <= windows; ++m) {
    const double s = (back[0] - back[m]) / m;
    for (int i = 1; i < m; ++i) {
      if (std::abs(back[i] - (back[0] - s * i)) > band * (1.0 + 1e-9)) return best;
    }
    best = m;
  }
  return best;
}
}  // namespace

TEST(AdaptiveWindow, IsTheLongestEndFitLineWithinTheBand) {
  constexpr double step = 1e-4;  // [rad] the encoder's resolution
  constexpr int rows = 75, windows = 60;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> ring(rows), back(windows + 1);
  int lengths[3] = {0, 0, 0};  // windows found: short (< 10), middle, the longest
  for (int trial = 0; trial < 5000; ++trial) {
    // [rad per sample]: from crawling a step in 30 samples to 30 steps per sample, and a
    // curvature that shortens the window (1e-7 to 1e-4 rad per sample squared)
    const double speed = 3e-6 * u(rng) * std::pow(10.0, static_cast<int>(2.5 * (u(rng) + 1)));
    const double curve = 1e-7 * u(rng) * std::pow(10.0, static_cast<int>(2 * (u(rng) + 1)));
    const int newest = trial % rows;  // every position of the ring, wrapping
    for (int i = 0; i <= windows; ++i) {
      const double k = windows - i;  // samples since the oldest
      const double raw = 0.3 + speed * k + curve * k * k + 1e-5 * std::sin(0.2 * i + trial);
      back[i] = std::round(raw / step) * step;
      ring[(newest - i + rows) % rows] = back[i];
    }
    const int m = adaptive_window(ring.data(), rows, newest, windows, step);
    ASSERT_EQ(m, by_definition(back, windows, step)) << "trial " << trial;
    ++lengths[m < 10 ? 0 : m < windows ? 1 : 2];
  }
  // the cases are not all one kind: short, middle and full windows all occur
  EXPECT_GT(lengths[0], 100);
  EXPECT_GT(lengths[1], 100);
  EXPECT_GT(lengths[2], 100);
}
