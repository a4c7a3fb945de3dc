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

SurfaceReference SurfaceTracker::update(const SE3& g, double t) noexcept {
  if (!is_finite(g) || !std::isfinite(t)) {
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
  // eq. 12 with the tool held: in closed form where the normal does not turn, else by
  // differentiating the construction in time.
  Vec3 v_foot;
  if (surface_.foot_velocity(g.p, ref.g_d.R.col(2), t, &v_foot) && v_foot.allFinite()) {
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
  ref.screws = screws_surface(ref.g_d, 1.0, 1.0);
  last_ = ref;
  return ref;
}

}  // namespace dvf_rt
