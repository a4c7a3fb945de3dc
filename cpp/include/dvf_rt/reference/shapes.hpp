// The geometry of the closed-form surfaces at one instant: value f, gradient, Hessian and the
// foot point. Shared by the time laws of surface.hpp and the measured state of
// measured_surface.hpp, so both evaluate the same formulas.
#pragma once

#include <cstdint>
#include <string>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// f = |x - c| - r.
struct SphereShape {
  Vec3 c;
  double r;
  double value(const Vec3& x) const { return (x - c).norm() - r; }
  Vec3 gradient(const Vec3& x) const { return (x - c).normalized(); }
  Mat3 hessian(const Vec3& x) const;
  // Radial projection; at the centre the normal is `fallback` (kDegenerateNormal).
  uint32_t closest_point(const Vec3& p, const Vec3& fallback, Vec3* foot, Vec3* normal) const;
};

// f = n . (x - p), n a unit vector.
struct PlaneShape {
  Vec3 p;
  Vec3 n;
  double value(const Vec3& x) const { return n.dot(x - p); }
  uint32_t closest_point(const Vec3& x, Vec3* foot, Vec3* normal) const;
};

// f = sum_i (y_i / a_i)^2 - 1 with y = R^T (x - c).
struct EllipsoidShape {
  Vec3 c;
  Mat3 R;
  Vec3 a;
  double value(const Vec3& x) const;
  Vec3 gradient(const Vec3& x) const;
  Mat3 hessian() const;
  // df/dt and d(grad f)/dt at x while the semi-axes change at a_dot (centre and axes fixed).
  void time_derivative(const Vec3& x, const Vec3& a_dot, double* f_t, Vec3* grad_t) const;
  // Radial scaling of p onto f = 0 (the Newton projection's start).
  Vec3 initial_guess(const Vec3& p) const;
};

// Set-up check of a breathing radius r0 + dr sin(w t) (sphere, circle): throws, naming `where`
// and the field, unless w is finite, r0 > 0 and |dr| < r0 (the radius stays positive).
void check_breathing_radius(const std::string& where, double r0, double dr, double w);

}  // namespace dvf_rt
