// The constraint as measured state: what environment_t carries and the daemon knows of the
// environment. Parameters p with their time derivatives at t_env, extrapolated to any instant
// by their Taylor polynomial, h = t - t_env,
//
//   p(t) = p + p' h + p'' h^2 / 2 + p''' h^3 / 6.
//
// environment_t carries p, p' and p''; p''' is 0 unless the receiver derives it
// (MeasuredEnvironment: from the accelerations of two successive states). For a parameter that
// moves as A sin(w t) the second-order polynomial is off by at most A (w h)^3 / 6 and its rate
// by A w^3 h^2 / 2 (docs/math.md). Layouts (units in lcm_types/environment_t.lcm):
//   sphere    (cx, cy, cz, r)                          4 parameters
//   plane     (px, py, pz, nx, ny, nz)                 6 (the normal is normalised)
//   ellipsoid (cx, cy, cz, ax, ay, az, qw, qx, qy, qz) 10 (principal axes from the quaternion)
//   circle    (cx, cy, cz, nx, ny, nz, r)              7 (a curve: eq. 14; normal normalised)
#pragma once

#include <cstdint>

namespace dvf_rt {

// Values match environment_t's kind constants.
enum class EnvironmentKind : int8_t { kSphere = 1, kPlane = 2, kEllipsoid = 3, kCircle = 4 };
constexpr EnvironmentKind kEnvironmentKinds[] = {EnvironmentKind::kSphere, EnvironmentKind::kPlane,
                                                 EnvironmentKind::kEllipsoid,
                                                 EnvironmentKind::kCircle};

struct EnvironmentState {
  static constexpr int kMaxParams = 10;
  EnvironmentKind kind = EnvironmentKind::kSphere;
  double t_env = 0.0;  // [s] the instant the parameters refer to, on the cycle's clock
  int num_params = 0;
  double params[kMaxParams] = {};     // [per kind]
  double dparams[kMaxParams] = {};    // [per kind / s]
  double ddparams[kMaxParams] = {};   // [per kind / s^2]
  double dddparams[kMaxParams] = {};  // [per kind / s^3] (not on the wire: see above)
};

// Number of parameters of a kind (0: not a kind).
bool environment_is_curve(EnvironmentKind kind) noexcept;
int environment_param_count(EnvironmentKind kind) noexcept;
const char* environment_kind_name(EnvironmentKind kind) noexcept;
// What is wrong with a state, or nullptr (no allocation): an unknown kind, a parameter count
// that does not match it, a non-finite value, a radius or semi-axis <= 0, a zero normal or
// quaternion at t_env.
const char* environment_state_problem(const EnvironmentState& state) noexcept;
// The parameters extrapolated to t (num_params values into out).
void extrapolate(const EnvironmentState& state, double t, double* out) noexcept;
// Their rates there, p' + p'' h + p''' h^2 / 2 (num_params values into out).
void extrapolate_rate(const EnvironmentState& state, double t, double* out) noexcept;

}  // namespace dvf_rt
