#include "dvf_rt/reference.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dvf_rt {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Step of the default time derivatives of curves [s]: truncation (w h)^4/30 stays below 1e-9
// for w up to 100 rad/s; round-off is ~1e-16 |p| / h.
constexpr double kCurveTimeStep = 1e-4;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

bool finite_pose(const SE3& g) { return g.R.allFinite() && g.p.allFinite(); }

// Orthonormal frame whose z axis is the unit vector n.
Mat3 frame_from_normal(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 x = (helper - helper.dot(n) * n).normalized();
  Mat3 R;
  R << x, n.cross(x), n;
  return R;
}

Mat3 rot_z(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
  return R;
}

// phi = ||X||^2 = psi.psi / 2 + q.q / 4 (eq. 14 squared) with X = log(g_r(lambda)^-1 g).
double objective(const Vec6& X) {
  return 0.5 * X.head<3>().squaredNorm() + 0.25 * X.tail<3>().squaredNorm();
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
  require(
      std::isfinite(r0) && std::isfinite(dr) && std::isfinite(w) && r0 > 0.0 && std::abs(dr) < r0,
      "CircleCurve: radius r0 + dr sin(w t) must stay positive (r0 > |dr|); got r0 = " +
          std::to_string(r0) + ", dr = " + std::to_string(dr));
  R_plane_ = frame_from_normal(normal.normalized());
}

SE3 CircleCurve::pose(double lambda, double t) const {
  const double r = r0_ + dr_ * std::sin(w_ * t);
  SE3 g;
  g.R = R_plane_ * rot_z(lambda);
  g.p = center_ + r * g.R.col(0);
  return g;
}

