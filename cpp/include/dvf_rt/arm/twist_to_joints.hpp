// The fixture's twist to joint velocities without distortion: saturation in the null space
// (SNS; Flacco, De Luca, Khatib, IEEE T-RO 31(3), 2015, Algorithm 1). Damped least squares
// turns the twist near singularities and limits; this keeps the task's direction and scales
// its magnitude: J qd = s V with 0 <= s <= 1, s as large as this tick's joint bounds allow and
// ramped so that it can level off at 1 within the jerk limits, one saturated joint at a time
// moved out of the least-squares solve and the others making up for it through the null
// space. The redundancy left moves the joints toward the middle of their ranges. A command
// the joints cannot realise is scaled (kJointLimited), never bent, as long as some multiple
// of it fits this tick's bounds; when none does (the joints cannot turn the tool's twist that
// fast), each joint makes for its share of it, flagged kTwistBent with the bend. A direction
// the arm cannot move in (kArmSingular) scales the twist to zero. Allocation-free, noexcept
// (the real-time tick).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>

#include "dvf_rt/arm/arm_model.hpp"
#include "dvf_rt/common/status.hpp"

namespace dvf_rt {

struct TwistToJointsConfig {
  double dt = 0.001;  // [s] the command period (the haptic rate)
  // The null-space motion toward mid-range, within the bounds left once the task is met:
  // qd_0 = -centering_gain (q - q_mid) [1/s], its change limited to centering_accel
  // [rad/s^2] (a velocity the bounds would have to stop at full jerk would bend the task).
  double centering_gain = 0.5;
  double centering_accel = 0.5;
  // Singular values of the task Jacobian below this [m/rad or m] count as lost directions.
  double singular_threshold = 1e-3;
  // A twist whose share along lost directions is above this fraction is not realisable.
  double direction_tolerance = 1e-6;
  // [rad] the commands' integral keeps this far inside each position limit: the driver checks
  // its own integral, which differs from this side's by what a start again from the measured
  // joints (RtCycle::reset_arm) leaves: the servo's residue, an encoder step.
  double position_margin = 1e-3;
};

// Throws std::invalid_argument for a bad configuration.
void check_twist_to_joints_config(const TwistToJointsConfig& config);

// Per joint, the velocity bounds this tick [rad/s] keeping every limit: position `margin`
// [rad] inside it (with room for a jerk-limited stop before it; a joint already within the
// margin, or past the limit, goes no nearer), velocity, acceleration and jerk about the previous
// command qd_prev and its rate qdd_prev. Where no acceleration keeps them all, the joint brakes at
// its acceleration limit (the jerk limit given up), flagged.
uint32_t joint_velocity_bounds(const ArmLimits& limits, double dt, const VecX& q,
                               const VecX& qd_prev, const VecX& qdd_prev, VecX* lo, VecX* hi,
                               double margin = 0.0) noexcept;

struct JointCommand {
  VecX qd;             // [rad/s] the joint velocities to command this tick
  double scale = 1.0;  // s: J qd = s V (0 when bent)
  // the largest s from which the scale can still level off at 1 within the joints' jerk
  // limits (1 when it does not bind)
  double scale_cap = 1.0;
  int saturated = 0;  // joints at a bound
  // |the joints' twist off the line of V| / |V|: 0 (to rounding) unless kTwistBent
  double bend = 0.0;
  uint32_t status = kOk;
};

class TwistToJoints {
 public:
  // Throws std::invalid_argument for a bad configuration.
  TwistToJoints(const ArmModel& arm, const TwistToJointsConfig& config);

  // V_T: the body twist demanded of the tool (rotation first), J_T its body Jacobian at q
  // (arm_tool_jacobian), qd_prev and qdd_prev the previous command and its rate.
  const JointCommand& solve(const Mat6X& J_T, const VecX& q, const VecX& qd_prev,
                            const VecX& qdd_prev, const Vec6& V_T) noexcept;

  // The null-space motion toward mid-range on (default) or off; off, it is dropped at once and
  // the bounds bring the joints to rest within their limits (a cycle holding), where a ramp
  // down at centering_accel would keep them moving for up to a second. On, its target is
  // scaled by `scale` in [0, 1] (the workspace's: at a face it ramps to rest).
  void set_centering(bool on, double scale = 1.0) noexcept {
    centering_ = on;
    centering_scale_ = std::clamp(scale, 0.0, 1.0);
  }
  const VecX& lower_bound() const { return lo_; }  // this tick's, [rad/s]
  const VecX& upper_bound() const { return hi_; }
  const TwistToJointsConfig& config() const { return config_; }

 private:
  // pinv_ = (J W)^+ with singular values below the threshold dropped; returns the rank.
  int pseudo_inverse(const Mat6X& J) noexcept;
  // The SNS solve of J x = s task within [lo_, hi_] (x_), the joints saturated so far
  // in w_ and qdN_: its largest s, < 0 when none in [0, 1] fits. best_sns: with and without
  // the centering, the better.
  double sns(const Mat6X& J_T, const Vec6& task, double centering) noexcept;
  double best_sns(const Mat6X& J_T, const Vec6& task, VecX* x, int* saturated) noexcept;
  // a_, b_: x = s a + b for the current saturation set.
  void split(const Mat6X& J_T, const Vec6& task, double centering) noexcept;
  // The largest s in [0, 1] with lo <= s a + b <= hi on the joints not saturated, and the
  // joint that limits it most (-1: none); s < 0 when no s in [0, 1] is feasible.
  double scaling_factor(const VecX& a, const VecX& b, int* critical) const noexcept;
  bool within(const VecX& x) const noexcept;
  // The largest scale this tick from which the scale can still level off at 1 (u_ the whole
  // twist's joint velocities), from the scale and rate the joints have now.
  double scale_cap(const ArmLimits& limits, const Mat6X& J_T, const Vec6& V, const VecX& qd_prev,
                   const VecX& qdd_prev) noexcept;
  // The largest s <= cap (and >= 0) that fits (x_ its joint velocities); < 0 when none does.
  double feasible_below(const Mat6X& J_T, const Vec6& V, double cap) noexcept;
  // x_: each joint on its way to s_target u_ (its share of the twist), jerk-limited, without
  // overshoot, within [lo_, hi_].
  void approach(const ArmLimits& limits, double s_target, const VecX& qd_prev,
                const VecX& qdd_prev) noexcept;

  const ArmModel& arm_;
  TwistToJointsConfig config_;
  int n_;
  VecX lo_, hi_, u_, qd0_, w_, w_best_, qdN_, qdN_best_, a_, b_, x_;
  Mat6X JW_;
  Eigen::MatrixXd pinv_, projector_;
  Eigen::Matrix<double, 6, 6> lost_;  // projector onto the lost task directions
  JointCommand out_;
  bool centering_ = true;
  double centering_scale_ = 1.0;
};

}  // namespace dvf_rt
