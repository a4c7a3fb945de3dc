// The wrench estimator (eq. 29), both modes, on the shipped Omni against KDL's own solvers:
// the joint torque of a known motion (sg) or of a known external wrench driving the device
// (observer), mapped through KDL's Jacobian; and the defined behaviour of each bad sample.
#include <gtest/gtest.h>

#include <cmath>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <limits>

#include "dvf_rt/device/estimator.hpp"

using namespace dvf_rt;

namespace {
constexpr double kRate = 1000.0;  // [Hz] joint samples

DeviceModel omni() { return DeviceModel::from_urdf_file(DVF_TEST_URDF, "base", "stylus"); }

VecX start_pose() {
  VecX q(6);
  q << 0.1, 0.6, -0.4, 0.3, -0.5, 0.2;
  return q;
}

// KDL, as the oracle: M, C qd, and the spatial Jacobian (rotation first, about the base
// origin) from KDL's end-point Jacobian (velocity first, at the tip).
struct Kdl {
  const KDL::Chain& chain;
  KDL::ChainDynParam dyn{chain, KDL::Vector(0, 0, 0)};
  KDL::ChainJntToJacSolver jac{chain};
  KDL::ChainFkSolverPos_recursive fk{chain};

  explicit Kdl(const DeviceModel& m) : chain(m.chain()) {}

  static KDL::JntArray joints(const VecX& q) {
    KDL::JntArray a(q.size());
    a.data = q;
    return a;
  }
  Eigen::MatrixXd M(const VecX& q) {
    KDL::JntSpaceInertiaMatrix out(q.size());
    dyn.JntToMass(joints(q), out);
    return out.data;
  }
  VecX Cqd(const VecX& q, const VecX& qd) {
    KDL::JntArray out(q.size());
    dyn.JntToCoriolis(joints(q), joints(qd), out);
    return out.data;
  }
  Eigen::MatrixXd spatial_jacobian(const VecX& q) {
    KDL::Jacobian J(q.size());
    jac.JntToJac(joints(q), J);
    KDL::Frame tip;
    fk.JntToCart(joints(q), tip);
    const Vec3 p(tip.p.x(), tip.p.y(), tip.p.z());
    Eigen::MatrixXd Js(6, q.size());
    for (int j = 0; j < q.size(); ++j) {
      const Vec3 v = J.data.block<3, 1>(0, j), w = J.data.block<3, 1>(3, j);
      Js.col(j) << w, v + p.cross(w);  // the velocity of the point at the base origin
    }
    return Js;
  }
  // The wrench about the base origin, base axes, that J_s^T maps to tau.
  Vec6 wrench(const VecX& q, const VecX& tau) {
    return spatial_jacobian(q).transpose().fullPivLu().solve(tau);
  }
};

EstimatorConfig config(EstimatorMode mode) {
  EstimatorConfig c;
  c.mode = mode;
  c.sample_rate = kRate;
  c.compensate_friction = false;  // the oracle's motion has none
  return c;
}
}  // namespace

TEST(Estimator, SgIsEq29ExactlyForAMotionItsFilterDifferentiatesExactly) {
  // q(t) = q0 + a t + b t^2: the order-4 Savitzky-Golay filter gives qd and qdd exactly, so
  // the estimate at its delay is M qdd + C qd (eq. 29) through J_s^-T.
  const DeviceModel model = omni();
  WrenchEstimator estimator(model, config(EstimatorMode::kSavitzkyGolay));
  Kdl kdl(model);
  VecX a(6), b(6);
  a << 0.3, -0.2, 0.25, 0.5, -0.4, 0.6;
  b << -0.2, 0.15, 0.1, -0.3, 0.25, -0.2;
  const VecX q0 = start_pose();
  auto q_at = [&](double t) -> VecX { return q0 + a * t + b * t * t; };
  double t = 0.0;
  for (int k = 0; k < 600; ++k) {
    t = k / kRate;
    const VecX q = q_at(t);
    ASSERT_EQ(estimator.push(t, q.data()) & kRejectedSample, 0u) << "sample " << k;
  }
  const WrenchEstimate e = estimator.estimate(t);
  EXPECT_EQ(e.status & (kStale | kSingular), 0u);
  // the estimate refers to the newest kept sample (every downsample-th) less the delay
  EXPECT_LE(e.t, t - estimator.delay() + 1e-12);
  EXPECT_GT(e.t, t - estimator.delay() - 5.0 / kRate);
  const VecX q = q_at(e.t), qd = a + 2.0 * b * e.t, qdd = 2.0 * b;
  const VecX tau = kdl.M(q) * qdd + kdl.Cqd(q, qd);
  const Vec6 F_B = kdl.wrench(q, tau);
  EXPECT_GT(F_B.norm(), 1e-3);  // a wrench worth comparing
  EXPECT_LT((e.F_B - F_B).norm(), 1e-7 * F_B.norm());
  // F_S is the same wrench in the stylus frame: its power on the stylus twist is F_B's
  const Vec6 V_s = kdl.spatial_jacobian(q) * qd;
  const Vec6 V_b = adjoint(e.X_BS.inverse()) * V_s;
  EXPECT_NEAR(e.F_S.dot(V_b), e.F_B.dot(V_s), 1e-9 * F_B.norm());
}

