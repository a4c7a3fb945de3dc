#include "dvf_rt/reference/surface.hpp"

#include <cmath>
#include <string>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {
namespace {

EnvironmentState empty_state(EnvironmentKind kind, double t) {
  EnvironmentState s;
  s.kind = kind;
  s.t_env = t;
  s.num_params = environment_param_count(kind);
  return s;
}

}  // namespace

Sphere::Sphere(const Vec3& center, double r0, double dr, double w)
    : center_(center), r0_(r0), dr_(dr), w_(w) {
  require(center.allFinite(), "Sphere: center must be finite");
  check_breathing_radius("Sphere", r0, dr, w);
}

double Sphere::value(const Vec3& x, double t) const { return shape(t).value(x); }

Vec3 Sphere::gradient(const Vec3& x, double t) const { return shape(t).gradient(x); }

Mat3 Sphere::hessian(const Vec3& x, double t) const { return shape(t).hessian(x); }

uint32_t Sphere::closest_point(const Vec3& p, double t, const Vec3&, const Vec3& fallback_normal,
                               Vec3* foot, Vec3* normal) const {
  return shape(t).closest_point(p, fallback_normal, foot, normal);
}

double Sphere::time_scale() const { return w_ > 0.0 ? 1.0 / w_ : 1.0; }

bool Sphere::state(double t, EnvironmentState* out) const {
  *out = empty_state(EnvironmentKind::kSphere, t);
  for (int i = 0; i < 3; ++i) out->params[i] = center_(i);
  out->params[3] = radius(t);
  out->dparams[3] = dr_ * w_ * std::cos(w_ * t);
  out->ddparams[3] = -dr_ * w_ * w_ * std::sin(w_ * t);
  return true;
}

// The centre is fixed: the normal (p - c) / |p - c| does not turn and the foot c + r n moves
// at r'(t) n.
bool Sphere::foot_velocity(const Vec3&, const Vec3&, const Vec3& normal, double t, Vec3* v_foot,
                           Vec3* n_dot) const {
  *v_foot = dr_ * w_ * std::cos(w_ * t) * normal;
  n_dot->setZero();
  return true;
}

// r(t) and r'(t) from one sine and cosine of w t.
uint32_t Sphere::foot_and_velocity(const Vec3& p, double t, const Vec3&,
                                   const Vec3& fallback_normal, Vec3* foot, Vec3* normal,
                                   Vec3* v_foot, Vec3* n_dot, bool* has_velocity) const {
  const double s = std::sin(w_ * t), c = std::cos(w_ * t);
  const uint32_t status =
      SphereShape{center_, r0_ + dr_ * s}.closest_point(p, fallback_normal, foot, normal);
  *v_foot = dr_ * w_ * c * *normal;
  n_dot->setZero();
  *has_velocity = true;
  return status;
}

MovingPlane::MovingPlane(const Vec3& point, const Vec3& normal, double amplitude, double w)
    : point_(point), amplitude_(amplitude), w_(w) {
  require(point.allFinite() && std::isfinite(amplitude) && std::isfinite(w),
          "MovingPlane: point, amplitude and w must be finite");
  require(normal.allFinite() && normal.norm() > 1e-12, "MovingPlane: normal must be non-zero");
  normal_ = normal.normalized();
}

double MovingPlane::value(const Vec3& x, double t) const { return shape(t).value(x); }

Vec3 MovingPlane::gradient(const Vec3&, double) const { return normal_; }

Mat3 MovingPlane::hessian(const Vec3&, double) const { return Mat3::Zero(); }

uint32_t MovingPlane::closest_point(const Vec3& p, double t, const Vec3&, const Vec3&, Vec3* foot,
                                    Vec3* normal) const {
  return shape(t).closest_point(p, foot, normal);
}

double MovingPlane::time_scale() const { return w_ > 0.0 ? 1.0 / w_ : 1.0; }

bool MovingPlane::state(double t, EnvironmentState* out) const {
  *out = empty_state(EnvironmentKind::kPlane, t);
  const Vec3 p = shape(t).p;
  const Vec3 dp = amplitude_ * w_ * std::cos(w_ * t) * normal_;
  const Vec3 ddp = -amplitude_ * w_ * w_ * std::sin(w_ * t) * normal_;
  for (int i = 0; i < 3; ++i) {
    out->params[i] = p(i);
    out->dparams[i] = dp(i);
    out->ddparams[i] = ddp(i);
    out->params[3 + i] = normal_(i);
  }
  return true;
}

// The normal is fixed: the foot p - n (n . (p - p0(t))) moves at (n . p0'(t)) n.
bool MovingPlane::foot_velocity(const Vec3&, const Vec3&, const Vec3&, double t, Vec3* v_foot,
                                Vec3* n_dot) const {
  *v_foot = amplitude_ * w_ * std::cos(w_ * t) * normal_;
  n_dot->setZero();
  return true;
}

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

double Ellipsoid::value(const Vec3& x, double t) const { return shape(t).value(x); }

Vec3 Ellipsoid::gradient(const Vec3& x, double t) const { return shape(t).gradient(x); }

Mat3 Ellipsoid::hessian(const Vec3&, double t) const { return shape(t).hessian(); }

double Ellipsoid::time_scale() const { return w_ > 0.0 ? 1.0 / w_ : 1.0; }

Vec3 Ellipsoid::initial_guess(const Vec3& p, double t) const { return shape(t).initial_guess(p); }

bool Ellipsoid::time_derivative(const Vec3& x, double t, double* f_t, Vec3* grad_t) const {
  shape(t).time_derivative(x, da_ * w_ * std::cos(w_ * t), f_t, grad_t);
  return true;
}

bool Ellipsoid::state(double t, EnvironmentState* out) const {
  *out = empty_state(EnvironmentKind::kEllipsoid, t);
  const Vec3 a = axes(t);
  const Vec3 da = da_ * w_ * std::cos(w_ * t);
  const Vec3 dda = -da_ * w_ * w_ * std::sin(w_ * t);
  const Eigen::Quaterniond q(R_);
  const double quat[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 3; ++i) {
    out->params[i] = center_(i);
    out->params[3 + i] = a(i);
    out->dparams[3 + i] = da(i);
    out->ddparams[3 + i] = dda(i);
  }
  for (int i = 0; i < 4; ++i) out->params[6 + i] = quat[i];
  return true;
}

}  // namespace dvf_rt
