// The DVF law (eqs. 19-23) against the equations written out with their own oracles (the
// adjoint by conjugation, the log by Eigen's matrix logarithm), and the controller's promises:
// a command always finite and within its limits with the screw axis kept, a bumpless change of
// gains, and the defined safe behaviour for each bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "dvf_rt/control/controller.hpp"

using namespace dvf_rt;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::mt19937_64& rng() {
  static std::mt19937_64 g(12217);
  return g;
}

Vec6 random6(double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec6 x;
  for (int i = 0; i < 6; ++i) x(i) = u(rng());
  return x;
}

SE3 random_pose() {
  Vec6 X = random6(0.05);
  X.head<3>() = random6(1.5).head<3>();
  return se3_exp(X);
}

// Ad_g column by column from its definition, (Ad_g V)^ = g V^ g^-1 (eq. 4).
Mat6 adjoint_by_conjugation(const SE3& g) {
  Mat6 A;
  for (int j = 0; j < 6; ++j) {
    const Vec6 e = Vec6::Unit(j);
    A.col(j) = vee(Mat4(g.matrix() * hat(e) * g.inverse().matrix()));
  }
  return A;
}

ScrewSet two_screws() {
  ScrewSet s;
  s.push((Vec6() << 0, 0, 1, 0.01, 0, 0).finished(), 1.0);  // roll about z
  s.push((Vec6() << 0, 0, 0, 1, 0, 0).finished(), 2.0);     // slide along x
  return s;
}

ControllerConfig no_limits() {
  ControllerConfig c;
  c.k_p = 5.0;
  c.k_r = 2.0;
  c.v_max = c.w_max = c.a_max = c.alpha_max = 0.0;
  return c;
}
}  // namespace

TEST(DvfLaw, EveryTermIsTheEquationWrittenOut) {
  ControllerConfig c = no_limits();
  c.c_r = 0.3;
  c.c_p = 0.7;
  const ScrewSet screws = two_screws();
  Mat6 C_s = Mat6::Zero();  // eq. 16
  for (int i = 0; i < screws.size; ++i)
    C_s += screws.c(i) * screws.screw(i) * screws.screw(i).transpose();
  for (int trial = 0; trial < 50; ++trial) {
    const SE3 g = random_pose(), g_d = random_pose();
    const Vec6 V_d = random6(0.2), F_b = random6(1.0);
    ControlTerms out;
    dvf_law(c, g, g_d, V_d, screws, F_b, out);

    const Mat6 Ad_ginv = adjoint_by_conjugation(g.inverse());
    const Vec6 C_b_F_b = Ad_ginv * C_s * Ad_ginv.transpose() * F_b;  // eq. 18 corrected
    Vec6 K_c_diag;
    K_c_diag << c.c_r, c.c_r, c.c_r, c.c_p, c.c_p, c.c_p;
    EXPECT_LT((out.V_adm - K_c_diag.asDiagonal() * C_b_F_b).norm(), 1e-12);  // eq. 19

    const Vec6 log_e = vee(Mat4((g_d.inverse() * g).matrix().log()));  // eq. 20
    EXPECT_LT((out.log_e - log_e).norm(), 1e-11);
    Vec6 K_p_diag;
    K_p_diag << c.k_r, c.k_r, c.k_r, 1.0, 1.0, 1.0;
    EXPECT_LT((out.V_fb + c.k_p * K_p_diag.asDiagonal() * log_e).norm(), 1e-10);  // eq. 23
    EXPECT_LT((out.V_ff - Ad_ginv * V_d).norm(), 1e-13);                          // eq. 23
    EXPECT_NEAR(out.e_p, (g.p - g_d.p).norm(), 1e-15);                            // eq. 30
    EXPECT_NEAR(out.e_r, log_e.head<3>().norm(), 1e-11);
  }
  c.feedforward = FeedForward::kNone;
  ControlTerms out;
  dvf_law(c, random_pose(), random_pose(), random6(0.2), two_screws(), random6(1.0), out);
  EXPECT_EQ(out.V_ff, Vec6::Zero());
}

TEST(DvfLaw, TheThreeFeedbackLawsOfTable2) {
  const double k_p = 4.0, k_r = 0.5, k_w = k_p * k_r, k_v = k_p;
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 g = random_pose(), g_d = random_pose();
    const Vec3 psi = so3_log(g_d.R.transpose() * g.R);
    Vec6 separate, geodesic;
    separate << -k_w * psi, -k_v * (g.p - g_d.p);
    geodesic << -k_w * psi, -k_v * g.R.transpose() * (g.p - g_d.p);
    EXPECT_LT((feedback_twist(FeedbackLaw::kSeparate, k_p, k_r, g, g_d) - separate).norm(), 1e-12);
    EXPECT_LT((feedback_twist(FeedbackLaw::kDoubleGeodesic, k_p, k_r, g, g_d) - geodesic).norm(),
              1e-12);
  }
  EXPECT_THROW(feedback_twist(FeedbackLaw::kLogarithmic, 0.0, 1.0, SE3(), SE3()),
               std::invalid_argument);
}

