#include "dvf_rt/reference/surface_tracker.hpp"

#include <cmath>

#include "dvf_rt/reference/curve.hpp"

namespace dvf_rt {

// ---- Surface reference (eq. 15) -------------------------------------------------------------

Mat3 swing_rotation(const Vec3& a, const Vec3& b, const Vec3& perpendicular, bool* ambiguous) {
  const double c = a.dot(b);
  *ambiguous = 1.0 + c < 1e-9;
  if (*ambiguous) {
    const Vec3 u = (perpendicular - perpendicular.dot(a) * a).normalized();
    return 2.0 * u * u.transpose() - Mat3::Identity();
  }
  // Rotation about a x b by the angle between the unit vectors a and b, without
  // trigonometry: the unit quaternion (w, v) ~ (1 + a.b, a x b) (the half angle), and
  // R = (w^2 - v.v) I + 2 v v^T + 2 w v^ (eq. 6 in Euler-Rodrigues form), orthonormal to
  // round-off for any unit (w, v).
  const Vec3 k = a.cross(b);
  const double s = 1.0 / std::sqrt((1.0 + c) * (1.0 + c) + k.squaredNorm());
  const double w = (1.0 + c) * s;
  const Vec3 v = k * s;
  Mat3 R = (2.0 * v) * v.transpose();
  R.diagonal().array() += w * w - v.squaredNorm();
  return R + hat(Vec3(2.0 * w * v));
}

// The unit quaternion of the swing is q = q_u / |q_u| with q_u = (1 + a.b, a x b), and the
// spatial rate of a unit quaternion is w = 2 vec(q' q*); the normalisation drops out:
// w = 2 vec(q_u' q_u*) / |q_u|^2 with q_u' = (a.b', a x b').
Vec3 swing_rate(const Vec3& a, const Vec3& b, const Vec3& b_dot) {
  const double w = 1.0 + a.dot(b);
  const Vec3 v = a.cross(b);
  const Vec3 k = a.cross(b_dot);
  return 2.0 * (w * k - a.dot(b_dot) * v - k.cross(v)) / (w * w + v.squaredNorm());
}

SurfaceTracker::SurfaceTracker(const Surface& surface) : surface_(surface) {}

SE3 SurfaceTracker::reference_at(const SE3& g, double t, Vec3* foot, uint32_t* status, Vec6* V_d,
                                 bool* has_velocity) const {
  const Vec3 axis = g.R.col(2);
  Vec3 n;
  Vec3 warm = *foot;
  bool has_v = false;
  Vec3 v, n_dot;
  *status = V_d != nullptr
                ? surface_.foot_and_velocity(g.p, t, warm, axis, foot, &n, &v, &n_dot, &has_v)
                : surface_.closest_point(g.p, t, warm, axis, foot, &n);
  if (*status & kNotConverged) {
    // The last foot point may lie in another basin after a jump: retry from the cold start.
    Vec3 cold_foot, cold_n;
    const uint32_t cold =
        surface_.closest_point(g.p, t, surface_.initial_guess(g.p, t), axis, &cold_foot, &cold_n);
    if (!(cold & kNotConverged)) {
      *status = cold;
      *foot = cold_foot;
      n = cold_n;
      if (V_d != nullptr) has_v = surface_.foot_velocity(g.p, *foot, n, t, &v, &n_dot);
    }
  }
  bool ambiguous = false;
  SE3 g_d;
  g_d.R = swing_rotation(axis, n, g.R.col(0), &ambiguous) * g.R;
  g_d.p = *foot;
  if (ambiguous) *status |= kRollAmbiguous;
  if (V_d != nullptr) {
    // eq. 12 with the tool held: R_d = S(n) R turns at the swing's rate, p_d moves at v (at
    // a foot that solves the Lagrange conditions, whose derivative gave v).
    *has_velocity = has_v && !ambiguous && !(*status & kNotConverged);
    if (*has_velocity && n_dot.isZero(0.0)) {
      *V_d << Vec3::Zero(), v;  // the normal holds: R_d is fixed
    } else if (*has_velocity) {
      const Vec3 w_d = swing_rate(axis, n, n_dot);
      *V_d << w_d, v - w_d.cross(*foot);
    }
    *has_velocity = *has_velocity && V_d->allFinite();
  }
  return g_d;
}

const Reference& SurfaceTracker::update(const SE3& g, double t) noexcept {
  Reference& ref = last_;
  if (!is_finite(g) || !std::isfinite(t)) {
    ref.status = kBadInput;
    return ref;
  }
  if (!has_foot_) {
    foot_ = surface_.initial_guess(g.p, t);
    has_foot_ = true;
  }
  // eq. 12 with the tool held: in closed form where the surface knows how it moves, else by
  // differentiating the construction in time.
  bool has_velocity = false;
  ref.g_d = reference_at(g, t, &foot_, &ref.status, &ref.V_d, &has_velocity);
  if (!has_velocity) {
    const Vec3 warm = foot_;
    auto at = [&](double s) {
      Vec3 f = warm;
      uint32_t ignored;
      return reference_at(g, t + s, &f, &ignored);
    };
    ref.V_d = spatial_derivative(at, 0.0, 1e-3 * surface_.time_scale());
  }
  screws_surface(ref.g_d, 1.0, 1.0, &ref.screws);
  return ref;
}

}  // namespace dvf_rt
