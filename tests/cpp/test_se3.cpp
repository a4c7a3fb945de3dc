// SE(3) (eqs. 1-11, 25) against oracles that share none of its code: Eigen's matrix exponential
// and logarithm (Pade, unsupported/MatrixFunctions), numerical integrals and derivatives, and
// the group's identities; seeded random cases plus the branches' hard cases (zero, small,
// near and at pi).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "dvf_rt/math/se3.hpp"

using namespace dvf_rt;

namespace {
constexpr double kPi = 3.14159265358979323846;

std::mt19937_64& rng() {
  static std::mt19937_64 g(20261221);
  return g;
}

Vec3 random_unit() {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 u(n(rng()), n(rng()), n(rng()));
  return u.normalized();
}

// A rotation vector of angle in [lo, hi].
Vec3 random_rotation_vector(double lo, double hi) {
  std::uniform_real_distribution<double> a(lo, hi);
  return a(rng()) * random_unit();
}

Vec6 random_twist(double max_angle, double scale = 0.1) {
  Vec6 X;
  std::uniform_real_distribution<double> u(-scale, scale);
  X << random_rotation_vector(0.0, max_angle), u(rng()), u(rng()), u(rng());
  return X;
}

// The angles where the branches of so3_log / the Jacobians switch, and the ends.
std::vector<double> hard_angles() {
  return {0.0, 1e-12, 1e-8, 1e-5, 1e-3, 0.1, 1.0, kPi / 2, kPi - 1e-3, kPi - 1e-6, kPi - 1e-9};
}

// exp of the 4x4 algebra element by Eigen's Pade approximant: the oracle of eqs. 6-8.
Mat4 matrix_exp(const Vec6& X) { return Mat4(hat(X).exp()); }

double max_abs(const Eigen::MatrixXd& M) { return M.cwiseAbs().maxCoeff(); }
}  // namespace

TEST(So3, HatAndVeeAreInverseAndHatIsTheCrossProduct) {
  for (int i = 0; i < 100; ++i) {
    const Vec3 x = random_rotation_vector(0.0, 3.0), y = random_rotation_vector(0.0, 3.0);
    EXPECT_LT((hat(x) * y - x.cross(y)).norm(), 1e-15);
    EXPECT_EQ(vee(hat(x)), x);
    const Vec6 X = random_twist(3.0);
    EXPECT_EQ(vee(hat(X)), X);
  }
}

TEST(So3, ExpIsTheMatrixExponentialAtEveryAngle) {
  for (const double angle : hard_angles()) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 psi = angle * random_unit();
      const Mat3 oracle = Mat3(hat(psi)).exp();
      EXPECT_LT(max_abs(so3_exp(psi) - oracle), 1e-14) << "angle " << angle;
    }
  }
}

TEST(So3, LogInvertsExpUpToPiAndItsAngleIsInZeroPi) {
  for (const double angle : hard_angles()) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 psi = angle * random_unit();
      const Vec3 back = so3_log(so3_exp(psi));
      // Near pi the axis is read from R's symmetric part: the angle error grows as the
      // round-off of R over sin(angle), the axis's stays within it.
      const double tol = angle > kPi - 1e-5 ? 1e-7 : 1e-13;
      EXPECT_LT((back - psi).norm(), tol) << "angle " << angle;
      EXPECT_LE(back.norm(), kPi);
      EXPECT_LT(max_abs(so3_exp(back) - so3_exp(psi)), 1e-14) << "angle " << angle;
    }
  }
}

TEST(So3, LogAtExactlyPiPicksTheAxisWhoseLargestComponentIsPositive) {
  for (int i = 0; i < 50; ++i) {
    const Vec3 axis = random_unit();
    const Mat3 R = 2.0 * axis * axis.transpose() - Mat3::Identity();  // a half turn
    const Vec3 psi = so3_log(R);
    EXPECT_NEAR(psi.norm(), kPi, 1e-12);
    Eigen::Index largest;
    psi.cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(psi(largest), 0.0);
    EXPECT_LT(max_abs(so3_exp(psi) - R), 1e-13);
  }
}

TEST(So3, TheLeftJacobianIsTheIntegralOfExpAndItsInverseInvertsIt) {
  // A(psi) = int_0^1 exp(s psi^) ds (eq. 8), by Simpson's rule on 2000 intervals.
  for (const double angle : hard_angles()) {
    const Vec3 psi = angle * random_unit();
    Mat3 integral = Mat3::Zero();
    const int n = 2000;
    for (int k = 0; k <= n; ++k) {
      const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      integral += w * Mat3(hat(Vec3(psi * (double(k) / n))).exp());
    }
    integral /= 3.0 * n;
    EXPECT_LT(max_abs(so3_left_jacobian(psi) - integral), 1e-12) << "angle " << angle;
    EXPECT_LT(max_abs(so3_left_jacobian(psi) * so3_left_jacobian_inv(psi) - Mat3::Identity()),
              1e-12)
        << "angle " << angle;
  }
}

