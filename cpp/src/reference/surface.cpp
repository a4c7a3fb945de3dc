#include "dvf_rt/reference/surface.hpp"

#include <cmath>
#include <string>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {

Sphere::Sphere(const Vec3& center, double r0, double dr, double w)
    : center_(center), r0_(r0), dr_(dr), w_(w) {
  require(center.allFinite(), "Sphere: center must be finite");
  require(
      std::isfinite(r0) && std::isfinite(dr) && std::isfinite(w) && r0 > 0.0 && std::abs(dr) < r0,
      "Sphere: radius r0 + dr sin(w t) must stay positive (r0 > |dr|); got r0 = " +
          std::to_string(r0) + ", dr = " + std::to_string(dr));
}

double Sphere::value(const Vec3& x, double t) const { return (x - center_).norm() - radius(t); }

Vec3 Sphere::gradient(const Vec3& x, double) const { return (x - center_).normalized(); }

Mat3 Sphere::hessian(const Vec3& x, double) const {
  const Vec3 d = x - center_;
  const double r = d.norm();
  const Vec3 n = d / r;
  return (Mat3::Identity() - n * n.transpose()) / r;
}

uint32_t Sphere::closest_point(const Vec3& p, double t, const Vec3&, const Vec3& fallback_normal,
                               Vec3* foot, Vec3* normal) const {
  const Vec3 d = p - center_;
  const double r = radius(t);
  uint32_t status = kOk;
  if (d.norm() <= 1e-9 * r) {
    status |= kDegenerateNormal;
    *normal = fallback_normal.normalized();
  } else {
    *normal = d.normalized();
  }
  *foot = center_ + r * *normal;
  return status;
}

double Sphere::time_scale() const { return w_ > 0.0 ? 1.0 / w_ : 1.0; }

MovingPlane::MovingPlane(const Vec3& point, const Vec3& normal, double amplitude, double w)
    : point_(point), amplitude_(amplitude), w_(w) {
  require(point.allFinite() && std::isfinite(amplitude) && std::isfinite(w),
          "MovingPlane: point, amplitude and w must be finite");
  require(normal.allFinite() && normal.norm() > 1e-12, "MovingPlane: normal must be non-zero");
  normal_ = normal.normalized();
}

double MovingPlane::value(const Vec3& x, double t) const {
  return normal_.dot(x - point_) - amplitude_ * std::sin(w_ * t);
}

Vec3 MovingPlane::gradient(const Vec3&, double) const { return normal_; }

Mat3 MovingPlane::hessian(const Vec3&, double) const { return Mat3::Zero(); }

uint32_t MovingPlane::closest_point(const Vec3& p, double t, const Vec3&, const Vec3&, Vec3* foot,
                                    Vec3* normal) const {
  *foot = p - value(p, t) * normal_;
  *normal = normal_;
  return kOk;
}

double MovingPlane::time_scale() const { return w_ > 0.0 ? 1.0 / w_ : 1.0; }

Ellipsoid::Ellipsoid(const Vec3& center, const Mat3& R, const Vec3& a0, const Vec3& da, double w)
    : center_(center), R_(R), a0_(a0), da_(da), w_(w) {
  require(center.allFinite() && R.allFinite() && std::isfinite(w),
          "Ellipsoid: center, R and w must be finite");
  require(
      (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0.0,
      "Ellipsoid: R must be a rotation (principal axes as columns)");
  require(a0.allFinite() && da.allFinite() && (a0.array() > da.array().abs()).all(),
          "Ellipsoid: semi-axes a0 + da sin(w t) must stay positive (a0_i > |da_i|)");
}

double Ellipsoid::value(const Vec3& x, double t) const {
  const Vec3 y = R_.transpose() * (x - center_);
  return (y.array() / axes(t).array()).square().sum() - 1.0;
}

Vec3 Ellipsoid::gradient(const Vec3& x, double t) const {
  const Vec3 y = R_.transpose() * (x - center_);
  return R_ * (2.0 * y.array() / axes(t).array().square()).matrix();
}

Mat3 Ellipsoid::hessian(const Vec3&, double t) const {
  return R_ * (2.0 / axes(t).array().square()).matrix().asDiagonal() * R_.transpose();
}

double Ellipsoid::time_scale() const { return w_ > 0.0 ? 1.0 / w_ : 1.0; }

Vec3 Ellipsoid::initial_guess(const Vec3& p, double t) const {
  const double f1 = value(p, t) + 1.0;  // sum (y_i / a_i)^2: radial scaling onto f = 0
  if (!(f1 > 1e-24)) return center_ + axes(t)(2) * R_.col(2);
  return center_ + (p - center_) / std::sqrt(f1);
}

}  // namespace dvf_rt
