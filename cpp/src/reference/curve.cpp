#include "dvf_rt/reference/curve.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dvf_rt/common/check.hpp"
#include "dvf_rt/reference/shapes.hpp"

namespace dvf_rt {

Mat3 frame_from_normal(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 x = (helper - helper.dot(n) * n).normalized();
  Mat3 R;
  R << x, n.cross(x), n;
  return R;
}

namespace {

// Step of the default time derivatives of curves [s]: truncation (w h)^4/30 stays below 1e-9
// for w up to 100 rad/s; round-off is ~1e-16 |p| / h.
constexpr double kCurveTimeStep = 1e-4;

Mat3 rot_z(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
  return R;
}

}  // namespace

// ---- Curves ---------------------------------------------------------------------------------

Curve::Curve(double lambda_min, double lambda_max, bool periodic)
    : lambda_min_(lambda_min), lambda_max_(lambda_max), periodic_(periodic) {
  require(std::isfinite(lambda_min) && std::isfinite(lambda_max) && lambda_max > lambda_min,
          "Curve: lambda range [" + std::to_string(lambda_min) + ", " + std::to_string(lambda_max) +
              "] is empty or not finite; expected min < max");
}

double Curve::wrap(double lambda) const {
  if (!periodic_) return std::clamp(lambda, lambda_min_, lambda_max_);
  const double range = lambda_max_ - lambda_min_;
  double s = std::fmod(lambda - lambda_min_, range);
  if (s < 0.0) s += range;
  return lambda_min_ + s;
}

Vec6 Curve::tangent(double lambda, double t) const {
  const double h = 1e-3 * (lambda_max_ - lambda_min_) / (2.0 * M_PI);
  return spatial_derivative([&](double l) { return pose(l, t); }, lambda, h);
}

Vec6 Curve::velocity(double lambda, double t) const {
  return spatial_derivative([&](double s) { return pose(lambda, s); }, t, kCurveTimeStep);
}

CircleCurve::CircleCurve(const Vec3& center, const Vec3& normal, double r0, double dr, double w)
    : Curve(0.0, 2.0 * M_PI, true), center_(center), r0_(r0), dr_(dr), w_(w) {
  require(center.allFinite(), "CircleCurve: center must be finite");
  require(normal.allFinite() && normal.norm() > 1e-12, "CircleCurve: normal must be non-zero");
  check_breathing_radius("CircleCurve", r0, dr, w);
  R_plane_ = frame_from_normal(normal.normalized());
}

SE3 circle_pose(const Vec3& c, const Mat3& R_plane, double r, double lambda) {
  SE3 g;
  g.R = R_plane * rot_z(lambda);
  g.p = c + r * g.R.col(0);
  return g;
}

Vec6 circle_tangent(const Vec3& c, const Mat3& R_plane, double r, double lambda) {
  const SE3 g = circle_pose(c, R_plane, r, lambda);
  const Vec3 omega = R_plane.col(2);
  Vec6 V;
  V << omega, r * g.R.col(1) - omega.cross(g.p);
  return V;
}

SE3 CircleCurve::pose(double lambda, double t) const {
  return circle_pose(center_, R_plane_, r0_ + dr_ * std::sin(w_ * t), lambda);
}

Vec6 CircleCurve::tangent(double lambda, double t) const {
  return circle_tangent(center_, R_plane_, r0_ + dr_ * std::sin(w_ * t), lambda);
}

Vec6 CircleCurve::velocity(double lambda, double t) const {
  const double rdot = dr_ * w_ * std::cos(w_ * t);
  Vec6 V;
  V << Vec3::Zero(), rdot * (R_plane_ * rot_z(lambda)).col(0);
  return V;
}

namespace {
int checked_segments(int count, bool closed) {
  require(count >= 2 && count <= PolylineCurve::kMaxWaypoints,
          "PolylineCurve: needs 2 to " + std::to_string(PolylineCurve::kMaxWaypoints) +
              " waypoints, got " + std::to_string(count));
  return closed ? count : count - 1;
}
}  // namespace

PolylineCurve::PolylineCurve(const SE3* waypoints, int count, bool closed, const Vec3& amplitude,
                             double w)
    : Curve(0.0, checked_segments(count, closed), closed),
      segments_(closed ? count : count - 1),
      amplitude_(amplitude),
      w_(w) {
  require(amplitude.allFinite() && std::isfinite(w), "PolylineCurve: amplitude and w finite");
  for (int k = 0; k < count; ++k) nodes_[k] = waypoints[k];
  nodes_[count] = waypoints[closed ? 0 : count - 1];
  for (int k = 0; k < segments_; ++k) {
    const SE3 rel = nodes_[k].inverse() * nodes_[k + 1];
    const double angle = so3_log(rel.R).norm();
    require(angle < M_PI - 1e-6, "PolylineCurve: waypoints " + std::to_string(k) + " and " +
                                     std::to_string((k + 1) % count) + " differ by " +
                                     std::to_string(angle) +
                                     " rad of rotation; the geodesic is not unique at pi");
    xi_[k] = se3_log(rel);
  }
}

int PolylineCurve::segment(double lambda, double* s) const {
  const double l = wrap(lambda);
  const int k = std::clamp(static_cast<int>(std::floor(l)), 0, segments_ - 1);
  *s = l - k;
  return k;
}

Vec3 PolylineCurve::offset(double t) const { return amplitude_ * std::sin(w_ * t); }

SE3 PolylineCurve::pose(double lambda, double t) const {
  double s;
  const int k = segment(lambda, &s);
  SE3 g = nodes_[k] * se3_exp(s * xi_[k]);
  g.p += offset(t);
  return g;
}

Vec6 PolylineCurve::tangent(double lambda, double t) const {
  // h = N_k exp(s xi) gives h' h^-1 = Ad_{N_k} xi; the translation by offset(t) conjugates it.
  double s;
  const int k = segment(lambda, &s);
  SE3 N = nodes_[k];
  N.p += offset(t);
  return adjoint(N) * xi_[k];
}

Vec6 PolylineCurve::velocity(double, double t) const {
  Vec6 V;
  V << Vec3::Zero(), amplitude_ * w_ * std::cos(w_ * t);
  return V;
}

}  // namespace dvf_rt
