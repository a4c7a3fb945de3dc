#include "dvf_rt/arm/workspace.hpp"

#include <algorithm>
#include <cmath>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {

void check_workspace_box(const WorkspaceBox& b, const std::string& where) {
  const auto need = [&](bool ok, const std::string& what) { require(ok, where + "." + what); };
  need(std::isfinite(b.margin) && b.margin >= 0.0, "margin must be >= 0 [m]");
  need(std::isfinite(b.deceleration) && b.deceleration > 0.0, "deceleration must be > 0 [m/s^2]");
  for (int i = 0; i < 3; ++i) {
    const bool unbounded = b.lower(i) == -std::numeric_limits<double>::infinity() &&
                           b.upper(i) == std::numeric_limits<double>::infinity();
    need(unbounded || (std::isfinite(b.lower(i)) && std::isfinite(b.upper(i)) &&
                       b.upper(i) - b.lower(i) > 2.0 * b.margin),
         "lower/upper: expected each axis either unbounded or finite with upper - lower > 2 "
         "margin [m]");
  }
}

double workspace_scale(const WorkspaceBox& b, const Vec3& p_W, const Vec3& pd_W,
                       double dt) noexcept {
  const double speed = pd_W.norm();
  double s = 1.0;
  if (!(speed > 0.0)) return s;
  for (int i = 0; i < 3; ++i) {
    // the face approached on this axis, if any, and the distance to it inside the margin
    const double u = std::abs(pd_W(i));
    if (!(u > 0.0)) continue;
    const double d =
        pd_W(i) > 0.0 ? b.upper(i) - b.margin - p_W(i) : p_W(i) - (b.lower(i) + b.margin);
    if (!(d > 0.0)) return 0.0;  // at or past the shrunk face: only away from it
    if (!std::isfinite(d)) continue;
    // the positive root of c s^2 + u dt s - d = 0
    const double c = u * speed / (2.0 * b.deceleration);
    const double root = 2.0 * d / (u * dt + std::sqrt(u * dt * u * dt + 4.0 * c * d));
    s = std::min(s, root);
  }
  return s;
}

}  // namespace dvf_rt
