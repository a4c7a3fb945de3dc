#include "dvf_rt/reference/curve_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// phi = ||X||^2 = psi.psi / 2 + q.q / 4 (eq. 14 squared) with X = log(g_r(lambda)^-1 g).
double objective(const Vec6& X) {
  return 0.5 * X.head<3>().squaredNorm() + 0.25 * X.tail<3>().squaredNorm();
}

}  // namespace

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

CurveReference CurveSearch::initialize(const SE3& g, double t) noexcept {
  if (!is_finite(g) || !std::isfinite(t)) {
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

CurveReference CurveSearch::update(const SE3& g, double t) noexcept {
  if (!initialized_) return initialize(g, t);
  if (!is_finite(g) || !std::isfinite(t)) {
    CurveReference held = last_;
    held.status = kBadInput;
    return held;
  }
  const double range = curve_.lambda_max() - curve_.lambda_min();
  return descend(last_.lambda, 0.25 * range / options_.grid, g, t);
}

}  // namespace dvf_rt
