// The arm (arm/arm_model.hpp) and the twist-to-joints solve (arm/twist_to_joints.hpp) on the
// shipped Panda: the tool's body Jacobian against finite differences of its forward
// kinematics; the solve's promise (the twist's direction kept, J qd = s V, every joint within
// this tick's bounds) over seeded random poses and twists; the four joint limits kept over a
// lockstep run; a joint driven into its limit stopping short of it; a lost direction; and
// the defined behaviour of a non-finite state.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "dvf_rt/arm/arm_model.hpp"
#include "dvf_rt/arm/twist_to_joints.hpp"
#include "panda.hpp"

using namespace dvf_rt;
using dvf_test::ready;

namespace {
constexpr double kDt = 0.001;  // [s]

ArmModel panda() {
  SE3 X_ET;
  X_ET.p = Vec3(0.0, 0.0, 0.05);  // an instrument 5 cm past the TCP
  return dvf_test::panda(X_ET);
}

VecX random_pose(const ArmModel& arm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.15, 0.85);  // inside each range
  VecX q(arm.dof());
  for (int i = 0; i < q.size(); ++i) {
    q[i] = arm.limits().lower[i] + u(rng) * (arm.limits().upper[i] - arm.limits().lower[i]);
  }
  return q;
}

Vec6 random_twist(std::mt19937_64& rng, double size) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec6 V;
  for (int i = 0; i < 6; ++i) V[i] = n(rng);
  return size * V / V.norm();
}

}  // namespace

TEST(ArmModel, BodyJacobianIsTheToolPosesDerivative) {
  const ArmModel arm = panda();
  DeviceDataPtr data = make_device_data(arm.chain());
  std::mt19937_64 rng(7);
  Mat6X J(6, 7);
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = random_pose(arm, rng);
    const SE3 X_WT = arm_tool_jacobian(arm, *data, q, &J);
    const SE3 again = arm_tool_pose(arm, *data, q);
    EXPECT_LT((X_WT.matrix() - again.matrix()).norm(), 1e-15);
    const double h = 1e-6;
    for (int j = 0; j < 7; ++j) {
      VecX up = q, down = q;
      up[j] += h;
      down[j] -= h;
      // V^b = log(X_WT^-1 X_WT(q + h e_j)) / h, central
      const Vec6 fd = (se3_log(X_WT.inverse() * arm_tool_pose(arm, *data, up)) -
                       se3_log(X_WT.inverse() * arm_tool_pose(arm, *data, down))) /
                      (2.0 * h);
      EXPECT_LT((fd - J.col(j)).norm(), 1e-8) << "joint " << j << " trial " << trial;
    }
  }
}

TEST(ArmModel, RefusesMissingLimits) {
  DeviceModel chain =
      DeviceModel::from_urdf_file(DVF_TEST_PANDA_URDF, "panda_link0", "panda_hand_tcp");
  EXPECT_THROW(ArmModel(chain, SE3{}, VecX::Constant(7, 1.0), VecX::Constant(6, 1.0)),
               std::invalid_argument);
  EXPECT_THROW(ArmModel(chain, SE3{}, VecX::Constant(7, -1.0), VecX::Constant(7, 1.0)),
               std::invalid_argument);
}

TEST(TwistToJoints, KeepsTheTwistsDirectionAndTheBounds) {
  // From rest (the bounds about zero: some multiple of every twist fits), with 10 ms ticks so
  // that the bounds are wide enough for the scale to vary.
  const ArmModel arm = panda();
  DeviceDataPtr data = make_device_data(arm.chain());
  TwistToJointsConfig config;
  config.dt = 0.01;
  TwistToJoints solver(arm, config);
  std::mt19937_64 rng(11);
  Mat6X J(6, 7);
  int full = 0, scaled = 0;
  const VecX zero = VecX::Zero(7);
  for (int trial = 0; trial < 400; ++trial) {
    const VecX q = random_pose(arm, rng);
    arm_tool_jacobian(arm, *data, q, &J);
    // 1 mm/s to 2 m/s (and rad/s): from well inside what the joints can do to far past it
    const Vec6 V = random_twist(rng, std::pow(10.0, -3.0 + 3.3 * (trial % 10) / 9.0));
    const JointCommand& out = solver.solve(J, q, zero, zero, V);
    ASSERT_EQ(out.status & (kBadInput | kArmSingular | kTwistBent | kLimitsInfeasible), 0u);
    EXPECT_GE(out.scale, 0.0);
    EXPECT_LE(out.scale, 1.0);
    EXPECT_LT((J * out.qd - out.scale * V).norm(), 1e-9 * (1.0 + V.norm())) << trial;
    EXPECT_LT(out.bend, 1e-9);
    for (int i = 0; i < 7; ++i) {
      EXPECT_GE(out.qd[i], solver.lower_bound()[i] - 1e-12);
      EXPECT_LE(out.qd[i], solver.upper_bound()[i] + 1e-12);
    }
    EXPECT_EQ(out.scale < 1.0, (out.status & kJointLimited) != 0);
    (out.scale == 1.0 ? full : scaled)++;
  }
  EXPECT_GT(full, 100);    // small twists are met in full,
  EXPECT_GT(scaled, 100);  // large ones scaled
}