TEST(Estimator, TheObserverFindsAConstantExternalWrenchDrivingTheDevice) {
  // The device driven by a constant wrench F_ext at the stylus (gravity compensated, no
  // friction): M qdd + C qd = J_s^T F_ext, integrated by RK4 at 20 kHz with KDL's M and C.
  // Once its filters settle (~2/K + the velocity window) the momentum observer gives F_ext
  // (0.1 % off here: the velocity filter on a motion that accelerates).
  const DeviceModel model = omni();
  WrenchEstimator estimator(model, config(EstimatorMode::kObserver));
  Kdl kdl(model);
  Vec6 F_ext;
  F_ext << 0.0, 0.0, 0.0, 0.002, -0.0015, 0.001;  // [N]: the light gimbal turns, slowly
  auto accel = [&](const VecX& q, const VecX& qd) -> VecX {
    const VecX tau = kdl.spatial_jacobian(q).transpose() * F_ext - kdl.Cqd(q, qd);
    return kdl.M(q).ldlt().solve(tau);
  };
  VecX q = start_pose(), qd = VecX::Zero(6);
  const int sub = 20;
  const double h = 1.0 / (kRate * sub);
  double t = 0.0;
  for (int k = 0; k < 80; ++k) {  // 80 ms
    t = k / kRate;
    ASSERT_EQ(estimator.push(t, q.data()) & kRejectedSample, 0u) << "sample " << k;
    for (int s = 0; s < sub; ++s) {
      const VecX k1v = accel(q, qd), k1q = qd;
      const VecX k2v = accel(q + 0.5 * h * k1q, qd + 0.5 * h * k1v), k2q = qd + 0.5 * h * k1v;
      const VecX k3v = accel(q + 0.5 * h * k2q, qd + 0.5 * h * k2v), k3q = qd + 0.5 * h * k2v;
      const VecX k4v = accel(q + h * k3q, qd + h * k3v), k4q = qd + h * k3v;
      q += h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
  const WrenchEstimate e = estimator.estimate(t);
  EXPECT_EQ(e.status & (kStale | kSingular), 0u);
  EXPECT_LT((e.F_B - F_ext).norm(), 0.005 * F_ext.norm()) << e.F_B.transpose();
}

TEST(Estimator, EachBadSampleIsRejectedCountedAndTheEstimateStaysFinite) {
  const DeviceModel model = omni();
  for (const EstimatorMode mode : {EstimatorMode::kSavitzkyGolay, EstimatorMode::kObserver}) {
    WrenchEstimator estimator(model, config(mode));
    VecX q = start_pose();
    for (int k = 0; k < 300; ++k) estimator.push(k / kRate, q.data());
    const double t = 299 / kRate;
    VecX bad = q;
    bad(2) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(estimator.push(t + 1e-3, bad.data()) & kRejectedSample);
    EXPECT_TRUE(estimator.push(t - 1e-3, q.data()) & kRejectedSample);  // time went back
    bad = q;
    bad(0) = 5.0;  // outside the waist's limits
    EXPECT_TRUE(estimator.push(t + 2e-3, bad.data()) & kRejectedSample);
    bad = q;
    bad(1) += 0.2;  // 0.2 rad in 1 ms: 200 rad/s, past 5x the 10 rad/s limit
    EXPECT_TRUE(estimator.push(t + 3e-3, bad.data()) & kRejectedSample);
    const EstimatorCounters& n = estimator.counters();
    EXPECT_EQ(n.non_finite, 1);
    EXPECT_EQ(n.backwards, 1);
    EXPECT_EQ(n.out_of_limits, 1);
    EXPECT_EQ(n.jumps, 1);
    // at rest the estimate is zero; past max_gap it decays and says it is stale
    EXPECT_LT(estimator.estimate(t).F_B.norm(), 1e-9);
    const WrenchEstimate stale = estimator.estimate(t + 1.0);
    EXPECT_TRUE(stale.status & kStale);
    EXPECT_TRUE(stale.F_B.allFinite());
    const WrenchEstimate nan_time = estimator.estimate(std::nan(""));
    EXPECT_TRUE(nan_time.status & kStale);
    EXPECT_TRUE(nan_time.status & kBadInput);
    EXPECT_EQ(nan_time.F_B, Vec6::Zero());
  }
}
