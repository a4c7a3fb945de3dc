// Lie group SE(3) and its algebra se(3) (paper eqs. 1-11 and 25).
//
// Conventions (../shared/MATH.md): a twist or a Lie-algebra element is a 6-vector with
// rotation first, V = (omega, v) and X = log(g) = (psi, q); a wrench is F = (m, f).
// A pose g = (R, p) is the homogeneous matrix [[R, p], [0, 1]].
//
// Every function here is allocation-free and works on fixed-size Eigen types. Inputs are
// assumed valid (a rotation, a finite vector); check.hpp validates them at set-up.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dvf_rt {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// A rigid transformation g = (R, p), eq. 1.
struct SE3 {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  static SE3 identity() { return SE3{}; }
  static SE3 from_matrix(const Mat4& g);
  Mat4 matrix() const;
  SE3 inverse() const {
    SE3 out;
    out.R = R.transpose();
    out.p = -(out.R * p);
    return out;
  }
  SE3 operator*(const SE3& h) const {
    SE3 out;
    out.R = R * h.R;
    out.p = R * h.p + p;
    return out;
  }
  // The point x moved by g: R x + p.
  Vec3 act(const Vec3& x) const { return R * x + p; }
};

// Every entry of R and p finite.
inline bool is_finite(const SE3& g) { return g.R.allFinite() && g.p.allFinite(); }

// The rotation Rz(yaw) Ry(pitch) Rx(roll) of rpy = (roll, pitch, yaw): how configuration files
// give an orientation (the daemon and replay build it with this one function).
Mat3 rotation_from_rpy(const Vec3& rpy);

// Cross-product matrix: hat(x) y = x cross y.
inline Mat3 hat(const Vec3& x) {
  Mat3 M;
  M << 0.0, -x.z(), x.y(), x.z(), 0.0, -x.x(), -x.y(), x.x(), 0.0;
  return M;
}
// Inverse of hat; uses the skew-symmetric part of M.
Vec3 vee(const Mat3& M);
// se(3) element (psi, q) as the 4x4 matrix [[psi^, q], [0, 0]], eq. 1.
Mat4 hat(const Vec6& X);
// Inverse of the 4x4 hat; uses the skew-symmetric part of the rotation block.
Vec6 vee(const Mat4& M);

// Rodrigues' formula, eq. 6.
Mat3 so3_exp(const Vec3& psi);
// Logarithm of a rotation, eq. 9 as corrected in MATH.md: phi = arccos((tr R - 1)/2),
// psi^ = phi / (2 sin phi) (R - R^T). The angle comes from atan2 for accuracy; near 0 the
// series of phi / sin(phi) is used and near pi the axis comes from the symmetric part of R.
// Returns |psi| in [0, pi]. At exactly pi the sign of the axis is the one whose largest
// component is positive.
Vec3 so3_log(const Mat3& R);
// A(psi) of eq. 8 (the left Jacobian of SO(3)): I + (1-cos t)/t^2 psi^ + (t-sin t)/t^3 psi^2.
Mat3 so3_left_jacobian(const Vec3& psi);
// A(psi)^-1 = I - psi^/2 + (1 - (t/2) cot(t/2))/t^2 psi^2, singular at t = 2 pi.
Mat3 so3_left_jacobian_inv(const Vec3& psi);
// Nearest rotation to M (polar decomposition); used to remove round-off drift.
Mat3 so3_project(const Mat3& M);

// exp(psi, q) = (exp(psi), A(psi) q), eqs. 7-8.
SE3 se3_exp(const Vec6& X);
// log(R, p) = (log(R), A(psi)^-1 p), eq. 10.
Vec6 se3_log(const SE3& g);

// Ad_g = [[R, 0], [p^ R, R]], eq. 4: V_1 = Ad_g V_2 changes the frame of a twist. Written a
// whole column at a time (column j of p^ R is p x R e_j): 2.7x faster than by blocks.
inline Mat6 adjoint(const SE3& g) {
  Mat6 A;
  for (int j = 0; j < 3; ++j) {
    const Vec3 r = g.R.col(j);
    A.col(j) << r, g.p.cross(r);
    A.col(j + 3) << 0.0, 0.0, 0.0, r;
  }
  return A;
}
// Ad*_g = Ad_g^T = [[R^T, -R^T p^], [0, R^T]] (eq. 5 corrected): F_2 = Ad*_g F_1.
inline Mat6 dual_adjoint(const SE3& g) { return adjoint(g).transpose(); }
// ad_X = [[w^, 0], [v^, w^]], eq. 4: ad_X Y = [X, Y].
Mat6 ad(const Vec6& X);

// ||X|| = 1/2 sqrt(2 psi.psi + q.q), eqs. 11 and 14.
double se3_norm(const Vec6& X);
// ||g||_G = ||log(g)||, eq. 11.
double se3_norm(const SE3& g);

// B_X of eq. 25: sum_n (-1)^n B_n / n! ad_X^n, in closed form. For e' = e V_e and
// X = log(e), dX/dt = B_X V_e. It is the inverse right Jacobian of SE(3); B_X X = X.
// Singular at |psi| = 2 pi (the logs used here have |psi| <= pi).
Mat6 dexp_inv(const Vec6& X);

}  // namespace dvf_rt