namespace {

// A lockstep run from (q, qd): each tick's command integrated exactly (a perfect servo), every
// limit checked on every joint at every tick. Counts the ticks that bent and that were
// scaled, and the largest twist error after `settle` ticks.
struct Lockstep {
  int bent = 0, limited = 0;
  double bend = 0.0;         // the largest, relative to |V|
  double error_after = 0.0;  // [m/s, rad/s] |J qd - V| after settling
};
template <typename Twist>
Lockstep lockstep(const ArmModel& arm, VecX q, VecX qd, int ticks, int settle, const Twist& twist) {
  const ArmLimits& L = arm.limits();
  DeviceDataPtr data = make_device_data(arm.chain());
  TwistToJoints solver(arm, TwistToJointsConfig{});
  VecX qdd = VecX::Zero(arm.dof());
  Mat6X J(6, arm.dof());
  Lockstep run;
  for (int k = 0; k < ticks; ++k) {
    const Vec6 V = twist(k * kDt);
    arm_tool_jacobian(arm, *data, q, &J);
    const JointCommand& out = solver.solve(J, q, qd, qdd, V);
    EXPECT_EQ(out.status & (kLimitsInfeasible | kArmSingular | kBadInput), 0u) << k;
    run.bent += (out.status & kTwistBent) != 0;
    run.bend = std::max(run.bend, out.bend);
    run.limited += (out.status & kJointLimited) != 0;
    if (!(out.status & kTwistBent)) {
      EXPECT_LT((J * out.qd - out.scale * V).norm(), 1e-9) << k;
    }
    if (k >= settle) run.error_after = std::max(run.error_after, (J * out.qd - V).norm());
    const VecX qdd_next = (out.qd - qd) / kDt;
    for (int i = 0; i < arm.dof(); ++i) {
      EXPECT_LE(std::abs(out.qd[i]), L.velocity[i] + 1e-12) << k;
      EXPECT_LE(std::abs(qdd_next[i]), L.acceleration[i] * (1 + 1e-9)) << k;
      EXPECT_LE(std::abs(qdd_next[i] - qdd[i]) / kDt, L.jerk[i] * (1 + 1e-6)) << k;
    }
    qdd = qdd_next;
    qd = out.qd;
    q += qd * kDt;
    for (int i = 0; i < arm.dof(); ++i) EXPECT_TRUE(q[i] >= L.lower[i] && q[i] <= L.upper[i]);
  }
  return run;
}

// The beating surface moving `amplitude` at w along the tool's axis while the surgeon drags
// the tool sideways at 10 mm/s and turns it at 0.05 rad/s.
auto heart(double amplitude, double w) {
  return [=](double t) {
    Vec6 V;
    V << 0.0, 0.0, 0.05, 0.01, 0.0, amplitude * w * std::cos(w * t);
    return V;
  };
}

}  // namespace

TEST(TwistToJoints, LockstepRunMeetsAFeasibleHeartInFullWithinTheFourLimits) {
  // 2 mm at 40 rad/s (80 mm/s, 3.2 m/s^2 along the tool's axis) from rest, 3 s
  const Lockstep run = lockstep(panda(), ready(), VecX::Zero(7), 3000, 100, heart(0.002, 40.0));
  EXPECT_GT(run.limited, 0);          // the ramp from rest holds the twist back (the jerk limit)
  EXPECT_LT(run.limited, 50);         // for tens of milliseconds,
  EXPECT_LE(run.bent, 2);             // its end bent by a tick or two (the twist turns meanwhile),
  EXPECT_LT(run.bend, 0.02);          // by under 2 %,
  EXPECT_LT(run.error_after, 1e-12);  // then it is met in full
}

