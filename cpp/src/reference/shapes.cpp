#include "dvf_rt/reference/shapes.hpp"

#include <cmath>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {

Mat3 SphereShape::hessian(const Vec3& x) const {
  const Vec3 d = x - c;
  const double rho = d.norm();
  const Vec3 n = d / rho;
  return (Mat3::Identity() - n * n.transpose()) / rho;
}

uint32_t SphereShape::closest_point(const Vec3& p, const Vec3& fallback, Vec3* foot,
                                    Vec3* normal) const {
  const Vec3 d = p - c;
  uint32_t status = kOk;
  // stableNorm: a tool 1e300 m away still has a direction (norm() overflows to inf, and
  // d / inf = 0 would put the foot at the centre)
  const double rho = d.stableNorm();
  if (rho <= 1e-9 * r) {
    status |= kDegenerateNormal;
    *normal = fallback.normalized();
  } else {
    *normal = d / rho;
  }
  *foot = c + r * *normal;
  return status;
}

uint32_t PlaneShape::closest_point(const Vec3& x, Vec3* foot, Vec3* normal) const {
  *foot = x - value(x) * n;
  *normal = n;
  return kOk;
}

double EllipsoidShape::value(const Vec3& x) const {
  const Vec3 y = R.transpose() * (x - c);
  return (y.array() / a.array()).square().sum() - 1.0;
}

Vec3 EllipsoidShape::gradient(const Vec3& x) const {
  const Vec3 y = R.transpose() * (x - c);
  return R * (2.0 * y.array() / a.array().square()).matrix();
}

Mat3 EllipsoidShape::hessian() const {
  return R * (2.0 / a.array().square()).matrix().asDiagonal() * R.transpose();
}

// f = sum_i y_i^2 / a_i^2 - 1: df/dt = -2 sum_i y_i^2 a_i' / a_i^3, and grad f = R (2 y_i / a_i^2)
// gives d(grad f)/dt = R (-4 y_i a_i' / a_i^3).
void EllipsoidShape::time_derivative(const Vec3& x, const Vec3& a_dot, double* f_t,
                                     Vec3* grad_t) const {
  const Vec3 y = R.transpose() * (x - c);
  const Eigen::Array3d rate = a_dot.array() / a.array().cube();
  *f_t = -2.0 * (y.array().square() * rate).sum();
  *grad_t = R * (-4.0 * y.array() * rate).matrix();
}

Vec3 EllipsoidShape::initial_guess(const Vec3& p) const {
  const double f1 = value(p) + 1.0;  // sum (y_i / a_i)^2
  if (!(f1 > 1e-24)) return c + a(2) * R.col(2);
  return c + (p - c) / std::sqrt(f1);
}

void check_breathing_radius(const std::string& where, double r0, double dr, double w) {
  require(std::isfinite(w), where + ": w must be finite [rad/s]; got " + std::to_string(w));
  require(std::isfinite(r0) && r0 > 0.0,
          where + ": r0 must be finite and > 0 [m]; got " + std::to_string(r0));
  require(std::isfinite(dr) && std::abs(dr) < r0,
          where + ": dr must be finite with |dr| < r0 = " + std::to_string(r0) +
              " (the radius r0 + dr sin(w t) stays positive) [m]; got " + std::to_string(dr));
}

}  // namespace dvf_rt
