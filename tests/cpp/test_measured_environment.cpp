// The environment as the daemon knows it: the third derivative it derives from two successive
// states, against the closed-form motion it forecasts (docs/math.md's bounds).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dvf_rt/reference/measured_environment.hpp"

using namespace dvf_rt;

namespace {
constexpr double kR0 = 0.015, kA = 0.005, kW = 40.0;  // [m], [m], [rad/s]: the paper's sphere

// The closed form r = r0 + A sin(w t) and its first two derivatives, as environment_t has them.
EnvironmentState sphere_at(double t) {
  EnvironmentState s;
  s.kind = EnvironmentKind::kSphere;
  s.num_params = 4;
  s.t_env = t;
  s.params[3] = kR0 + kA * std::sin(kW * t);
  s.dparams[3] = kA * kW * std::cos(kW * t);
  s.ddparams[3] = -kA * kW * kW * std::sin(kW * t);
  return s;
}

// The radius and its rate the environment forecasts at t: the reference's distance from the
// centre along +z, and its velocity there (eq. 12: V_d = r' n, the centre fixed).
void forecast(MeasuredEnvironment& e, double t, double* r, double* rate) {
  SE3 g;
  g.p = Vec3(0.0, 0.0, 0.02);
  const Reference& ref = e.reference(g, t);
  *r = ref.g_d.p.z();
  *rate = ref.V_d.tail<3>().z();
}

// The second-order polynomial of one state at t (what the forecast is without a third term).
void second_order(const EnvironmentState& s, double t, double* r, double* rate) {
  const double h = t - s.t_env;
  *r = s.params[3] + h * (s.dparams[3] + 0.5 * h * s.ddparams[3]);
  *rate = s.dparams[3] + h * s.ddparams[3];
}
}  // namespace

TEST(MeasuredEnvironment, TheThirdDerivativeOfTwoStatesBringsTheForecastWithinItsBound) {
  for (double dt : {0.001, 0.002, 0.005}) {  // states at 1 kHz, 500 Hz, 200 Hz
    for (double phase : {0.0, 0.4, 1.3, 2.9}) {
      const double t1 = phase / kW, t2 = t1 + dt;
      MeasuredEnvironment e;
      ASSERT_TRUE(e.set_state(sphere_at(t1)));
      ASSERT_TRUE(e.set_state(sphere_at(t2)));
      for (double h : {0.0005, 0.0015, 0.003, 0.0045}) {
        double r, rate, r2, rate2;
        forecast(e, t2 + h, &r, &rate);
        second_order(sphere_at(t2), t2 + h, &r2, &rate2);
        const double t = t2 + h;
        const double r_true = kR0 + kA * std::sin(kW * t);
        const double rate_true = kA * kW * std::cos(kW * t);
        // |p''' estimate - p'''| <= A w^4 dt (mean value), plus the Taylor remainder
        const double w4 = kA * std::pow(kW, 4);
        EXPECT_LE(std::abs(r - r_true), w4 * h * h * h * (h / 24.0 + dt / 6.0) + 1e-15)
            << dt << " " << phase << " " << h;
        EXPECT_LE(std::abs(rate - rate_true), w4 * h * h * (h / 6.0 + dt / 2.0) + 1e-13)
            << dt << " " << phase << " " << h;
        // and the second-order forecast's rate error is its own bound's size: the term acts
        const double rate_bound2 = kA * std::pow(kW, 3) * h * h / 2.0;
        if (std::abs(std::cos(kW * t)) > 0.5 && dt <= 0.002) {
          EXPECT_GT(std::abs(rate2 - rate_true), 0.2 * rate_bound2);
          EXPECT_LT(std::abs(rate - rate_true), 0.5 * std::abs(rate2 - rate_true));
        }
      }
    }
  }
}

