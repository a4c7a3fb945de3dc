// Constraints that move in time and the nearest reference on them (paper eqs. 12-15).
//
// Holonomic: a curve g_r(lambda, t) in SE(3); the reference minimises ||g_r^-1 g||_G over
// lambda (eq. 14). Non-holonomic: a deforming surface f(x, t) = 0 with the tool shaft along
// the normal and free roll (eq. 15). Both give g_d, the reference velocity V_d = (d g_r/dt)
// g_r^-1 (spatial, eq. 12) and a status (status.hpp). update() is allocation-free and never
// throws for finite input; its cost is bounded by the iteration caps of its options.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "dvf_rt/compliance.hpp"
#include "dvf_rt/se3.hpp"
#include "dvf_rt/status.hpp"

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

struct CurveSearchOptions {
  int grid = 256;            // samples of the global traversal
  int max_evaluations = 64;  // cap of one local search (objective + gradient evaluations)
  double tolerance = 1e-12;  // on lambda
};

struct CurveReference {
  SE3 g_d;
  Vec6 V_t = Vec6::Zero();  // eq. 13 at the minimiser
  Vec6 V_d = Vec6::Zero();  // eq. 12 at the minimiser
  double lambda = 0.0;
  double distance = 0.0;  // ||g_d^-1 g||_G
  uint32_t status = kOk;
  int evaluations = 0;
};

// The nearest reference on a curve, eq. 14: a global traversal initialises, then each cycle
// a local search from the last lambda follows the decreasing norm to the nearest local
// minimum along the descent, so the reference never jumps to a far branch while the near
// one is still a minimum. The curve must outlive the search.
class CurveSearch {
 public:
  CurveSearch(const Curve& curve, const CurveSearchOptions& options = {});
  CurveReference initialize(const SE3& g, double t);
  CurveReference update(const SE3& g, double t);  // initialize() on the first call
  bool initialized() const { return initialized_; }

 private:
  struct Sample {
    double lambda, phi, dphi;
  };
  Sample evaluate(double lambda, const SE3& g, double t, int* evals) const;
  CurveReference descend(double lambda0, double step, const SE3& g, double t);
  CurveReference finish(double lambda, const SE3& g, double t, uint32_t status, int evals);

  const Curve& curve_;
  CurveSearchOptions options_;
  std::vector<double> grid_phi_;  // the global traversal's samples, sized once at set-up
  bool initialized_ = false;
  CurveReference last_;
};

// ---- Non-holonomic constraint: a deforming surface ---------------------------------------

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
  double radius(double t) const { return r0_ + dr_ * std::sin(w_ * t); }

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

 private:
  Vec3 axes(double t) const { return a0_ + da_ * std::sin(w_ * t); }
  Vec3 center_;
  Mat3 R_;
  Vec3 a0_, da_;
  double w_;
};

struct SurfaceReference {
  SE3 g_d;
  Vec6 V_d = Vec6::Zero();  // eq. 12: the reference's motion from the deformation alone
  ScrewSet screws;          // S1 = (0, r_x), S2 = (0, r_y), S3 = (r_z, p_d x r_z), c_i = 1
  uint32_t status = kOk;
};

// The reference on a surface (eq. 15 with MATH.md's full-turn closed form): the foot point of
// the tool tip, the normal as z axis and, among all rolls about it, the rotation nearest the
// tool's own: R_d = S R with S the smallest rotation taking the tool axis R e_z to the normal
// (twist-swing decomposition). When the axis already is the normal, R_d = R. The surface must
// outlive the tracker.
class SurfaceTracker {
 public:
  explicit SurfaceTracker(const Surface& surface);
  SurfaceReference update(const SE3& g, double t);

 private:
  // g_d at time t for a fixed tool pose; warm-starts from and updates `foot`.
  SE3 reference_at(const SE3& g, double t, Vec3* foot, uint32_t* status) const;

  const Surface& surface_;
  bool has_foot_ = false;
  Vec3 foot_ = Vec3::Zero();
  SurfaceReference last_;
};

// The smallest rotation taking unit vector a to unit vector b. For b = -a the axis is
// `perpendicular` (a unit vector normal to a) and *ambiguous is set.
Mat3 swing_rotation(const Vec3& a, const Vec3& b, const Vec3& perpendicular, bool* ambiguous);

}  // namespace dvf_rt
