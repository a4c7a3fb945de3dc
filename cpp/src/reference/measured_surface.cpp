#include "dvf_rt/reference/measured_surface.hpp"

#include <algorithm>
#include <string>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {
namespace {
constexpr double kMinSize = 1e-6;  // [m] floor of an extrapolated radius or semi-axis
}  // namespace

MeasuredSurface::MeasuredSurface(const EnvironmentState& initial) : state_(initial) {
  if (const char* problem = environment_state_problem(initial)) {
    throw std::invalid_argument(std::string("MeasuredSurface: ") + problem);
  }
  require(!environment_is_curve(initial.kind), "MeasuredSurface: a circle is a curve");
}

bool MeasuredSurface::set_state(const EnvironmentState& state) noexcept {
  if (environment_is_curve(state.kind) || environment_state_problem(state) != nullptr) {
    return false;
  }
  state_ = state;
  return true;
}

SphereShape MeasuredSurface::sphere(double t) const {
  double p[EnvironmentState::kMaxParams];
  extrapolate(state_, t, p);
  return {Vec3(p[0], p[1], p[2]), std::max(p[3], kMinSize)};
}

PlaneShape MeasuredSurface::plane(double t) const {
  double p[EnvironmentState::kMaxParams];
  extrapolate(state_, t, p);
  const Vec3 n(p[3], p[4], p[5]);
  const double norm = n.norm();
  return {Vec3(p[0], p[1], p[2]),
          norm > 1e-12 ? Vec3(n / norm)
                       : Vec3(state_.params[3], state_.params[4], state_.params[5]).normalized()};
}

EllipsoidShape MeasuredSurface::ellipsoid(double t) const {
  double p[EnvironmentState::kMaxParams];
  extrapolate(state_, t, p);
  Eigen::Quaterniond q(p[6], p[7], p[8], p[9]);
  if (!(q.norm() > 1e-12)) {
    q = Eigen::Quaterniond(state_.params[6], state_.params[7], state_.params[8], state_.params[9]);
  }
  const Vec3 a = Vec3(p[3], p[4], p[5]).cwiseMax(kMinSize);
  return {Vec3(p[0], p[1], p[2]), q.normalized().toRotationMatrix(), a};
}

double MeasuredSurface::value(const Vec3& x, double t) const {
  switch (state_.kind) {
    case EnvironmentKind::kSphere:
      return sphere(t).value(x);
    case EnvironmentKind::kPlane:
      return plane(t).value(x);
    case EnvironmentKind::kEllipsoid:
      return ellipsoid(t).value(x);
    case EnvironmentKind::kCircle:  // refused by the constructor and set_state
      break;
  }
  return 0.0;
}

Vec3 MeasuredSurface::gradient(const Vec3& x, double t) const {
  switch (state_.kind) {
    case EnvironmentKind::kSphere:
      return sphere(t).gradient(x);
    case EnvironmentKind::kPlane:
      return plane(t).n;
    case EnvironmentKind::kEllipsoid:
      return ellipsoid(t).gradient(x);
    case EnvironmentKind::kCircle:
      break;
  }
  return Vec3::Zero();
}

Mat3 MeasuredSurface::hessian(const Vec3& x, double t) const {
  switch (state_.kind) {
    case EnvironmentKind::kSphere:
      return sphere(t).hessian(x);
    case EnvironmentKind::kPlane:
      return Mat3::Zero();
    case EnvironmentKind::kEllipsoid:
      return ellipsoid(t).hessian();
    case EnvironmentKind::kCircle:
      break;
  }
  return Mat3::Zero();
}

uint32_t MeasuredSurface::closest_point(const Vec3& p, double t, const Vec3& guess,
                                        const Vec3& fallback_normal, Vec3* foot,
                                        Vec3* normal) const {
  switch (state_.kind) {
    case EnvironmentKind::kSphere:
      return sphere(t).closest_point(p, fallback_normal, foot, normal);
    case EnvironmentKind::kPlane:
      return plane(t).closest_point(p, foot, normal);
    case EnvironmentKind::kEllipsoid:
    case EnvironmentKind::kCircle:
      break;
  }
  return Surface::closest_point(p, t, guess, fallback_normal, foot, normal);
}

Vec3 MeasuredSurface::initial_guess(const Vec3& p, double t) const {
  return state_.kind == EnvironmentKind::kEllipsoid ? ellipsoid(t).initial_guess(p) : p;
}

bool MeasuredSurface::foot_velocity(const Vec3& x, const Vec3& foot, const Vec3& normal, double t,
                                    Vec3* v_foot, Vec3* n_dot) const {
  double p[EnvironmentState::kMaxParams], rate[EnvironmentState::kMaxParams];
  extrapolate(state_, t, p);
  extrapolate_rate(state_, t, rate);
  switch (state_.kind) {
    case EnvironmentKind::kSphere: {
      // foot = c + r n with n = (x - c) / |x - c|: n' = -(I - n n^T) c' / |x - c|.
      if (p[3] <= kMinSize) return false;  // the radius is held at its floor
      const Vec3 c(p[0], p[1], p[2]), c_dot(rate[0], rate[1], rate[2]);
      const double rho = (x - c).norm();
      if (!(rho > 1e-9 * p[3])) return false;  // the tool at the centre: no normal
      *n_dot = -(c_dot - normal.dot(c_dot) * normal) / rho;
      *v_foot = c_dot + rate[3] * normal + p[3] * *n_dot;
      return true;
    }
    case EnvironmentKind::kPlane: {
      // foot = x - d n with d = n . (x - p0) and n the normalised normal parameter m.
      const Vec3 m(p[3], p[4], p[5]), m_dot(rate[3], rate[4], rate[5]);
      const double m_norm = m.norm();
      if (!(m_norm > 1e-12)) return false;
      *n_dot = (m_dot - normal.dot(m_dot) * normal) / m_norm;
      const Vec3 r = x - Vec3(p[0], p[1], p[2]);
      const double d = normal.dot(r);
      const double d_dot = n_dot->dot(r) - normal.dot(Vec3(rate[0], rate[1], rate[2]));
      *v_foot = -d_dot * normal - d * *n_dot;
      return true;
    }
    case EnvironmentKind::kEllipsoid:
      return Surface::foot_velocity(x, foot, normal, t, v_foot, n_dot);
    case EnvironmentKind::kCircle:
      break;
  }
  return false;
}

bool MeasuredSurface::time_derivative(const Vec3& x, double t, double* f_t, Vec3* grad_t) const {
  if (state_.kind != EnvironmentKind::kEllipsoid) return false;
  double p[EnvironmentState::kMaxParams], rate[EnvironmentState::kMaxParams];
  extrapolate(state_, t, p);
  extrapolate_rate(state_, t, rate);
  for (int i : {0, 1, 2, 6, 7, 8, 9}) {
    if (rate[i] != 0.0) return false;  // the centre moves or the axes turn: numerical
  }
  for (int i = 3; i < 6; ++i) {
    if (p[i] <= kMinSize) return false;  // a semi-axis held at its floor
  }
  ellipsoid(t).time_derivative(x, Vec3(rate[3], rate[4], rate[5]), f_t, grad_t);
  return true;
}

bool MeasuredSurface::state(double t, EnvironmentState* out) const {
  // The model's own state at t: the extrapolated parameters and their derivatives there.
  *out = state_;
  out->t_env = t;
  extrapolate(state_, t, out->params);
  extrapolate_rate(state_, t, out->dparams);
  return true;
}

}  // namespace dvf_rt