TEST(So3, ProjectGivesTheNearestRotation) {
  std::normal_distribution<double> noise(0.0, 1e-6);
  for (int i = 0; i < 50; ++i) {
    const Mat3 R = so3_exp(random_rotation_vector(0.0, kPi));
    Mat3 M = R;
    for (int k = 0; k < 9; ++k) M(k / 3, k % 3) += noise(rng());
    const Mat3 P = so3_project(M);
    EXPECT_LT(max_abs(P.transpose() * P - Mat3::Identity()), 1e-14);
    EXPECT_NEAR(P.determinant(), 1.0, 1e-14);
    // The polar factor: the nearest rotation in the Frobenius norm, closer than R itself.
    EXPECT_LE((P - M).norm(), (R - M).norm() + 1e-15);
  }
}

TEST(Se3, ExpIsTheMatrixExponentialAndLogInvertsIt) {
  for (const double angle : hard_angles()) {
    for (int i = 0; i < 20; ++i) {
      Vec6 X = random_twist(0.0);
      X.head<3>() = angle * random_unit();
      const SE3 g = se3_exp(X);
      EXPECT_LT(max_abs(g.matrix() - matrix_exp(X)), 1e-14) << "angle " << angle;
      const double tol = angle > kPi - 1e-5 ? 1e-6 : 1e-13;
      EXPECT_LT((se3_log(g) - X).norm(), tol) << "angle " << angle;
      EXPECT_LT(max_abs(se3_exp(se3_log(g)).matrix() - g.matrix()), 1e-14);
    }
  }
}

TEST(Se3, LogIsTheMatrixLogarithm) {
  for (int i = 0; i < 100; ++i) {
    const SE3 g = se3_exp(random_twist(3.0));
    const Mat4 oracle = Mat4(g.matrix().log());
    EXPECT_LT((se3_log(g) - vee(oracle)).norm(), 1e-12);
  }
}

TEST(Se3, TheAdjointChangesTheFrameOfATwistAndPairsWithTheDualAdjoint) {
  for (int i = 0; i < 100; ++i) {
    const SE3 g = se3_exp(random_twist(kPi));
    const Vec6 V = random_twist(2.0, 1.0), F = random_twist(2.0, 1.0);
    // eq. 4: (Ad_g V)^ = g V^ g^-1
    const Mat4 conj = g.matrix() * hat(V) * g.inverse().matrix();
    EXPECT_LT((adjoint(g) * V - vee(conj)).norm(), 1e-14);
    // eq. 5: a wrench's power on a twist is the same in either frame
    EXPECT_NEAR((dual_adjoint(g) * F).dot(V), F.dot(adjoint(g) * V), 1e-14);
    EXPECT_LT(max_abs(adjoint(g) * adjoint(g.inverse()) - Mat6::Identity()), 1e-14);
    const SE3 h = se3_exp(random_twist(kPi));
    EXPECT_LT(max_abs(adjoint(g * h) - adjoint(g) * adjoint(h)), 1e-14);
  }
}

TEST(Se3, TheSmallAdjointIsTheLieBracket) {
  for (int i = 0; i < 100; ++i) {
    const Vec6 X = random_twist(2.0, 1.0), Y = random_twist(2.0, 1.0);
    const Mat4 bracket = hat(X) * hat(Y) - hat(Y) * hat(X);
    EXPECT_LT((ad(X) * Y - vee(bracket)).norm(), 1e-14);
  }
}

TEST(Se3, DexpInvMapsTheBodyVelocityToTheRateOfTheLog) {
  // eq. 25: for e' = e V, d/dt log(e) = B_X V with X = log(e); the rate by a central
  // difference of log(e exp(h V)) at h = 1e-5 (error ~1e-10).
  const double h = 1e-5;
  for (const double angle : {0.0, 1e-6, 0.5, 2.0, kPi - 0.1}) {
    for (int i = 0; i < 20; ++i) {
      Vec6 X = random_twist(0.0);
      X.head<3>() = angle * random_unit();
      const SE3 e = se3_exp(X);
      const Vec6 V = random_twist(1.0, 1.0);
      const Vec6 rate = (se3_log(e * se3_exp(h * V)) - se3_log(e * se3_exp(-h * V))) / (2 * h);
      EXPECT_LT((dexp_inv(X) * V - rate).norm(), 1e-8) << "angle " << angle;
      EXPECT_LT((dexp_inv(X) * X - X).norm(), 1e-14);
    }
  }
}

TEST(Se3, TheNormIsHalfTheRootOfTwicePsiSquaredPlusQSquared) {
  Vec6 X;
  X << 0.3, -0.4, 0.0, 1.0, 2.0, -2.0;  // psi.psi = 0.25, q.q = 9
  EXPECT_DOUBLE_EQ(se3_norm(X), 0.5 * std::sqrt(2 * 0.25 + 9.0));
  EXPECT_NEAR(se3_norm(se3_exp(X)), se3_norm(X), 1e-15);  // eq. 11, |psi| < pi
}

TEST(Se3, RpyIsYawThenPitchThenRoll) {
  const Vec3 rpy(0.3, -0.7, 2.1);
  const Mat3 oracle =
      Mat3(Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
           Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()));
  EXPECT_LT(max_abs(rotation_from_rpy(rpy) - oracle), 1e-15);
}
