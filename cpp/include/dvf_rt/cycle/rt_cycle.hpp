// The real-time cycle: one haptic tick of the whole chain, shared by the simulator, the daemon
// and replay, so the same inputs and timing give the same outputs everywhere.
//
// Per tick k (run-relative time t = k / haptic_rate):
//   1. a new joint sample, if any, goes to the wrench estimator (eq. 29), and the estimate is
//      mapped to the proxy's tool frame (device_to_proxy, force_scale); without a device the
//      manual wrench comes in the tool frame directly;
//   2. every haptic_rate / control_rate ticks the DVF step (eqs. 19-23) runs on the proxy pose
//      and that wrench, and its command enters the transport-delay line;
//   3. the proxy (eq. 28) integrates the command in effect over the tick.
// With an arm (the second constructor) the fixture acts on the arm's measured tool instead
// (docs/robot.md): the law's robot state g of eq. 19 is X_WT = FK(q_measured) X_ET, read from
// each tick's arm state, and in step 3 the command in effect becomes joint velocities within
// the joints' four limits (arm/twist_to_joints.hpp: scaled along its screw, never bent
// silently), scaled first to stop the tool before its workspace's faces (arm/workspace.hpp),
// for the arm to execute; the forecast carries the pose by the twists the joints
// realise, through the servo's delay and inverse when it has a model of the servo
// (control/servo_model.hpp; perfect without). The proxy is not used.
// update() is allocation-free and noexcept. Its invariant: the command handed to the proxy (or
// the arm) is finite and within the speed and acceleration limits (or the stop ramp, flagged),
// the joint command within the joints' limits, and the pose stays finite and on SE(3),
// whatever the inputs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "dvf_rt/arm/twist_to_joints.hpp"
#include "dvf_rt/arm/workspace.hpp"
#include "dvf_rt/control/delay_line.hpp"
#include "dvf_rt/control/proxy.hpp"
#include "dvf_rt/control/step.hpp"
#include "dvf_rt/device/estimator.hpp"

namespace dvf_rt {

struct CycleConfig {
  double haptic_rate = 1000.0;   // [Hz] ticks: joint samples, proxy integration
  double control_rate = 200.0;   // [Hz] DVF law; haptic_rate must be a whole multiple of it
  double transport_delay = 0.0;  // [s] command to proxy, a whole number of ticks
  ControllerConfig controller;
  EstimatorConfig estimator;                // with a device; its sample_rate must be haptic_rate
  Mat3 device_to_proxy = Mat3::Identity();  // rotation of the device base in the proxy's world
  double force_scale = 1.0;                 // [-] device wrench to proxy wrench
  TwistToJointsConfig joints;               // with an arm; its dt must be 1 / haptic_rate
  ServoModelConfig servo;                   // with an arm: its joint servo, as dft sees it
  WorkspaceBox workspace;                   // with an arm: the box its tool keeps
};

// Throws std::invalid_argument "<where>: <field> ..." for a configuration the cycle cannot run.
void check_cycle_config(const CycleConfig& config, const DeviceModel* device,
                        const std::string& where, const ArmModel* arm = nullptr);

// Whole number of ticks in `seconds` at `rate`, or -1 when it is not one (within 1e-9).
long whole_ticks(double seconds, double rate);

struct CycleInput {
  const double* q = nullptr;  // [rad] a new joint sample (dof values), or nullptr: none
  double t_q = 0.0;           // [s] its time on the cycle's run-relative clock
  Vec6 F_T = Vec6::Zero();    // [N m, N] manual wrench, tool frame (used without a device)
  // [rad] with an arm: its measured joints this tick (dof values), or nullptr: none came, the
  // last one is used (kArmStale)
  const double* q_arm = nullptr;
};

struct CycleOutput {
  long tick = 0;
  double t = 0.0;  // [s] run-relative time of the tick, tick / haptic_rate
  SE3 X_WT;  // the tool's pose at the start of the tick (proxy, or arm measured): what the law saw
  Vec6 F_T = Vec6::Zero();      // [N m, N] manual wrench the law saw, tool frame
  WrenchEstimate estimate;      // the estimator's latest (with a device)
  bool control_ran = false;     // the DVF law ran (or the stop ramp was taken) this tick
  StepOutput step;              // the latest control cycle (its law's output: step.law)
  Vec6 V_cmd_T = Vec6::Zero();  // [rad/s, m/s] body velocity the proxy (arm) executes this tick
  // With an arm: the joint command for this tick and its scale along the law's twist
  // (J qd = arm_scale V: the workspace's scale times JointCommand's, or bent by arm_bend).
  VecX qd_arm;             // [rad/s]
  double arm_scale = 1.0;  // [-]
  double arm_bend = 0.0;   // [-]
  uint32_t status = kOk;   // control | estimator | cycle flags of this tick
};

class RtCycle {
 public:
  // Throws for a bad configuration. `source` and `device` must outlive the cycle.
  RtCycle(ReferenceSource& source, const CycleConfig& config, const SE3& X_WT0,
          const DeviceModel* device = nullptr);
  // With an arm, at joints q0 (within its limits; the tool at FK(q0) X_ET). `arm` must
  // outlive the cycle.
  RtCycle(ReferenceSource& source, const CycleConfig& config, const ArmModel& arm, const VecX& q0,
          const DeviceModel* device = nullptr);
  ~RtCycle();

