// The environment as the daemon knows it: whatever constraint the latest environment_t
// describes, a deforming surface (eq. 15) or a moving circle (a curve, eq. 14), as one
// reference source. The kind may change from one message to the next.
#pragma once

#include "dvf_rt/reference/measured_surface.hpp"
#include "dvf_rt/reference/source.hpp"

namespace dvf_rt {

// A circle known only as measured state: centre c, normal n and radius r extrapolated to t
// (environment_state.hpp); its frame at lambda is frame_from_normal(n) Rz(lambda).
class MeasuredCircle final : public Curve {
 public:
  explicit MeasuredCircle(const EnvironmentState& initial);  // throws for an invalid state
  bool set_state(const EnvironmentState& state) noexcept;    // false: refused, old kept
  SE3 pose(double lambda, double t) const override;
  Vec6 tangent(double lambda, double t) const override;

 private:
  EnvironmentState state_;
};

class MeasuredEnvironment final : public ReferenceSource {
 public:
  MeasuredEnvironment();  // a placeholder: hold until the first set_state
  // The constraint of `state` (an invalid one is refused: false, the old one kept). Its
  // third derivative is the change of p'' since the previous state of the same kind, divided by
  // their time apart (0 < apart <= kJerkSpan; else none): environment_t carries two
  // derivatives, and with them alone the forecast's rate is off by A w^3 h^2 / 2 (docs/math.md).
  // The same state set again keeps the one it had.
  bool set_state(const EnvironmentState& state) noexcept;
  static constexpr double kJerkSpan = 0.0125;  // [s] states at 80 Hz or faster
  // The constraint stops moving: it stays where the newest state extrapolates to at `until`
  // [s], with zero rates, until the next state (safety.environment_stale_action = "freeze",
  // decided by the daemon's safety machine), offset by `standoff` [m] along its normal
  // ("retract"): a sphere's or a circle's radius, an ellipsoid's semi-axes grow by it, a plane
  // moves along its normal (the tool works on the side it points to). Once frozen, a second
  // call changes nothing.
  void freeze(double until, double standoff = 0.0) noexcept;
  bool frozen() const { return frozen_; }
  const Reference& reference(const SE3& g, double t) noexcept override;
  EnvironmentKind kind() const { return kind_; }
  // The newest state set, its derived third derivative in (a freeze leaves it as it was).
  const EnvironmentState& state() const { return last_; }

 private:
  bool apply(const EnvironmentState& state) noexcept;

  MeasuredSurface surface_;
  MeasuredCircle circle_;
  SurfaceSource surface_source_;
  CurveSource circle_source_;
  EnvironmentKind kind_ = EnvironmentKind::kSphere;
  EnvironmentState last_;  // the newest state set, its third derivative included
  bool has_last_ = false;  // a state has been set (last_ is not the placeholder)
  bool frozen_ = false;
};

}  // namespace dvf_rt
