// The workspace box (arm/workspace.hpp): its scale against a braking plan integrated in small
// steps and searched by bisection (not the closed-form root), its hard cases, and the cycle
// with an arm stopping the tool before a face it is driven toward, scaled and never bent.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "dvf_rt/arm/workspace.hpp"
#include "dvf_rt/cycle/rt_cycle.hpp"
#include "panda.hpp"

using namespace dvf_rt;
using dvf_test::panda;
using dvf_test::ready;

namespace {

constexpr double kDt = 0.001;

WorkspaceBox box_about(const Vec3& centre, const Vec3& half) {
  WorkspaceBox b;
  b.lower = centre - half;
  b.upper = centre + half;
  return b;
}

// Whether the plan keeps the origin inside the box shrunk by the margin: one tick at s, then
// the scale falling linearly to 0 at the rate that slows the origin by the deceleration,
// integrated in 20 000 steps.
bool plan_stays_inside(const WorkspaceBox& b, const Vec3& p, const Vec3& pd, double s) {
  const auto inside = [&](const Vec3& x) {
    return (x.array() <= (b.upper.array() - b.margin) + 1e-15).all() &&
           (x.array() >= (b.lower.array() + b.margin) - 1e-15).all();
  };
  Vec3 x = p + s * kDt * pd;
  if (!inside(x)) return false;
  const double t_stop = s * pd.norm() / b.deceleration;
  constexpr int kSteps = 20000;
  const double h = t_stop / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const double s_mid = s * (1.0 - (i + 0.5) / kSteps);
    x += h * s_mid * pd;
  }
  return inside(x);
}