  // One tick.
  const CycleOutput& update(const CycleInput& in) noexcept;
  // Run-time change of the controller, validated against the control period; refused whole.
  bool configure(const ControllerConfig& config) noexcept;
  // HOLD (true): from the next control tick the command ramps to zero within the acceleration
  // limits and the proxy comes to rest and holds its pose; false resumes the law.
  void set_hold(bool hold) noexcept { hold_ = hold; }
  bool holding() const { return hold_; }

  // With an arm: start again from its measured joints q (dof values, finite: the caller
  // checks), the commands' integral and history with them, at rest. For a daemon before it arms
  // (and while it holds at rest), so that the commands start where the arm is; and while the arm's
  // driver has stopped it, since the driver ignores commands then and starts again from rest.
  void reset_arm(const double* q) noexcept;
  // With an arm: whether the joint command and its rate are zero; and how far [rad] (the
  // largest joint's) the measured joints are from the nearest of the commands' integrals over
  // the last `ticks` ticks (at most kArmTrail): a state is of the arm some ticks back (the
  // commands in flight, a driver behind its stream), and the servo lags it; a blocked arm
  // parts from all of them.
  bool arm_at_rest() const noexcept {
    return arm_ != nullptr && qd_cmd_.isZero(0.0) && qdd_cmd_.isZero(0.0);
  }
  static constexpr int kArmTrail = 64;
  double arm_parting(int ticks = 1) const noexcept;
  // With an arm: whether its measured joints are within their position limits (true without).
  bool arm_within_limits() const noexcept;
  // The tool's pose: the proxy's, or with an arm the latest measured.
  const SE3& pose() const { return arm_ != nullptr ? X_WT_arm_ : proxy_.pose(); }
  const ArmModel* arm() const { return arm_; }
  long tick() const { return tick_; }
  double dt() const { return dt_; }
  long ticks_per_control() const { return ratio_; }
  const CycleConfig& config() const { return config_; }
  const Controller& controller() const { return step_.controller(); }
  const WrenchEstimator* estimator() const { return estimator_.get(); }

 private:
  // Both: the configuration checked with the arm (or none) it is for.
  RtCycle(ReferenceSource& source, const CycleConfig& config, const SE3& X_WT0,
          const DeviceModel* device, const ArmModel* arm);
  CycleConfig config_;
  const DeviceModel* device_;
  double dt_;
  long ratio_;
  DvfStep step_;
  DelayLine delay_;
  Proxy proxy_;
  std::unique_ptr<WrenchEstimator> estimator_;
  // With an arm: its model, the latest measured joints, pose and Jacobian, the commands'
  // integral from q0, and the previous joint command and its rate (the bounds of twist to
  // joints are about these three).
  const ArmModel* arm_ = nullptr;
  DeviceDataPtr arm_data_;
  std::unique_ptr<TwistToJoints> joints_;
  VecX q_arm_, q_cmd_, qd_cmd_, qdd_cmd_;
  Eigen::MatrixXd trail_;  // the commands' integral of the last kArmTrail ticks, a ring
  int trail_head_ = 0, trail_size_ = 0;
  void remember_integral() noexcept;
  // The twists the joints were commanded over the servo model's delay, a ring: still waiting
  // in the servo, they have not moved the measured tool yet.
  Eigen::Matrix<double, 6, Eigen::Dynamic> waiting_;
  int waiting_head_ = 0;
  Mat6X J_T_;
  SE3 X_WT_arm_;
  // The scale that keeps the tool's origin at the commands' integral stopping before the
  // workspace's faces (1 without a box).
  double workspace_scale(const Vec6& V_T) noexcept;
  bool hold_ = false;
  long tick_ = 0;
  CycleOutput out_;
};

}  // namespace dvf_rt
