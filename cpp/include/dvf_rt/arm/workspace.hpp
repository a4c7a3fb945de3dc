// The box the arm's tool keeps (docs/robot.md, "The workspace"): the arm makers' Cartesian
// limits. Before the twist goes to the joints it is scaled along its screw, never bent, so
// that the tool's origin could still stop before each face (shrunk by `margin`) were the
// twist scaled on down to rest with its origin's speed falling at `deceleration`
// (kWorkspace). A face it is past lets it move only away. The measured tool outside the
// box itself is the daemon's HOLD. Allocation-free, noexcept.
#pragma once

#include <limits>
#include <string>

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

struct WorkspaceBox {
  // [m] the box of the tool's origin in W; infinite (the default): no bound
  Vec3 lower = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 upper = Vec3::Constant(std::numeric_limits<double>::infinity());
  // [m] the commands keep this far inside each face: room for the servo's lag and overshoot
  // between the commands' integral and the measured tool
  double margin = 0.5e-3;
  // [m/s^2] the origin's braking toward a face, the whole twist scaled down with it
  double deceleration = 1.0;
  // Whether any axis is bounded (an axis is either unbounded or bounded on both sides).
  bool bounded() const { return lower.array().isFinite().any() || upper.array().isFinite().any(); }
  // The box itself, without the margin.
  bool contains(const Vec3& p) const {
    return (p.array() >= lower.array()).all() && (p.array() <= upper.array()).all();
  }
};

// Throws std::invalid_argument "<where>.<field> ..." for a box that is not one: each lower
// bound below its upper one by more than twice the margin (or both infinite), margin >= 0,
// deceleration > 0.
void check_workspace_box(const WorkspaceBox& box, const std::string& where);

// The largest s in [0, 1] for the twist whose origin velocity in W is pd_W [m/s] (the tool at
// p_W): for each face it approaches at u = n . pd_W > 0 at distance d inside the shrunk box,
// this tick at s and then s falling to 0 at the rate that slows the origin by `deceleration`,
//   u s dt + u |pd_W| s^2 / (2 deceleration) <= d,
// the smallest positive root over the faces (0 when d <= 0). 1 for an unbounded box.
double workspace_scale(const WorkspaceBox& box, const Vec3& p_W, const Vec3& pd_W,
                       double dt) noexcept;

}  // namespace dvf_rt