TEST(MeasuredEnvironment, WithoutAComparablePredecessorTheForecastIsSecondOrder) {
  const double t1 = 0.3, t = 0.3 + MeasuredEnvironment::kJerkSpan + 0.001;
  double r, rate, r2, rate2;
  // the first state
  MeasuredEnvironment first;
  ASSERT_TRUE(first.set_state(sphere_at(t1)));
  forecast(first, t1 + 0.002, &r, &rate);
  second_order(sphere_at(t1), t1 + 0.002, &r2, &rate2);
  EXPECT_NEAR(r, r2, 1e-15);
  EXPECT_NEAR(rate, rate2, 1e-14);
  // a state further than kJerkSpan after its predecessor
  MeasuredEnvironment gap;
  ASSERT_TRUE(gap.set_state(sphere_at(t1)));
  ASSERT_TRUE(gap.set_state(sphere_at(t)));
  forecast(gap, t + 0.002, &r, &rate);
  second_order(sphere_at(t), t + 0.002, &r2, &rate2);
  EXPECT_NEAR(r, r2, 1e-15);
  EXPECT_NEAR(rate, rate2, 1e-14);
  // an older state than the last (out of order): none either
  MeasuredEnvironment back;
  ASSERT_TRUE(back.set_state(sphere_at(t1 + 0.001)));
  ASSERT_TRUE(back.set_state(sphere_at(t1)));
  forecast(back, t1 + 0.002, &r, &rate);
  second_order(sphere_at(t1), t1 + 0.002, &r2, &rate2);
  EXPECT_NEAR(rate, rate2, 1e-14);
  // another kind in between
  MeasuredEnvironment kinds;
  ASSERT_TRUE(kinds.set_state(sphere_at(t1)));
  EnvironmentState plane;
  plane.kind = EnvironmentKind::kPlane;
  plane.num_params = 6;
  plane.t_env = t1 + 0.0005;
  plane.params[5] = 1.0;
  ASSERT_TRUE(kinds.set_state(plane));
  ASSERT_TRUE(kinds.set_state(sphere_at(t1 + 0.001)));
  forecast(kinds, t1 + 0.003, &r, &rate);
  second_order(sphere_at(t1 + 0.001), t1 + 0.003, &r2, &rate2);
  EXPECT_NEAR(rate, rate2, 1e-14);
}

TEST(MeasuredEnvironment, TheSameStateAgainKeepsItsThirdDerivative) {
  MeasuredEnvironment e, again;
  for (MeasuredEnvironment* m : {&e, &again}) {
    ASSERT_TRUE(m->set_state(sphere_at(0.100)));
    ASSERT_TRUE(m->set_state(sphere_at(0.101)));
  }
  ASSERT_TRUE(again.set_state(sphere_at(0.101)));
  double r, rate, r_again, rate_again;
  forecast(e, 0.1035, &r, &rate);
  forecast(again, 0.1035, &r_again, &rate_again);
  EXPECT_EQ(r, r_again);
  EXPECT_EQ(rate, rate_again);
}

TEST(MeasuredEnvironment, AnOverflowingDifferenceIsDroppedNotTheState) {
  EnvironmentState a = sphere_at(0.1), b = sphere_at(0.1 + 1e-9);
  a.ddparams[3] = -1e300;
  b.ddparams[3] = 1e300;  // (b - a) / 1e-9 is not finite; each state is
  MeasuredEnvironment e;
  ASSERT_TRUE(e.set_state(a));
  ASSERT_TRUE(e.set_state(b));
  double r, rate, r2, rate2;
  forecast(e, 0.1 + 2e-9, &r, &rate);
  second_order(b, 0.1 + 2e-9, &r2, &rate2);
  EXPECT_TRUE(std::isfinite(r) && std::isfinite(rate));
  EXPECT_NEAR(r, r2, 1e-12);
}

TEST(MeasuredEnvironment, AFrozenConstraintStandsStill) {
  MeasuredEnvironment e;
  ASSERT_TRUE(e.set_state(sphere_at(0.200)));
  ASSERT_TRUE(e.set_state(sphere_at(0.201)));
  double r_at, rate_at;
  forecast(e, 0.205, &r_at, &rate_at);
  e.freeze(0.205);
  for (double t : {0.205, 0.3, 1.0}) {
    double r, rate;
    forecast(e, t, &r, &rate);
    EXPECT_NEAR(r, r_at, 1e-15);
    EXPECT_EQ(rate, 0.0);
  }
}
