// Non-holonomic constraints (paper eq. 15): a deforming implicit surface f(x, t) = 0 and the
// closed-form surfaces of the experiments (the beating-heart sphere, a moving plane, a breathing
// ellipsoid).
#pragma once

#include <cmath>
#include <cstdint>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/math/se3.hpp"
#include "dvf_rt/reference/environment_state.hpp"
#include "dvf_rt/reference/shapes.hpp"

namespace dvf_rt {

// An implicit surface f(x, t) = 0, f < 0 inside, f > 0 outside; the normal is grad f / |grad f|.
class Surface {
 public:
  virtual ~Surface() = default;
  virtual double value(const Vec3& x, double t) const = 0;
  // Default: central differences of value().
  virtual Vec3 gradient(const Vec3& x, double t) const;
  // Default: central differences of gradient().
  virtual Mat3 hessian(const Vec3& x, double t) const;
  // Closest point of the surface to p (the foot point) and the unit normal there. `guess`
  // is a nearby surface point (the last foot); `fallback_normal` is used where the normal is
  // undefined. Default: Newton's method on the Lagrange conditions
  // x - p + mu grad f(x) = 0, f(x) = 0, at most max_newton_iterations.
  virtual uint32_t closest_point(const Vec3& p, double t, const Vec3& guess,
                                 const Vec3& fallback_normal, Vec3* foot, Vec3* normal) const;
  // Time scale of the deformation [s]: the step of the numerical time derivative is
  // 1e-3 of it.
  virtual double time_scale() const { return 1.0; }
  // A point on or near the surface to start the first projection from.
  virtual Vec3 initial_guess(const Vec3& p, double /*t*/) const { return p; }
  // df/dt and d(grad f)/dt at x, for a surface that knows them; false (the default) otherwise.
  virtual bool time_derivative(const Vec3& /*x*/, double /*t*/, double* /*f_t*/,
                               Vec3* /*grad_t*/) const {
    return false;
  }
  // How the foot point `foot` and its unit normal move at t with the tool held at p: v_foot =
  // d foot/dt, n_dot = d normal/dt (eq. 12 in closed form). Default: from time_derivative(),
  // by differentiating the Lagrange conditions foot - p + mu grad f = 0, f = 0 in t; false
  // where there is no closed form (the tracker then differentiates numerically).
  virtual bool foot_velocity(const Vec3& p, const Vec3& foot, const Vec3& normal, double t,
                             Vec3* v_foot, Vec3* n_dot) const;
  // closest_point and foot_velocity (at the foot found) in one call, so that a closed form
  // can share their work; *has_velocity is foot_velocity's answer. Default: the two calls.
  virtual uint32_t foot_and_velocity(const Vec3& p, double t, const Vec3& guess,
                                     const Vec3& fallback_normal, Vec3* foot, Vec3* normal,
                                     Vec3* v_foot, Vec3* n_dot, bool* has_velocity) const;
  // The surface at t as measured state (environment_state.hpp) with exact time derivatives,
  // for the closed-form kinds; false for a surface that has no such state.
  virtual bool state(double /*t*/, EnvironmentState* /*out*/) const { return false; }

  static constexpr int max_newton_iterations = 30;
};

// The paper's beating heart: r(t) = r0 + dr sin(w t) about a fixed centre.
class Sphere final : public Surface {
 public:
  Sphere(const Vec3& center, double r0, double dr, double w);
  double value(const Vec3& x, double t) const override;
  Vec3 gradient(const Vec3& x, double t) const override;
  Mat3 hessian(const Vec3& x, double t) const override;
  uint32_t closest_point(const Vec3& p, double t, const Vec3& guess, const Vec3& fallback_normal,
                         Vec3* foot, Vec3* normal) const override;
  double time_scale() const override;
  bool state(double t, EnvironmentState* out) const override;
  bool foot_velocity(const Vec3& p, const Vec3& foot, const Vec3& normal, double t, Vec3* v_foot,
                     Vec3* n_dot) const override;
  uint32_t foot_and_velocity(const Vec3& p, double t, const Vec3& guess,
                             const Vec3& fallback_normal, Vec3* foot, Vec3* normal, Vec3* v_foot,
                             Vec3* n_dot, bool* has_velocity) const override;
  double radius(double t) const { return r0_ + dr_ * std::sin(w_ * t); }
  SphereShape shape(double t) const { return {center_, radius(t)}; }

 private:
  Vec3 center_;
  double r0_, dr_, w_;
};

// A plane through point + amplitude sin(w t) n with fixed unit normal n.
class MovingPlane final : public Surface {
 public:
  MovingPlane(const Vec3& point, const Vec3& normal, double amplitude, double w);
  double value(const Vec3& x, double t) const override;
  Vec3 gradient(const Vec3& x, double t) const override;
  Mat3 hessian(const Vec3& x, double t) const override;
  uint32_t closest_point(const Vec3& p, double t, const Vec3& guess, const Vec3& fallback_normal,
                         Vec3* foot, Vec3* normal) const override;
  double time_scale() const override;
  bool state(double t, EnvironmentState* out) const override;
  bool foot_velocity(const Vec3& p, const Vec3& foot, const Vec3& normal, double t, Vec3* v_foot,
                     Vec3* n_dot) const override;
  PlaneShape shape(double t) const {
    return {point_ + amplitude_ * std::sin(w_ * t) * normal_, normal_};
  }

 private:
  Vec3 point_, normal_;
  double amplitude_, w_;
};

// An ellipsoid about `center` with principal axes the columns of R and semi-axes
// a_i(t) = a0_i + da_i sin(w t); f = sum_i (y_i / a_i)^2 - 1 with y = R^T (x - center).
class Ellipsoid final : public Surface {
 public:
  Ellipsoid(const Vec3& center, const Mat3& R, const Vec3& a0, const Vec3& da, double w);
  double value(const Vec3& x, double t) const override;
  Vec3 gradient(const Vec3& x, double t) const override;
  Mat3 hessian(const Vec3& x, double t) const override;
  double time_scale() const override;
  Vec3 initial_guess(const Vec3& p, double t) const override;
  bool state(double t, EnvironmentState* out) const override;
  bool time_derivative(const Vec3& x, double t, double* f_t, Vec3* grad_t) const override;
  EllipsoidShape shape(double t) const { return {center_, R_, axes(t)}; }

 private:
  Vec3 axes(double t) const { return a0_ + da_ * std::sin(w_ * t); }
  Vec3 center_;
  Mat3 R_;
  Vec3 a0_, da_;
  double w_;
};

}  // namespace dvf_rt
