#include "dvf_rt/reference/environment_state.hpp"

#include <cmath>

namespace dvf_rt {

int environment_param_count(EnvironmentKind kind) noexcept {
  switch (kind) {
    case EnvironmentKind::kSphere:
      return 4;
    case EnvironmentKind::kPlane:
      return 6;
    case EnvironmentKind::kEllipsoid:
      return 10;
    case EnvironmentKind::kCircle:
      return 7;
  }
  return 0;
}

bool environment_is_curve(EnvironmentKind kind) noexcept {
  return kind == EnvironmentKind::kCircle;
}

const char* environment_kind_name(EnvironmentKind kind) noexcept {
  switch (kind) {
    case EnvironmentKind::kSphere:
      return "sphere";
    case EnvironmentKind::kPlane:
      return "plane";
    case EnvironmentKind::kEllipsoid:
      return "ellipsoid";
    case EnvironmentKind::kCircle:
      return "circle";
  }
  return nullptr;
}

const char* environment_state_problem(const EnvironmentState& s) noexcept {
  const int n = environment_param_count(s.kind);
  if (n == 0) return "kind must be sphere (1), plane (2), ellipsoid (3) or circle (4)";
  if (s.num_params != n) {
    switch (s.kind) {
      case EnvironmentKind::kSphere:
        return "a sphere takes 4 parameters (cx, cy, cz, r)";
      case EnvironmentKind::kPlane:
        return "a plane takes 6 parameters (px, py, pz, nx, ny, nz)";
      case EnvironmentKind::kEllipsoid:
        return "an ellipsoid takes 10 parameters (c, a, quaternion)";
      case EnvironmentKind::kCircle:
        return "a circle takes 7 parameters (cx, cy, cz, nx, ny, nz, r)";
    }
  }
  if (!std::isfinite(s.t_env)) return "t_env must be finite";
  for (int i = 0; i < n; ++i) {
    if (!(std::isfinite(s.params[i]) && std::isfinite(s.dparams[i]) &&
          std::isfinite(s.ddparams[i]) && std::isfinite(s.dddparams[i]))) {
      return "every parameter and derivative must be finite";
    }
  }
  const double* p = s.params;
  switch (s.kind) {
    case EnvironmentKind::kSphere:
      if (!(p[3] > 0.0)) return "the sphere's radius must be > 0";
      break;
    case EnvironmentKind::kPlane:
      if (!(std::hypot(p[3], p[4], p[5]) > 1e-12)) return "the plane's normal must be non-zero";
      break;
    case EnvironmentKind::kEllipsoid:
      if (!(p[3] > 0.0 && p[4] > 0.0 && p[5] > 0.0)) return "the semi-axes must be > 0";
      if (!(std::hypot(std::hypot(p[6], p[7]), std::hypot(p[8], p[9])) > 1e-12)) {
        return "the ellipsoid's quaternion must be non-zero";
      }
      break;
    case EnvironmentKind::kCircle:
      if (!(std::hypot(p[3], p[4], p[5]) > 1e-12)) return "the circle's normal must be non-zero";
      if (!(p[6] > 0.0)) return "the circle's radius must be > 0";
      break;
  }
  return nullptr;
}

void extrapolate_rate(const EnvironmentState& s, double t, double* out) noexcept {
  const double h = t - s.t_env;
  for (int i = 0; i < s.num_params; ++i) {
    out[i] = s.dparams[i] + h * (s.ddparams[i] + 0.5 * h * s.dddparams[i]);
  }
}

void extrapolate(const EnvironmentState& s, double t, double* out) noexcept {
  const double h = t - s.t_env;
  for (int i = 0; i < s.num_params; ++i) {
    const double p3 = h * s.dddparams[i] / 3.0;
    out[i] = s.params[i] + h * (s.dparams[i] + 0.5 * h * (s.ddparams[i] + p3));
  }
}

}  // namespace dvf_rt