TEST(Controller, TheCommandStaysWithinEveryLimitAndKeepsItsScrewAxis) {
  ControllerConfig c;  // the safe default limits
  c.k_p = 20.0;
  const double dt = 0.005;
  Controller controller(c, dt);
  ControllerOutput out;
  Vec6 previous = Vec6::Zero();
  for (int k = 0; k < 400; ++k) {
    const SE3 g = random_pose(), g_d = random_pose();  // far apart: the limits bind
    const Vec6 F_b = random6(50.0);
    controller.update(g, g_d, random6(1.0), two_screws(), F_b, dt, out);
    ASSERT_TRUE(within_limits(c, out.V_cmd, previous, dt)) << "cycle " << k;
    ASSERT_TRUE(out.status & (kSpeedLimited | kAccelLimited)) << "cycle " << k;
    previous = out.V_cmd;
  }
  // From rest the whole twist is scaled down: the command is parallel to the law's output.
  Controller fresh(c, dt);
  const SE3 g = random_pose(), g_d = random_pose();
  fresh.update(g, g_d, Vec6::Zero(), two_screws(), Vec6::Zero(), dt, out);
  const Vec6 law = out.terms.V_adm + out.terms.V_fb + out.terms.V_ff;
  const double scale = out.V_cmd.dot(law) / law.squaredNorm();
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(scale, 1.0);
  EXPECT_LT((out.V_cmd - scale * law).norm(), 1e-12 * law.norm());
}

TEST(Controller, AChangeOfGainsIsBlendedWithoutAJumpAndThenIsTheNewLaw) {
  ControllerConfig c = no_limits();
  c.blend_time = 0.05;
  const double dt = 0.001;
  Controller controller(c, dt);
  const SE3 g = random_pose(), g_d = random_pose();
  ControllerOutput out;
  controller.update(g, g_d, Vec6::Zero(), ScrewSet(), Vec6::Zero(), dt, out);
  const Vec6 before = out.V_cmd;
  ControllerConfig harder = c;
  harder.k_p = 3.0 * c.k_p;
  ASSERT_TRUE(controller.configure(harder));
  controller.update(g, g_d, Vec6::Zero(), ScrewSet(), Vec6::Zero(), dt, out);
  const Vec6 target = out.terms.V_fb;  // the new law's command for the same poses
  // no jump: the first command after the change is the last one, the next has moved dt /
  // blend_time of the way to the new law's
  EXPECT_TRUE(out.status & kBlending);
  EXPECT_LT((out.V_cmd - before).norm(), 1e-12 * before.norm());
  controller.update(g, g_d, Vec6::Zero(), ScrewSet(), Vec6::Zero(), dt, out);
  EXPECT_LT((out.V_cmd - (before + (target - before) * (dt / c.blend_time))).norm(),
            1e-9 * target.norm());
  for (int k = 0; k < 60; ++k) {
    controller.update(g, g_d, Vec6::Zero(), ScrewSet(), Vec6::Zero(), dt, out);
  }
  EXPECT_FALSE(out.status & kBlending);
  EXPECT_LT((out.V_cmd - target).norm(), 1e-12 * target.norm());
  ControllerConfig bad = c;
  bad.k_p = 2.5 / dt;  // k_p T >= 2: the discrete loop diverges
  EXPECT_FALSE(controller.configure(bad));
  EXPECT_EQ(controller.config().k_p, harder.k_p);
  EXPECT_NE(config_problem(bad, dt), nullptr);
}

TEST(Controller, EachBadInputHasItsSafeBehaviour) {
  ControllerConfig c;
  const double dt = 0.005;
  Controller controller(c, dt);
  const SE3 g = random_pose(), g_d = random_pose();
  ControllerOutput out;
  controller.update(g, g_d, Vec6::Zero(), two_screws(), random6(1.0), dt, out);

  // a non-finite wrench counts as none
  Vec6 F_bad = random6(1.0);
  F_bad(4) = kNaN;
  controller.update(g, g_d, Vec6::Zero(), two_screws(), F_bad, dt, out);
  EXPECT_TRUE(out.status & kBadWrench);
  EXPECT_TRUE(out.V_cmd.allFinite());
  EXPECT_EQ(out.terms.V_adm, Vec6::Zero());

  // a bad time step repeats the last command
  const Vec6 held = out.V_cmd;
  controller.update(g, g_d, Vec6::Zero(), two_screws(), Vec6::Zero(), kNaN, out);
  EXPECT_TRUE(out.status & kBadTiming);
  EXPECT_EQ(out.V_cmd, held);
  controller.update(g, g_d, Vec6::Zero(), two_screws(), Vec6::Zero(), -dt, out);
  EXPECT_TRUE(out.status & kBadTiming);

  // a non-finite reference gives the stop ramp, every term zeroed
  SE3 nan_ref = g_d;
  nan_ref.p.x() = kNaN;
  Vec6 previous = controller.last_command();
  controller.update(g, nan_ref, Vec6::Zero(), two_screws(), Vec6::Zero(), dt, out);
  EXPECT_TRUE(out.status & kUnsafeCommand);
  EXPECT_TRUE(out.V_cmd.allFinite());
  EXPECT_TRUE(within_limits(c, out.V_cmd, previous, dt));
  EXPECT_EQ(out.terms.V_fb, Vec6::Zero());

  // HOLD ramps to rest within the acceleration limits and stays there
  for (int k = 0; k < 200; ++k) {
    previous = controller.last_command();
    controller.stop(dt, out);
    ASSERT_TRUE(out.status & kHold);
    ASSERT_TRUE(within_limits(c, out.V_cmd, previous, dt));
    ASSERT_LE(out.V_cmd.norm(), previous.norm());
  }
  EXPECT_EQ(out.V_cmd, Vec6::Zero());
}
