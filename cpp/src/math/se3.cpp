#include "dvf_rt/math/se3.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace dvf_rt {

Mat3 rotation_from_rpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy(2), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy(1), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy(0), Vec3::UnitX()))
      .toRotationMatrix();
}
namespace {

// Below this angle the coefficient functions use their Taylor series. The series are
// truncated after the t^8 term, whose successor is below 1e-18 at t = 0.1; above 0.1 the
// closed forms lose at most ~1e-13 relative to cancellation, on terms of size t^k.
constexpr double kSeriesAngle = 0.1;

// Horner evaluation of c0 + c1 s + c2 s^2 + c3 s^3 + c4 s^4 with s = t^2.
double even_series(double t2, double c0, double c1, double c2, double c3, double c4) {
  return c0 + t2 * (c1 + t2 * (c2 + t2 * (c3 + t2 * c4)));
}

// sin(t)/t
double coef_sin(double t) {
  if (t < kSeriesAngle) {
    return even_series(t * t, 1.0, -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880);
  }
  return std::sin(t) / t;
}

// (1 - cos t)/t^2, written as 2 sin^2(t/2)/t^2 to avoid cancellation.
double coef_cos(double t) {
  if (t < kSeriesAngle) {
    return even_series(t * t, 0.5, -1.0 / 24, 1.0 / 720, -1.0 / 40320, 1.0 / 3628800);
  }
  const double s = std::sin(0.5 * t);
  return 2.0 * s * s / (t * t);
}

// (t - sin t)/t^3
double coef_tsin(double t) {
  if (t < kSeriesAngle) {
    return even_series(t * t, 1.0 / 6, -1.0 / 120, 1.0 / 5040, -1.0 / 362880, 1.0 / 39916800);
  }
  return (t - std::sin(t)) / (t * t * t);
}

// (1 - (t/2) cot(t/2))/t^2, the psi^2 coefficient of A^-1 and of B_X on so(3).
double coef_cot(double t) {
  if (t < kSeriesAngle) {
    return even_series(t * t, 1.0 / 12, 1.0 / 720, 1.0 / 30240, 1.0 / 1209600, 1.0 / 47900160);
  }
  const double h = 0.5 * t;
  return (1.0 - h * std::cos(h) / std::sin(h)) / (t * t);
}

// (t^2 + 2 cos t - 2)/(2 t^4)
double coef_q2(double t) {
  if (t < kSeriesAngle) {
    return even_series(t * t, 1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600);
  }
  const double t2 = t * t;
  return (t2 + 2.0 * std::cos(t) - 2.0) / (2.0 * t2 * t2);
}

// (2 t - 3 sin t + t cos t)/(2 t^5)
double coef_q3(double t) {
  if (t < kSeriesAngle) {
    return even_series(t * t, 1.0 / 120, -1.0 / 2520, 1.0 / 120960, -1.0 / 9979200,
                       1.0 / 1245404160);
  }
  const double t2 = t * t;
  return (2.0 * t - 3.0 * std::sin(t) + t * std::cos(t)) / (2.0 * t2 * t2 * t);
}

// I + a psi^ + b psi^2 (eq. 6 with a = sin(t)/t, b = (1 - cos t)/t^2), with
// psi^2 = psi psi^T - t^2 I: no 3x3 products.
Mat3 rodrigues(const Vec3& psi, double a, double b) {
  Mat3 R = (b * psi) * psi.transpose();
  R.diagonal().array() += 1.0 - b * psi.squaredNorm();
  return R + hat(Vec3(a * psi));
}

// The coupling block Q(psi, q) of the left Jacobian of SE(3), rotation first:
// J_l(X) = [[A(psi), 0], [Q(psi, q), A(psi)]] (Barfoot and Furgale, 2014).
Mat3 left_jacobian_coupling(const Vec3& psi, const Vec3& q) {
  const double t = psi.norm();
  const Mat3 P = hat(psi);
  const Mat3 Q = hat(q);
  const Mat3 PQ = P * Q;
  const Mat3 PQP = PQ * P;
  const Mat3 PPQ = P * PQ;
  return 0.5 * Q + coef_tsin(t) * (PQ + Q * P + PQP) + coef_q2(t) * (PPQ + Q * P * P - 3.0 * PQP) +
         coef_q3(t) * (PQP * P + PPQ * P);
}

}  // namespace

SE3 SE3::from_matrix(const Mat4& g) {
  SE3 out;
  out.R = g.topLeftCorner<3, 3>();
  out.p = g.topRightCorner<3, 1>();
  return out;
}

Mat4 SE3::matrix() const {
  Mat4 g = Mat4::Identity();
  g.topLeftCorner<3, 3>() = R;
  g.topRightCorner<3, 1>() = p;
  return g;
}