TEST(TwistToJoints, ADemandPastTheArmKeepsTheLimitsAndSaysSo) {
  // 5 mm at 40 rad/s (8 m/s^2): more than the arm's joints give at this pose
  const Lockstep run = lockstep(panda(), ready(), VecX::Zero(7), 1000, 100, heart(0.005, 40.0));
  EXPECT_GT(run.limited, 800);  // every limit kept (lockstep's checks), the shortfall flagged
  EXPECT_GT(run.error_after, 1e-3);
}

TEST(TwistToJoints, JointsKickedOffTheTwistComeBackToIt) {
  // joints moving as no multiple of the twist would have them: bent (and said) until they
  // are back on its line, then met in full
  std::mt19937_64 rng(13);
  std::normal_distribution<double> n(0.0, 0.2);
  int bent_runs = 0;
  for (int trial = 0; trial < 10; ++trial) {
    VecX qd(7);
    for (int i = 0; i < 7; ++i) qd[i] = n(rng);
    const Lockstep run = lockstep(panda(), ready(), qd, 400, 300, heart(0.001, 20.0));
    bent_runs += run.bent > 0;
    EXPECT_LT(run.bent, 300) << trial;
    EXPECT_LT(run.error_after, 1e-12) << trial;
  }
  EXPECT_GT(bent_runs, 5);
}

TEST(TwistToJoints, AJointDrivenIntoItsLimitStopsShortOfIt) {
  const ArmModel arm = panda();
  const ArmLimits& L = arm.limits();
  VecX q = ready(), qd = VecX::Zero(7), qdd = VecX::Zero(7), lo(7), hi(7);
  q[3] = L.upper[3] - 0.3;  // joint 4, 0.3 rad from its upper limit, driven at its top speed
  double reached = -1e9;
  for (int k = 0; k < 2000; ++k) {
    const uint32_t status = joint_velocity_bounds(L, kDt, q, qd, qdd, &lo, &hi);
    ASSERT_EQ(status, 0u) << k;
    const VecX next = hi;  // the most the bounds allow, every joint
    const VecX qdd_next = (next - qd) / kDt;
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(next[i]), L.velocity[i] + 1e-12);
      ASSERT_LE(std::abs(qdd_next[i]), L.acceleration[i] * (1 + 1e-9)) << k << " " << i;
      ASSERT_LE(std::abs(qdd_next[i] - qdd[i]) / kDt, L.jerk[i] * (1 + 1e-6)) << k << " " << i;
    }
    qdd = qdd_next;
    qd = next;
    q += qd * kDt;
    reached = std::max(reached, q[3]);
    for (int i = 0; i < 7; ++i) ASSERT_LE(q[i], L.upper[i]) << k << " " << i;
  }
  EXPECT_GT(reached, L.upper[3] - 0.01);  // it gets close,
  EXPECT_LT(std::abs(qd[3]), 1e-3);       // and comes to rest there
}

TEST(TwistToJoints, WithAMarginTheJointStopsThatFarShortAndOneWithinItGoesNoNearer) {
  const ArmModel arm = panda();
  const ArmLimits& L = arm.limits();
  constexpr double kMargin = 0.01;  // [rad]
  VecX q = ready(), qd = VecX::Zero(7), qdd = VecX::Zero(7), lo(7), hi(7);
  q[3] = L.upper[3] - 0.3;  // joint 4 driven at the most the bounds allow, as above
  double reached = -1e9;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(joint_velocity_bounds(L, kDt, q, qd, qdd, &lo, &hi, kMargin), 0u) << k;
    qdd = (hi - qd) / kDt;
    qd = hi;
    q += qd * kDt;
    reached = std::max(reached, q[3]);
  }
  EXPECT_LE(reached, L.upper[3] - kMargin);
  EXPECT_GT(reached, L.upper[3] - kMargin - 0.01);
  EXPECT_LT(std::abs(qd[3]), 1e-3);
  // at rest within the margin (as a start again from the measured joints can leave it): it
  // may leave, it goes no nearer, and it is not braked
  q = ready();
  q[3] = L.upper[3] - kMargin / 2;
  qd.setZero();
  qdd.setZero();
  EXPECT_EQ(joint_velocity_bounds(L, kDt, q, qd, qdd, &lo, &hi, kMargin), 0u);
  EXPECT_EQ(hi[3], 0.0);
  EXPECT_LT(lo[3], 0.0);
}