// The largest s in [0, 1] whose plan stays inside, by bisection.
double largest_by_bisection(const WorkspaceBox& b, const Vec3& p, const Vec3& pd) {
  if (plan_stays_inside(b, p, pd, 1.0)) return 1.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (plan_stays_inside(b, p, pd, mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

TEST(WorkspaceScale, IsTheLargestScaleWhoseBrakingPlanStaysInsideTheShrunkBox) {
  // Seeded: origins up to 3 mm from a face of a 20 mm box, speeds up to 0.2 m/s in any
  // direction (head-on and grazing), decelerations 0.5 to 10 m/s^2, margins 0 to 1 mm.
  std::mt19937 rng(26);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), frac(0.0, 1.0);
  int limited = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    WorkspaceBox b = box_about(Vec3::Zero(), Vec3::Constant(0.01));
    b.margin = 1e-3 * frac(rng);
    b.deceleration = 0.5 + 9.5 * frac(rng);
    const Vec3 p = Vec3(unit(rng), unit(rng), unit(rng)).cwiseProduct(Vec3::Constant(0.0089)) +
                   Vec3(0.0, 0.0, 0.003 * frac(rng));
    if (!(p.array().abs() < 0.01 - b.margin).all()) continue;
    const Vec3 pd = 0.2 * frac(rng) * Vec3(unit(rng), unit(rng), unit(rng)).normalized();
    const double s = workspace_scale(b, p, pd, kDt);
    const double oracle = largest_by_bisection(b, p, pd);
    ASSERT_NEAR(s, oracle, 1e-6 + 1e-4 * oracle) << "trial " << trial;
    ASSERT_TRUE(plan_stays_inside(b, p, pd, s)) << "trial " << trial;
    limited += s < 1.0;
  }
  EXPECT_GT(limited, 100);  // the bound was met, not only cases far from every face
}

TEST(WorkspaceScale, HardCases) {
  const WorkspaceBox b = box_about(Vec3::Zero(), Vec3::Constant(0.01));  // margin 0.5 mm
  const Vec3 at_rest = Vec3::Zero(), up(0.0, 0.0, 0.1);
  EXPECT_EQ(workspace_scale(WorkspaceBox{}, Vec3(5.0, 5.0, 5.0), up, kDt), 1.0);  // unbounded
  EXPECT_EQ(workspace_scale(b, Vec3(0.0, 0.0, 0.0095), at_rest, kDt), 1.0);       // no translation
  // Within the margin or past the face: nothing toward it, anything away from it.
  EXPECT_EQ(workspace_scale(b, Vec3(0.0, 0.0, 0.0096), up, kDt), 0.0);
  EXPECT_EQ(workspace_scale(b, Vec3(0.0, 0.0, 0.02), up, kDt), 0.0);
  EXPECT_EQ(workspace_scale(b, Vec3(0.0, 0.0, 0.02), -up, kDt), 1.0);
  // Along a face, nothing approaches it.
  EXPECT_EQ(workspace_scale(b, Vec3(0.0, 0.0, 0.0099), Vec3(0.1, 0.0, 0.0), kDt), 1.0);
  // A non-finite origin moves nowhere.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(workspace_scale(b, Vec3(nan, 0.0, 0.0), Vec3(0.1, 0.0, 0.0), kDt), 0.0);
  // One axis bounded only.
  WorkspaceBox slab;
  slab.lower.z() = -0.01;
  slab.upper.z() = 0.01;
  EXPECT_TRUE(slab.bounded());
  EXPECT_FALSE(WorkspaceBox{}.bounded());
  EXPECT_EQ(workspace_scale(slab, Vec3(100.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0), kDt), 1.0);
  EXPECT_LT(workspace_scale(slab, Vec3(100.0, 0.0, 0.009), Vec3(1.0, 0.0, 0.1), kDt), 1.0);
}

TEST(WorkspaceBox, RefusesABoxThatIsNotOne) {
  const auto refused = [](const WorkspaceBox& b) {
    try {
      check_workspace_box(b, "CycleConfig.workspace");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find("CycleConfig.workspace.") == 0;
    }
    return false;
  };
  EXPECT_FALSE(refused(WorkspaceBox{}));
  WorkspaceBox b = box_about(Vec3::Zero(), Vec3::Constant(0.01));
  EXPECT_FALSE(refused(b));
  b.margin = 0.01;  // nothing left inside
  EXPECT_TRUE(refused(b));
  b = box_about(Vec3::Zero(), Vec3::Constant(0.01));
  b.deceleration = 0.0;
  EXPECT_TRUE(refused(b));
  b = box_about(Vec3::Zero(), Vec3::Constant(0.01));
  b.upper.y() = std::numeric_limits<double>::infinity();  // half an axis
  EXPECT_TRUE(refused(b));
  b = box_about(Vec3::Zero(), Vec3::Constant(0.01));
  b.margin = -1e-3;
  EXPECT_TRUE(refused(b));
  // and a cycle without an arm has no use for one
  FixedSource source(SE3{});
  CycleConfig config;
  config.workspace = box_about(Vec3::Zero(), Vec3::Constant(0.01));
  EXPECT_THROW(RtCycle(source, config, SE3{}), std::invalid_argument);
}

TEST(RtCycleWithArm, AReferenceBeyondAFaceStopsTheToolBeforeItScaledAlongItsScrewNeverBent) {
  // The Panda at its ready pose, a perfect servo; the reference 3 mm below the tool and
  // 0.02 rad turned, a slab's floor 1.5 mm below it (margin 0.5 mm; x and y unbounded: a box
  // bounded on one axis only is still a box). The tool comes down to
  // the floor less the margin and stays, never under it; while it is scaled, the joints' twist
  // is the law's times the reported scale (never bent), flagged WORKSPACE; within the joints'
  // limits. Without the box the same run goes through the floor (the control).
  const ArmModel arm = panda();
  DeviceDataPtr data = make_device_data(arm.chain());
  const SE3 X_WT0 = arm_tool_pose(arm, *data, ready());
  SE3 X_WD = X_WT0;
  X_WD.p.z() -= 0.003;
  X_WD.R = X_WT0.R * so3_exp(Vec3(0.02, 0.0, 0.0));
  FixedSource source(X_WD);
  CycleConfig config;
  config.control_rate = 1000.0;
  const double floor = X_WT0.p.z() - 0.0015;
  config.workspace.lower.z() = floor;
  config.workspace.upper.z() = X_WT0.p.z() + 0.05;
  CycleConfig unbounded = config;
  unbounded.workspace = WorkspaceBox{};
  for (const bool bounded : {true, false}) {
    RtCycle cycle(source, bounded ? config : unbounded, arm, ready());
    VecX q = ready();
    Mat6X J(6, 7);
    double lowest = X_WT0.p.z();
    int scaled = 0;
    for (int k = 0; k < 3000; ++k) {
      CycleInput in;
      in.q_arm = q.data();
      const CycleOutput& out = cycle.update(in);
      ASSERT_EQ(out.status & kTwistBent, 0u) << k;
      ASSERT_TRUE(out.qd_arm.allFinite()) << k;
      const Vec6 law = out.step.law.V_cmd;  // released at once: no transport delay
      EXPECT_LT((out.V_cmd_T - out.arm_scale * law).norm(), 1e-9 * (1.0 + law.norm())) << k;
      if (out.status & kWorkspace) {
        ++scaled;
        EXPECT_LT(out.arm_scale, 1.0) << k;
      }
      for (int i = 0; i < 7; ++i) ASSERT_LE(std::abs(out.qd_arm(i)), arm.limits().velocity(i));
      q += out.qd_arm * config.joints.dt;
      lowest = std::min(lowest, arm_tool_pose(arm, *data, q).p.z());
    }
    const double end = arm_tool_jacobian(arm, *data, q, &J).p.z();
    if (bounded) {
      EXPECT_GT(scaled, 100);
      EXPECT_GE(lowest, floor + config.workspace.margin - 1e-9) << lowest - floor;
      EXPECT_LT(end - (floor + config.workspace.margin), 1e-4);  // it got there, not short
    } else {
      EXPECT_EQ(scaled, 0);
      EXPECT_LT(lowest, floor - 1e-3);  // the control: without the box it goes through
    }
  }
}
