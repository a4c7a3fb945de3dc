// Holonomic constraints (paper eqs. 12-14): a curve of poses g_r(lambda, t) that moves in time,
// its tangent screw V_t (eq. 13) and its reference velocity V_d (eq. 12).
#pragma once

#include <cmath>

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// Spatial derivative (d/ds f(s)) f(s)^-1 at s = x of a curve of poses, by the 5-point central
// stencil on log(f(x + k h) f(x)^-1); truncation O(h^4).
template <typename F>
Vec6 spatial_derivative(const F& f, double x, double h) {
  const SE3 inv = f(x).inverse();
  auto Y = [&](double s) { return se3_log(f(x + s) * inv); };
  return (8.0 * (Y(h) - Y(-h)) - (Y(2.0 * h) - Y(-2.0 * h))) / (12.0 * h);
}

// ---- Holonomic constraint: a time-varying curve -----------------------------------------

class Curve {
 public:
  // lambda ranges over [lambda_min, lambda_max]; a periodic curve wraps around.
  Curve(double lambda_min, double lambda_max, bool periodic);
  virtual ~Curve() = default;

  // g_r(lambda, t).
  virtual SE3 pose(double lambda, double t) const = 0;
  // V_t = (d g_r / d lambda) g_r^-1, eq. 13. Default: spatial_derivative in lambda.
  virtual Vec6 tangent(double lambda, double t) const;
  // V_d = (d g_r / d t) g_r^-1, eq. 12. Default: spatial_derivative in t.
  virtual Vec6 velocity(double lambda, double t) const;

  double lambda_min() const { return lambda_min_; }
  double lambda_max() const { return lambda_max_; }
  bool periodic() const { return periodic_; }
  // lambda mapped into range: wrapped for a periodic curve, clamped otherwise.
  double wrap(double lambda) const;

 private:
  double lambda_min_, lambda_max_;
  bool periodic_;
};

// Orthonormal frame whose z axis is the unit vector n (x chosen from the world axes).
Mat3 frame_from_normal(const Vec3& n);

// A circle at one instant: centre c, radius r, in the plane of R_plane's x and y; the frame at
// lambda is R_plane Rz(lambda) (x radial, z along the normal), eq. 13's V_t in closed form.
SE3 circle_pose(const Vec3& c, const Mat3& R_plane, double r, double lambda);
Vec6 circle_tangent(const Vec3& c, const Mat3& R_plane, double r, double lambda);

// A circle of radius r(t) = r0 + dr sin(w t) about `center` in the plane with unit normal
// `normal`. The frame at lambda has x radial, z along the normal: R = R_plane Rz(lambda).
class CircleCurve final : public Curve {
 public:
  CircleCurve(const Vec3& center, const Vec3& normal, double r0, double dr, double w);
  SE3 pose(double lambda, double t) const override;
  Vec6 tangent(double lambda, double t) const override;
  Vec6 velocity(double lambda, double t) const override;

 private:
  Vec3 center_;
  Mat3 R_plane_;
  double r0_, dr_, w_;
};

// Piecewise geodesic through waypoints g_0..g_K (lambda in [0, K], segment k is
// g_k exp((lambda - k) log(g_k^-1 g_k+1))), closed or open, translated as a whole by
// amplitude sin(w t) (a rigid oscillation, e.g. breathing).
class PolylineCurve final : public Curve {
 public:
  // At most kMaxWaypoints waypoints, so that the curve is a value type.
  static constexpr int kMaxWaypoints = 64;
  PolylineCurve(const SE3* waypoints, int count, bool closed, const Vec3& amplitude, double w);
  SE3 pose(double lambda, double t) const override;
  Vec6 tangent(double lambda, double t) const override;
  Vec6 velocity(double lambda, double t) const override;

 private:
  // Segment index and its local parameter s in [0, 1] for lambda.
  int segment(double lambda, double* s) const;
  Vec3 offset(double t) const;

  SE3 nodes_[kMaxWaypoints + 1];
  Vec6 xi_[kMaxWaypoints];  // log(g_k^-1 g_k+1)
  int segments_;
  Vec3 amplitude_;
  double w_;
};

}  // namespace dvf_rt