Vec6 CircleCurve::tangent(double lambda, double t) const {
  const SE3 g = pose(lambda, t);
  const double r = r0_ + dr_ * std::sin(w_ * t);
  const Vec3 omega = R_plane_.col(2);
  const Vec3 dp = r * g.R.col(1);
  Vec6 V;
  V << omega, dp - omega.cross(g.p);
  return V;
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

// ---- Curve search (eq. 14) ----------------------------------------------------------------------

CurveSearch::CurveSearch(const Curve& curve, const CurveSearchOptions& options)
    : curve_(curve), options_(options), grid_phi_(std::max(options.grid, 0)) {
  require(options.grid >= 4,
          "CurveSearch: grid must be at least 4, got " + std::to_string(options.grid));
  require(options.max_evaluations >= 8, "CurveSearch: max_evaluations must be at least 8");
  require(options.tolerance > 0.0, "CurveSearch: tolerance must be positive");
}

// With X = log(g_r(lambda)^-1 g) and e = g_r^-1 g,
// de/dlambda = -(Ad_{g_r^-1} V_t)^ e, so dX/dlambda = -B_{-X} Ad_{g_r^-1} V_t (B of eq. 25).
CurveSearch::Sample CurveSearch::evaluate(double lambda, const SE3& g, double t, int* evals) const {
  ++*evals;
  const double l = curve_.wrap(lambda);
  const SE3 gr_inv = curve_.pose(l, t).inverse();
  const Vec6 X = se3_log(gr_inv * g);
  const Vec6 dX = -dexp_inv(-X) * (adjoint(gr_inv) * curve_.tangent(l, t));
  const double phi = objective(X);
  const double dphi = X.head<3>().dot(dX.head<3>()) + 0.5 * X.tail<3>().dot(dX.tail<3>());
  return {lambda, phi, dphi};
}

CurveReference CurveSearch::finish(double lambda, const SE3& g, double t, uint32_t status,
                                   int evals) {
  CurveReference ref;
  ref.lambda = curve_.wrap(lambda);
  ref.g_d = curve_.pose(ref.lambda, t);
  ref.V_t = curve_.tangent(ref.lambda, t);
  ref.V_d = curve_.velocity(ref.lambda, t);
  ref.distance = se3_norm(ref.g_d.inverse() * g);
  ref.status = status;
  ref.evaluations = evals;
  last_ = ref;
  initialized_ = true;
  return ref;
}

CurveReference CurveSearch::descend(double lambda0, double step, const SE3& g, double t) {
  int evals = 0;
  const int cap = options_.max_evaluations;
  Sample a = evaluate(lambda0, g, t, &evals);

  // At a critical point: a minimum if both neighbours are higher, flat if they are equal.
  double dir = a.dphi < 0.0 ? 1.0 : -1.0;
  if (a.dphi == 0.0 || std::abs(a.dphi) * step <= 1e-14 * (a.phi + kEps)) {
    const Sample up = evaluate(lambda0 + step, g, t, &evals);
    const Sample down = evaluate(lambda0 - step, g, t, &evals);
    const double tol = 1e-12 * (a.phi + kEps);
    if (std::abs(up.phi - a.phi) <= tol && std::abs(down.phi - a.phi) <= tol) {
      return finish(lambda0, g, t, kNonUnique, evals);
    }
    if (up.phi >= a.phi && down.phi >= a.phi) return finish(lambda0, g, t, kOk, evals);
    dir = up.phi < down.phi ? 1.0 : -1.0;
  }

  // Walk downhill with doubling steps until the slope along dir turns non-negative.
  const double range = curve_.lambda_max() - curve_.lambda_min();
  double travelled = 0.0;
  Sample b = a;
  while (true) {
    if (evals >= cap) return finish(a.lambda, g, t, kNotConverged, evals);
    double next = a.lambda + dir * step;
    if (!curve_.periodic()) next = std::clamp(next, curve_.lambda_min(), curve_.lambda_max());
    if (next == a.lambda) return finish(a.lambda, g, t, kAtBoundary, evals);
    b = evaluate(next, g, t, &evals);
    if (dir * b.dphi >= 0.0 || b.phi > a.phi) break;
    travelled += std::abs(next - a.lambda);
    if (curve_.periodic() && travelled > range) return finish(b.lambda, g, t, kNonUnique, evals);
    a = b;
    step *= 2.0;
  }

  // Brent's method on dphi = 0 inside [a, b], where the slope changes sign.
  double xa = a.lambda, fa = a.dphi, xb = b.lambda, fb = b.dphi;
  if (fa * fb > 0.0) {  // the bracket was closed by phi rising: take the lower end
    return finish(a.phi <= b.phi ? xa : xb, g, t, kOk, evals);
  }
  double xc = xa, fc = fa, d = xb - xa, e = d;
  while (evals < cap) {
    if (fb * fc > 0.0) {
      xc = xa;
      fc = fa;
      d = e = xb - xa;
    }
    if (std::abs(fc) < std::abs(fb)) {
      xa = xb;
      xb = xc;
      xc = xa;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * kEps * std::abs(xb) + 0.5 * options_.tolerance;
    const double xm = 0.5 * (xc - xb);
    if (std::abs(xm) <= tol1 || fb == 0.0) return finish(xb, g, t, kOk, evals);
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      // Inverse quadratic (or secant) step, accepted when it stays well inside the bracket.
      const double s = fb / fa;
      double p, q;
      if (xa == xc) {
        p = 2.0 * xm * s;
        q = 1.0 - s;
      } else {
        const double qq = fa / fc, r = fb / fc;
        p = s * (2.0 * xm * qq * (qq - r) - (xb - xa) * (r - 1.0));
        q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    xa = xb;
    fa = fb;
    xb += std::abs(d) > tol1 ? d : std::copysign(tol1, xm);
    fb = evaluate(xb, g, t, &evals).dphi;
  }
  return finish(xb, g, t, kNotConverged, evals);
}

CurveReference CurveSearch::initialize(const SE3& g, double t) {
  if (!finite_pose(g)) {
    last_.status = kBadInput;
    return last_;
  }
  const int n = options_.grid;
  const double range = curve_.lambda_max() - curve_.lambda_min();
  const double spacing = range / (curve_.periodic() ? n : n - 1);
  int best = 0;
  for (int i = 0; i < n; ++i) {
    const SE3 gr = curve_.pose(curve_.lambda_min() + i * spacing, t);
    grid_phi_[i] = objective(se3_log(gr.inverse() * g));
    if (grid_phi_[i] < grid_phi_[best]) best = i;
  }
  // A separate basin as low as the best one: the minimiser is not unique.
  bool unique = true;
  for (int i = 0; i < n && unique; ++i) {
    int gap = std::abs(i - best);
    if (curve_.periodic()) gap = std::min(gap, n - gap);
    unique = gap <= 2 || grid_phi_[i] > grid_phi_[best] * (1.0 + 1e-9) + kEps;
  }
  CurveReference ref = descend(curve_.lambda_min() + best * spacing, 0.25 * spacing, g, t);
  if (!unique) ref.status |= kNonUnique;
  ref.evaluations += n;
  last_ = ref;
  return ref;
}

CurveReference CurveSearch::update(const SE3& g, double t) {
  if (!initialized_) return initialize(g, t);
  if (!finite_pose(g)) {
    CurveReference held = last_;
    held.status = kBadInput;
    return held;
  }
  const double range = curve_.lambda_max() - curve_.lambda_min();
  return descend(last_.lambda, 0.25 * range / options_.grid, g, t);
}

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

// ---- Surface reference (eq. 15) -------------------------------------------------------------

Mat3 swing_rotation(const Vec3& a, const Vec3& b, const Vec3& perpendicular, bool* ambiguous) {
  const double c = a.dot(b);
  *ambiguous = 1.0 + c < 1e-9;
  if (*ambiguous) {
    const Vec3 u = (perpendicular - perpendicular.dot(a) * a).normalized();
    return 2.0 * u * u.transpose() - Mat3::Identity();
  }
  // Rotation about a x b by the angle between a and b; so3_exp keeps it orthonormal.
  const Vec3 k = a.cross(b);
  const double s = k.norm();
  if (s == 0.0) return Mat3::Identity();
  return so3_exp(std::atan2(s, c) / s * k);
}

SurfaceTracker::SurfaceTracker(const Surface& surface) : surface_(surface) {}

SE3 SurfaceTracker::reference_at(const SE3& g, double t, Vec3* foot, uint32_t* status) const {
  const Vec3 axis = g.R.col(2);
  Vec3 n;
  Vec3 warm = *foot;
  *status = surface_.closest_point(g.p, t, warm, axis, foot, &n);
  if (*status & kNotConverged) {
    // The last foot point may lie in another basin after a jump: retry from the cold start.
    Vec3 cold_foot, cold_n;
    const uint32_t cold =
        surface_.closest_point(g.p, t, surface_.initial_guess(g.p, t), axis, &cold_foot, &cold_n);
    if (!(cold & kNotConverged)) {
      *status = cold;
      *foot = cold_foot;
      n = cold_n;
    }
  }
  bool ambiguous = false;
  SE3 g_d;
  g_d.R = swing_rotation(axis, n, g.R.col(0), &ambiguous) * g.R;
  g_d.p = *foot;
  if (ambiguous) *status |= kRollAmbiguous;
  return g_d;
}

SurfaceReference SurfaceTracker::update(const SE3& g, double t) {
  if (!finite_pose(g) || !std::isfinite(t)) {
    SurfaceReference held = last_;
    held.status = kBadInput;
    return held;
  }
  if (!has_foot_) {
    foot_ = surface_.initial_guess(g.p, t);
    has_foot_ = true;
  }
  SurfaceReference ref;
  ref.g_d = reference_at(g, t, &foot_, &ref.status);
  // eq. 12 with the tool held: differentiate the construction in time.
  const Vec3 warm = foot_;
  auto at = [&](double s) {
    Vec3 f = warm;
    uint32_t ignored;
    return reference_at(g, t + s, &f, &ignored);
  };
  ref.V_d = spatial_derivative(at, 0.0, 1e-3 * surface_.time_scale());
  ref.screws = screws_surface(ref.g_d, 1.0, 1.0);
  last_ = ref;
  return ref;
}

}  // namespace dvf_rt
