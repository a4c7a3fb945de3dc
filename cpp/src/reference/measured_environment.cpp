#include "dvf_rt/reference/measured_environment.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {
namespace {

constexpr double kMinRadius = 1e-6;  // [m] floor of an extrapolated radius

EnvironmentState placeholder(EnvironmentKind kind) {
  EnvironmentState s;
  s.kind = kind;
  s.num_params = environment_param_count(kind);
  if (kind == EnvironmentKind::kSphere) s.params[3] = 1.0;
  if (kind == EnvironmentKind::kCircle) {
    s.params[5] = 1.0;
    s.params[6] = 1.0;
  }
  return s;
}

}  // namespace

MeasuredCircle::MeasuredCircle(const EnvironmentState& initial)
    : Curve(0.0, 2.0 * M_PI, true), state_(initial) {
  require(initial.kind == EnvironmentKind::kCircle, "MeasuredCircle: the state is not a circle");
  if (const char* problem = environment_state_problem(initial)) {
    throw std::invalid_argument(std::string("MeasuredCircle: ") + problem);
  }
}

bool MeasuredCircle::set_state(const EnvironmentState& state) noexcept {
  if (state.kind != EnvironmentKind::kCircle || environment_state_problem(state) != nullptr) {
    return false;
  }
  state_ = state;
  return true;
}

namespace {
void circle_at(const EnvironmentState& s, double t, Vec3* c, Mat3* R_plane, double* r) {
  double p[EnvironmentState::kMaxParams];
  extrapolate(s, t, p);
  Vec3 n(p[3], p[4], p[5]);
  if (!(n.norm() > 1e-12)) n = Vec3(s.params[3], s.params[4], s.params[5]);
  *c = Vec3(p[0], p[1], p[2]);
  *R_plane = frame_from_normal(n.normalized());
  *r = std::max(p[6], kMinRadius);
}
}  // namespace

SE3 MeasuredCircle::pose(double lambda, double t) const {
  Vec3 c;
  Mat3 R;
  double r;
  circle_at(state_, t, &c, &R, &r);
  return circle_pose(c, R, r, wrap(lambda));
}

Vec6 MeasuredCircle::tangent(double lambda, double t) const {
  Vec3 c;
  Mat3 R;
  double r;
  circle_at(state_, t, &c, &R, &r);
  return circle_tangent(c, R, r, wrap(lambda));
}

MeasuredEnvironment::MeasuredEnvironment()
    : surface_(placeholder(EnvironmentKind::kSphere)),
      circle_(placeholder(EnvironmentKind::kCircle)),
      surface_source_(surface_),
      circle_source_(circle_),
      last_(placeholder(EnvironmentKind::kSphere)) {}

bool MeasuredEnvironment::apply(const EnvironmentState& state) noexcept {
  const bool ok =
      environment_is_curve(state.kind) ? circle_.set_state(state) : surface_.set_state(state);
  if (ok) kind_ = state.kind;
  return ok;
}

bool MeasuredEnvironment::set_state(const EnvironmentState& state) noexcept {
  EnvironmentState next = state;
  const int n = state.num_params;
  const bool comparable = has_last_ && last_.kind == state.kind && last_.num_params == n &&
                          n >= 0 && n <= EnvironmentState::kMaxParams;
  const double apart = state.t_env - last_.t_env;
  if (comparable && apart > 0.0 && apart <= kJerkSpan) {
    for (int i = 0; i < n; ++i) next.dddparams[i] = (state.ddparams[i] - last_.ddparams[i]) / apart;
  } else if (comparable && apart == 0.0 &&
             std::equal(state.params, state.params + n, last_.params) &&
             std::equal(state.dparams, state.dparams + n, last_.dparams) &&
             std::equal(state.ddparams, state.ddparams + n, last_.ddparams)) {
    std::copy(last_.dddparams, last_.dddparams + n, next.dddparams);
  } else {
    std::fill(next.dddparams, next.dddparams + EnvironmentState::kMaxParams, 0.0);
  }
  if (!std::all_of(next.dddparams, next.dddparams + EnvironmentState::kMaxParams,
                   [](double x) { return std::isfinite(x); })) {
    std::fill(next.dddparams, next.dddparams + EnvironmentState::kMaxParams, 0.0);  // overflow
  }
  if (!apply(next)) return false;
  last_ = next;
  has_last_ = true;
  frozen_ = false;
  return true;
}

void MeasuredEnvironment::freeze(double until, double standoff) noexcept {
  if (frozen_ || !std::isfinite(until) || !std::isfinite(standoff)) return;
  EnvironmentState still = last_;
  extrapolate(last_, until, still.params);
  double* p = still.params;
  switch (still.kind) {
    case EnvironmentKind::kSphere:
      p[3] += standoff;
      break;
    case EnvironmentKind::kCircle:
      p[6] += standoff;
      break;
    case EnvironmentKind::kEllipsoid:
      for (int i = 3; i < 6; ++i) p[i] += standoff;
      break;
    case EnvironmentKind::kPlane: {
      const double n = std::sqrt(p[3] * p[3] + p[4] * p[4] + p[5] * p[5]);
      for (int i = 0; i < 3 && n > 0.0; ++i) p[i] += standoff * p[3 + i] / n;
      break;
    }
  }
  std::fill(still.dparams, still.dparams + EnvironmentState::kMaxParams, 0.0);
  std::fill(still.ddparams, still.ddparams + EnvironmentState::kMaxParams, 0.0);
  std::fill(still.dddparams, still.dddparams + EnvironmentState::kMaxParams, 0.0);
  still.t_env = until;
  apply(still);  // refused (a radius extrapolated through zero): the last one goes on
  frozen_ = true;
}

const Reference& MeasuredEnvironment::reference(const SE3& g, double t) noexcept {
  return environment_is_curve(kind_) ? circle_source_.reference(g, t)
                                     : surface_source_.reference(g, t);
}

}  // namespace dvf_rt