Vec3 vee(const Mat3& M) {
  return 0.5 * Vec3(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Mat4 hat(const Vec6& X) {
  Mat4 M = Mat4::Zero();
  M.topLeftCorner<3, 3>() = hat(Vec3(X.head<3>()));
  M.topRightCorner<3, 1>() = X.tail<3>();
  return M;
}

Vec6 vee(const Mat4& M) {
  Vec6 X;
  X << vee(Mat3(M.topLeftCorner<3, 3>())), M.topRightCorner<3, 1>();
  return X;
}

Mat3 so3_exp(const Vec3& psi) {
  const double t = psi.norm();
  return rodrigues(psi, coef_sin(t), coef_cos(t));
}

Vec3 so3_log(const Mat3& R) {
  // w = sin(phi) n and c = cos(phi) for the rotation angle phi about the unit axis n.
  const Vec3 w = vee(R);
  const double c = 0.5 * (R.trace() - 1.0);
  const double s = w.norm();
  const double phi = std::atan2(s, c);
  if (c > -0.9) {
    // phi / sin(phi), by its series near 0 where both vanish.
    const double k = phi < kSeriesAngle ? even_series(phi * phi, 1.0, 1.0 / 6, 7.0 / 360,
                                                      31.0 / 15120, 127.0 / 604800)
                                        : phi / s;
    return k * w;
  }
  // Near pi, sin(phi) loses the axis; the symmetric part (R + R^T)/2 - cos(phi) I equals
  // (1 - cos phi) n n^T, whose largest diagonal entry gives n accurately.
  const Mat3 B = 0.5 * (R + R.transpose()) - c * Mat3::Identity();
  Eigen::Index k = 0;
  B.diagonal().maxCoeff(&k);
  Vec3 n = B.col(k) / std::sqrt(B(k, k) * (1.0 - c));
  n.normalize();
  if (n.dot(w) < 0.0) n = -n;
  return phi * n;
}

Mat3 so3_left_jacobian(const Vec3& psi) {
  const double t = psi.norm();
  const Mat3 P = hat(psi);
  return Mat3::Identity() + coef_cos(t) * P + coef_tsin(t) * P * P;
}

Mat3 so3_left_jacobian_inv(const Vec3& psi) {
  const double t = psi.norm();
  const Mat3 P = hat(psi);
  return Mat3::Identity() - 0.5 * P + coef_cot(t) * P * P;
}

Mat3 so3_project(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

SE3 se3_exp(const Vec6& X) {
  // eqs. 6-8 with one sin and one cos of t/2 shared by R and A(psi): sin t = 2 s c,
  // 1 - cos t = 2 s^2, and psi^2 = psi psi^T - t^2 I (no 3x3 products).
  const Vec3 psi = X.head<3>();
  const Vec3 q = X.tail<3>();
  const double t2 = psi.squaredNorm();
  const double t = std::sqrt(t2);
  double a, b, c;  // sin(t)/t, (1 - cos t)/t^2, (t - sin t)/t^3
  if (t < kSeriesAngle) {
    a = coef_sin(t);
    b = coef_cos(t);
    c = coef_tsin(t);
  } else {
    const double s = std::sin(0.5 * t), co = std::cos(0.5 * t);
    const double sin_t = 2.0 * s * co;
    a = sin_t / t;
    b = 2.0 * s * s / t2;
    c = (t - sin_t) / (t2 * t);
  }
  SE3 g;
  g.R = rodrigues(psi, a, b);
  const Vec3 pq = psi.cross(q);
  g.p = q + b * pq + c * psi.cross(pq);
  return g;
}

Vec6 se3_log(const SE3& g) {
  // q = A(psi)^-1 p applied as cross products: p - psi x p / 2 + coef_cot psi x (psi x p).
  const Vec3 psi = so3_log(g.R);
  const Vec3 pp = psi.cross(g.p);
  Vec6 X;
  X << psi, g.p - 0.5 * pp + coef_cot(psi.norm()) * psi.cross(pp);
  return X;
}

Mat6 ad(const Vec6& X) {
  const Mat3 W = hat(Vec3(X.head<3>()));
  Mat6 A = Mat6::Zero();
  A.topLeftCorner<3, 3>() = W;
  A.bottomLeftCorner<3, 3>() = hat(Vec3(X.tail<3>()));
  A.bottomRightCorner<3, 3>() = W;
  return A;
}

double se3_norm(const Vec6& X) {
  return 0.5 * std::sqrt(2.0 * X.head<3>().squaredNorm() + X.tail<3>().squaredNorm());
}

double se3_norm(const SE3& g) { return se3_norm(se3_log(g)); }

Mat6 dexp_inv(const Vec6& X) {
  // B_X = J_r(X)^-1 = J_l(-X)^-1; with J_l = [[A, 0], [Q, A]] the inverse is
  // [[A^-1, 0], [-A^-1 Q A^-1, A^-1]], evaluated at -X.
  const Vec3 psi = -X.head<3>();
  const Vec3 q = -X.tail<3>();
  const Mat3 Ainv = so3_left_jacobian_inv(psi);
  Mat6 B = Mat6::Zero();
  B.topLeftCorner<3, 3>() = Ainv;
  B.bottomRightCorner<3, 3>() = Ainv;
  B.bottomLeftCorner<3, 3>() = -Ainv * left_jacobian_coupling(psi, q) * Ainv;
  return B;
}

}  // namespace dvf_rt