TEST(TwistToJoints, HeldOffTheCentringStopsAndTheJointsComeToRestWithinTheirLimits) {
  // At the ready pose (joints 4 and 6 off mid-range) with no twist asked, the centering builds
  // a motion in the null space. Held off (a cycle holding), it stops: the joints at rest within
  // 20 ms, every limit kept (a ramp down at centering_accel kept them moving for a second).
  const ArmModel arm = panda();
  const ArmLimits& L = arm.limits();
  DeviceDataPtr data = make_device_data(arm.chain());
  const VecX q = ready();
  Mat6X J(6, 7);
  arm_tool_jacobian(arm, *data, q, &J);
  TwistToJoints solver(arm, TwistToJointsConfig{});
  VecX qd = VecX::Zero(7), qdd = VecX::Zero(7);
  const auto step = [&] {
    const VecX next = solver.solve(J, q, qd, qdd, Vec6::Zero()).qd;
    const VecX qdd_next = (next - qd) / kDt;
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(qdd_next[i]), L.acceleration[i] * (1 + 1e-9)) << i;
      ASSERT_LE(std::abs(qdd_next[i] - qdd[i]) / kDt, L.jerk[i] * (1 + 1e-9)) << i;
    }
    qdd = qdd_next;
    qd = next;
  };
  for (int k = 0; k < 1000; ++k) step();
  EXPECT_GT(qd.cwiseAbs().maxCoeff(), 1e-3);  // the centering's motion,
  EXPECT_LT((J * qd).norm(), 1e-12);          // in the null space
  solver.set_centering(false);
  for (int k = 0; k < 20; ++k) step();
  EXPECT_EQ(qd, VecX::Zero(7));
  EXPECT_EQ(qdd, VecX::Zero(7));
}

TEST(TwistToJoints, ALostDirectionScalesTheTwistToZeroAndNeverBendsIt) {
  const ArmModel arm = panda();
  DeviceDataPtr data = make_device_data(arm.chain());
  TwistToJointsConfig config;
  config.centering_gain = 0.0;
  TwistToJoints solver(arm, config);
  Mat6X J(6, 7);
  arm_tool_jacobian(arm, *data, ready(), &J);
  // the same arm with one task direction u lost (J's rows projected off u)
  Vec6 u;
  u << 0.0, 0.0, 0.0, 0.6, 0.0, 0.8;
  const Mat6X J_lost = (Mat6::Identity() - u * u.transpose()) * J;
  const VecX zero = VecX::Zero(7);
  Vec6 inside;
  inside << 0.1, 0.0, 0.0, 0.0, 0.01, 0.0;  // orthogonal to u
  const JointCommand& ok = solver.solve(J_lost, ready(), zero, zero, 0.01 * inside);
  EXPECT_EQ(ok.status & kArmSingular, 0u);
  EXPECT_LT((J_lost * ok.qd - ok.scale * 0.01 * inside).norm(), 1e-10);
  EXPECT_GT(ok.scale, 0.0);
  const Vec6 along = 0.01 * (inside + 0.001 * u);  // a thousandth of it along u
  const JointCommand& lost = solver.solve(J_lost, ready(), zero, zero, along);
  EXPECT_NE(lost.status & kArmSingular, 0u);
  EXPECT_EQ(lost.status & kTwistBent, 0u);
  EXPECT_EQ(lost.scale, 0.0);
  EXPECT_LT((J_lost * lost.qd).norm(), 1e-12);  // at rest it stays at rest: nothing bent
}

TEST(TwistToJoints, ANonFiniteStateBrakesEachJoint) {
  const ArmModel arm = panda();
  TwistToJoints solver(arm, TwistToJointsConfig{});
  Mat6X J = Mat6X::Zero(6, 7);
  VecX q = ready(), qd = VecX::Constant(7, 0.5), qdd = VecX::Zero(7);
  q[2] = std::numeric_limits<double>::quiet_NaN();
  const JointCommand& out = solver.solve(J, q, qd, qdd, Vec6::Ones());
  EXPECT_NE(out.status & kBadInput, 0u);
  EXPECT_TRUE(out.qd.allFinite());
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(out.qd[i], 0.5 - arm.limits().acceleration[i] * kDt, 1e-15);
  }
}
