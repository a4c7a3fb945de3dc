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

SurfaceTracker::SurfaceTracker(const Surface& surface) : surface_(surface) {}

SE3 SurfaceTracker::reference_at(const SE3& g, double t, Vec3* foot, uint32_t* status, Vec3* v_foot,
                                 bool* has_velocity) const {
  const Vec3 axis = g.R.col(2);
  Vec3 n;
  Vec3 warm = *foot;
  bool has_v = false;
  Vec3 v;
  *status = v_foot != nullptr ? surface_.foot_and_velocity(g.p, t, warm, axis, foot, &n, &v, &has_v)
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
      if (v_foot != nullptr) has_v = surface_.foot_velocity(g.p, n, t, &v);
    }
  }
  if (v_foot != nullptr) {
    *v_foot = v;
    *has_velocity = has_v;
  }
  bool ambiguous = false;
  SE3 g_d;
  g_d.R = swing_rotation(axis, n, g.R.col(0), &ambiguous) * g.R;
  g_d.p = *foot;
  if (ambiguous) *status |= kRollAmbiguous;
  return g_d;
}

const SurfaceReference& SurfaceTracker::update(const SE3& g, double t) noexcept {
  SurfaceReference& ref = last_;
  if (!is_finite(g) || !std::isfinite(t)) {
    ref.status = kBadInput;
    return ref;
  }
  if (!has_foot_) {
    foot_ = surface_.initial_guess(g.p, t);
    has_foot_ = true;
  }
  // eq. 12 with the tool held: in closed form where the normal does not turn, else by
  // differentiating the construction in time.
  Vec3 v_foot;
  bool has_velocity = false;
  ref.g_d = reference_at(g, t, &foot_, &ref.status, &v_foot, &has_velocity);
  if (has_velocity && v_foot.allFinite()) {
    ref.V_d << Vec3::Zero(), v_foot;
  } else {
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
