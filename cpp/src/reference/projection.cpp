// The generic foot-point projection of an implicit surface: Newton on the Lagrange
// conditions, with finite-difference gradient and Hessian defaults.
#include <Eigen/Dense>
#include <cmath>

#include "dvf_rt/reference/surface.hpp"

namespace dvf_rt {

// ---- Surfaces -------------------------------------------------------------------------------

Vec3 Surface::gradient(const Vec3& x, double t) const {
  constexpr double h = 1e-6;  // [m]
  Vec3 grad;
  for (int i = 0; i < 3; ++i) {
    const Vec3 dx = h * Vec3::Unit(i);
    grad(i) = (value(x + dx, t) - value(x - dx, t)) / (2.0 * h);
  }
  return grad;
}

Mat3 Surface::hessian(const Vec3& x, double t) const {
  constexpr double h = 1e-5;  // [m]
  Mat3 H;
  for (int i = 0; i < 3; ++i) {
    const Vec3 dx = h * Vec3::Unit(i);
    H.col(i) = (gradient(x + dx, t) - gradient(x - dx, t)) / (2.0 * h);
  }
  return 0.5 * (H + H.transpose());
}

bool Surface::foot_velocity(const Vec3& p, const Vec3& x, const Vec3& n, double t, Vec3* v_foot,
                            Vec3* n_dot) const {
  double f_t;
  Vec3 grad_t;
  if (!time_derivative(x, t, &f_t, &grad_t)) return false;
  const Vec3 grad = gradient(x, t);
  const double g2 = grad.squaredNorm();
  if (!(g2 > 0.0)) return false;
  const Mat3 H = hessian(x, t);
  const double mu = (p - x).dot(grad) / g2;  // x - p + mu grad f = 0
  // d/dt of the conditions: (I + mu H) x' + mu' grad f = -mu d(grad f)/dt, grad f . x' = -df/dt.
  Eigen::Matrix4d J;
  J << Mat3::Identity() + mu * H, grad, grad.transpose(), 0.0;
  Eigen::Vector4d rhs;
  rhs << -mu * grad_t, -f_t;
  const Eigen::Vector4d d = J.partialPivLu().solve(rhs);
  // n = grad f / |grad f|: n' = (I - n n^T) (H x' + d(grad f)/dt) / |grad f|.
  const Vec3 dgrad = H * d.head<3>() + grad_t;
  *v_foot = d.head<3>();
  *n_dot = (dgrad - n.dot(dgrad) * n) / std::sqrt(g2);
  return v_foot->allFinite() && n_dot->allFinite();
}

uint32_t Surface::foot_and_velocity(const Vec3& p, double t, const Vec3& guess,
                                    const Vec3& fallback_normal, Vec3* foot, Vec3* normal,
                                    Vec3* v_foot, Vec3* n_dot, bool* has_velocity) const {
  const uint32_t status = closest_point(p, t, guess, fallback_normal, foot, normal);
  *has_velocity = foot_velocity(p, *foot, *normal, t, v_foot, n_dot);
  return status;
}

uint32_t Surface::closest_point(const Vec3& p, double t, const Vec3& guess,
                                const Vec3& fallback_normal, Vec3* foot, Vec3* normal) const {
  uint32_t status = kOk;
  Vec3 x = guess;
  // Onto the surface along the gradient (Newton on f), then Newton on the Lagrange conditions.
  for (int i = 0; i < max_newton_iterations; ++i) {
    const Vec3 gx = gradient(x, t);
    const double g2 = gx.squaredNorm();
    if (!(g2 > 0.0)) break;
    const Vec3 dx = value(x, t) / g2 * gx;
    x -= dx;
    if (dx.norm() <= 1e-12 * (1.0 + x.norm())) break;
  }
  Vec3 gx = gradient(x, t);
  double mu = gx.squaredNorm() > 1e-24 ? (p - x).dot(gx) / gx.squaredNorm() : 0.0;
  // The Lagrange residual at (y, m); *grad receives grad f(y), reused by the next iteration.
  auto residual = [&](const Vec3& y, double m, Vec3* grad) {
    *grad = gradient(y, t);
    Eigen::Vector4d F;
    F << y - p + m * *grad, value(y, t);
    return F;
  };
  Eigen::Vector4d F;
  F << x - p + mu * gx, value(x, t);
  bool converged = false;
  for (int it = 0; it < max_newton_iterations && !converged; ++it) {
    Eigen::Matrix4d J = Eigen::Matrix4d::Zero();
    J.topLeftCorner<3, 3>() = Mat3::Identity() + mu * hessian(x, t);
    J.topRightCorner<3, 1>() = gx;
    J.bottomLeftCorner<1, 3>() = gx.transpose();
    const Eigen::Vector4d delta = J.partialPivLu().solve(-F);
    if (!delta.allFinite()) break;
    // Backtracking on |F| keeps a far start from diverging.
    double step = 1.0;
    Vec3 x1, g1;
    double mu1;
    Eigen::Vector4d F1;
    bool decreased = false;
    for (int ls = 0; ls < 12 && !decreased; ++ls) {
      x1 = x + step * delta.head<3>();
      mu1 = mu + step * delta(3);
      F1 = residual(x1, mu1, &g1);
      decreased = F1.norm() < (1.0 - 1e-4 * step) * F.norm();
      if (!decreased) step *= 0.5;
    }
    if (!decreased) {
      converged = F.norm() <= 1e-14 * (1.0 + x.norm());  // at round-off level: done
      break;
    }
    converged = step * delta.head<3>().norm() <= 1e-12 * (1.0 + x.norm());
    x = x1;
    mu = mu1;
    F = F1;
    gx = g1;
  }
  if (!converged || !x.allFinite()) {
    status |= kNotConverged;
    if (!x.allFinite()) x = guess;
  }
  // Ill-conditioned: |grad f| at the foot is tiny against its size at the tool (scale-free).
  gx = gradient(x, t);
  const double gn = gx.norm();
  if (!(gn > 1e-8 * gradient(p, t).norm())) {
    status |= kIllConditionedNormal;
    *normal = fallback_normal.normalized();
  } else {
    *normal = gx / gn;
  }
  *foot = x;
  return status;
}

}  // namespace dvf_rt
