#include "dvf_rt/cycle/rt_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dvf_rt/common/check.hpp"
#include "dvf_rt/control/servo_model.hpp"
#include "dvf_rt/device/model.hpp"
#include "dvf_rt/device/wrench_map.hpp"

namespace dvf_rt {

long whole_ticks(double seconds, double rate) {
  const double ticks = seconds * rate;
  if (!std::isfinite(ticks) || ticks < 0.0 || ticks > 1e15) return -1;
  const double rounded = std::round(ticks);
  return std::abs(ticks - rounded) <= 1e-9 * std::max(1.0, ticks) ? static_cast<long>(rounded) : -1;
}

void check_cycle_config(const CycleConfig& c, const DeviceModel* device, const std::string& where,
                        const ArmModel* arm) {
  const auto need = [&](bool ok, const std::string& what) { require(ok, where + ": " + what); };
  need(std::isfinite(c.haptic_rate) && c.haptic_rate > 0.0, "haptic_rate must be > 0 [Hz]");
  need(std::isfinite(c.control_rate) && c.control_rate > 0.0 && c.control_rate <= c.haptic_rate,
       "control_rate must be in (0, haptic_rate] [Hz]");
  need(whole_ticks(1.0 / c.control_rate, c.haptic_rate) > 0,
       "haptic_rate (" + std::to_string(c.haptic_rate) +
           " Hz) must be a whole multiple of control_rate (" + std::to_string(c.control_rate) +
           " Hz)");
  need(std::isfinite(c.transport_delay) && c.transport_delay >= 0.0 &&
           whole_ticks(c.transport_delay, c.haptic_rate) >= 0,
       "transport_delay must be >= 0 [s] and a whole number of haptic ticks");
  const long ratio = whole_ticks(1.0 / c.control_rate, c.haptic_rate);
  check_config(c.controller, where + ".controller", ratio / c.haptic_rate);
  if (device != nullptr) {
    need(c.estimator.sample_rate == c.haptic_rate, "estimator.sample_rate must be haptic_rate");
    check_estimator_config(c.estimator, where + ".estimator");
    need(std::isfinite(c.force_scale) && c.force_scale > 0.0, "force_scale must be > 0");
    need(c.device_to_proxy.allFinite() &&
             (c.device_to_proxy.transpose() * c.device_to_proxy - Mat3::Identity())
                     .cwiseAbs()
                     .maxCoeff() < 1e-6 &&
             c.device_to_proxy.determinant() > 0.0,
         "device_to_proxy must be a rotation");
  }
  need(arm != nullptr || c.servo.perfect(),
       "servo: a servo model needs an arm (the proxy has none)");
  if (arm != nullptr) {
    check_servo_model_config(c.servo, where + ".servo");
    need(whole_ticks(c.servo.delay, c.haptic_rate) >= 0,
         "servo.delay must be a whole number of haptic ticks");
    need(std::abs(c.joints.dt * c.haptic_rate - 1.0) < 1e-12,
         "joints.dt must be 1 / haptic_rate [s] (the joints are commanded every tick)");
    check_twist_to_joints_config(c.joints);
    check_workspace_box(c.workspace, where + ".workspace");
  }
  need(arm != nullptr || !c.workspace.bounded(),
       "workspace: a workspace needs an arm (the proxy's is unbounded)");
}

namespace {
const CycleConfig& checked(const CycleConfig& c, const DeviceModel* device, const ArmModel* arm) {
  check_cycle_config(c, device, "CycleConfig", arm);
  return c;
}

// The tool's pose at the arm's start joints, once they are checked.
SE3 start_pose(const ArmModel& arm, const CycleConfig& c, const VecX& q0) {
  check_cycle_config(c, nullptr, "CycleConfig", &arm);
  require(q0.size() == arm.dof() && q0.allFinite(),
          "RtCycle: q0 must hold the arm's " + std::to_string(arm.dof()) + " finite joint angles");
  require(arm.chain().within_limits(q0.data()), "RtCycle: q0 is outside the arm's joint limits");
  const DeviceDataPtr data = make_device_data(arm.chain());
  return arm_tool_pose(arm, *data, q0);
}
}  // namespace

RtCycle::RtCycle(ReferenceSource& source, const CycleConfig& config, const SE3& X_WT0,
                 const DeviceModel* device)
    : RtCycle(source, config, X_WT0, device, nullptr) {}

RtCycle::RtCycle(ReferenceSource& source, const CycleConfig& config, const SE3& X_WT0,
                 const DeviceModel* device, const ArmModel* arm)
    : config_(checked(config, device, arm)),
      device_(device),
      dt_(1.0 / config.haptic_rate),
      ratio_(whole_ticks(1.0 / config.control_rate, config.haptic_rate)),
      step_(source, config.controller,
            {ratio_ * dt_, whole_ticks(config.transport_delay, config.haptic_rate) * dt_,
             config.servo}),
      delay_(whole_ticks(config.transport_delay, config.haptic_rate), ratio_),
      proxy_(X_WT0) {
  require(is_finite(X_WT0), "RtCycle: X_WT0 must be finite");
  check_pose(X_WT0.matrix(), "RtCycle: X_WT0");
  if (device != nullptr) estimator_ = std::make_unique<WrenchEstimator>(*device, config.estimator);
}

RtCycle::RtCycle(ReferenceSource& source, const CycleConfig& config, const ArmModel& arm,
                 const VecX& q0, const DeviceModel* device)
    : RtCycle(source, config, start_pose(arm, config, q0), device, &arm) {
  arm_ = &arm;
  arm_data_ = make_device_data(arm.chain());
  joints_ = std::make_unique<TwistToJoints>(arm, config.joints);
  q_arm_ = q0;
  q_cmd_ = q0;
  qd_cmd_.setZero(arm.dof());
  qdd_cmd_.setZero(arm.dof());
  out_.qd_arm.setZero(arm.dof());
  trail_.setZero(arm.dof(), kArmTrail);
  remember_integral();
  waiting_.setZero(6, whole_ticks(config.servo.delay, config.haptic_rate));
  J_T_.setZero(6, arm.dof());
  X_WT_arm_ = arm_tool_jacobian(arm, *arm_data_, q_arm_, &J_T_);
}

RtCycle::~RtCycle() = default;

void RtCycle::reset_arm(const double* q) noexcept {
  if (arm_ == nullptr) return;
  q_arm_ = Eigen::Map<const VecX>(q, arm_->dof());
  q_cmd_ = q_arm_;
  qd_cmd_.setZero();
  qdd_cmd_.setZero();
  trail_size_ = 0;
  remember_integral();
  waiting_.setZero();
  X_WT_arm_ = arm_tool_jacobian(*arm_, *arm_data_, q_arm_, &J_T_);
}

void RtCycle::remember_integral() noexcept {
  trail_head_ = (trail_head_ + 1) % kArmTrail;
  trail_.col(trail_head_) = q_cmd_;
  trail_size_ = std::min(trail_size_ + 1, kArmTrail);
}

double RtCycle::arm_parting(int ticks) const noexcept {
  if (arm_ == nullptr) return 0.0;
  const int n = std::clamp(ticks, 1, trail_size_);
  double nearest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const int col = (trail_head_ - i + kArmTrail) % kArmTrail;
    nearest = std::min(nearest, (trail_.col(col) - q_arm_).cwiseAbs().maxCoeff());
  }
  return nearest;
}

bool RtCycle::arm_within_limits() const noexcept {
  if (arm_ == nullptr) return true;
  const ArmLimits& L = arm_->limits();
  return (q_arm_.array() >= L.lower.array()).all() && (q_arm_.array() <= L.upper.array()).all();
}

bool RtCycle::configure(const ControllerConfig& config) noexcept {
  if (!step_.configure(config)) return false;
  config_.controller = config;
  return true;
}

double RtCycle::workspace_scale(const Vec6& V_T) noexcept {
  const WorkspaceBox& box = config_.workspace;
  if (!box.bounded()) return 1.0;
  const SE3 X_WT = arm_tool_pose(*arm_, *arm_data_, q_cmd_);
  return dvf_rt::workspace_scale(box, X_WT.p, X_WT.R * V_T.tail<3>(), dt_);  // body v to W
}

const CycleOutput& RtCycle::update(const CycleInput& in) noexcept {
  const long k = tick_++;
  CycleOutput& out = out_;
  out.tick = k;
  out.t = k * dt_;
  out.control_ran = false;
  uint32_t status = kOk;
  if (arm_ != nullptr) {  // the measured tool: g of eq. 19
    bool fresh = in.q_arm != nullptr;
    for (int i = 0; fresh && i < arm_->dof(); ++i) fresh = std::isfinite(in.q_arm[i]);
    if (fresh) {
      q_arm_ = Eigen::Map<const VecX>(in.q_arm, arm_->dof());
      X_WT_arm_ = arm_tool_jacobian(*arm_, *arm_data_, q_arm_, &J_T_);
    } else {
      status |= kArmStale;
    }
  }
  out.X_WT = pose();

  // 1. The manual wrench in the tool frame.
  if (estimator_) {
    if (in.q != nullptr) status |= estimator_->push(in.t_q, in.q);
    const double t_est = in.q != nullptr && in.t_q > out.t ? in.t_q : out.t;
    out.estimate = estimator_->estimate(t_est);
    status |= out.estimate.status;
    out.F_T = map_wrench_to_proxy(out.estimate.F_S, out.estimate.X_BS, out.X_WT,
                                  config_.device_to_proxy, config_.force_scale);
  } else {
    out.F_T = in.F_T;
  }
  if (!out.F_T.allFinite()) {  // a bad wrench sample moves nothing (and is never published)
    out.F_T.setZero();
    status |= kBadWrench;
  }

  // 2. The DVF law at the control rate, its command through the delay line.
  // The forecast (dft) starts from the command the proxy executed over the last tick.
  if (k % ratio_ == 0) {
    const Vec6 active = out.V_cmd_T;
    if (hold_) {
      out.step = step_.stop();
    } else if (step_.controller().config().feedforward == FeedForward::kDFT) {
      // dft: the pose carried through the transport delay by the commands in flight; the
      // step moves it on by its own command (seeded with the newest in flight).
      // With an arm, first through the twists still waiting in its servo, oldest first.
      SE3 measured = out.X_WT;
      for (int i = 0; i < waiting_.cols(); ++i) {
        measured = measured * se3_exp(dt_ * waiting_.col((waiting_head_ + i) % waiting_.cols()));
      }
      Vec6 newest;
      const SE3 carried = delay_.carry(measured, k, delay_.delay(), dt_, active, &newest);
      out.step = step_.update_forecast(out.t, out.X_WT, out.F_T, carried, newest);
    } else {
      out.step = step_.update_forecast(out.t, out.X_WT, out.F_T, out.X_WT, active);
    }
    out.control_ran = true;
    delay_.push(k, out.step.law.V_cmd);
  }
  out.V_cmd_T = delay_.release(k);
  status |= out.step.law.status;

  // 3. The proxy over the tick, or the arm's joint command: the twist the joints realise.
  if (arm_ != nullptr) {
    // The position bounds are about the commands' own integral, what the arm's servo tracks
    // and its driver checks (the measured joints lag it); so is the workspace's.
    const double s_w = workspace_scale(out.V_cmd_T);
    if (s_w < 1.0) status |= kWorkspace;
    // Holding, the joints come to rest. Scaled before a face, so is the null-space motion
    // (ramped): at the face it would carry the tool on by its second order, which no scale
    // of the twist takes back.
    joints_->set_centering(!hold_, s_w);
    const JointCommand& c = joints_->solve(J_T_, q_cmd_, qd_cmd_, qdd_cmd_, s_w * out.V_cmd_T);
    qdd_cmd_ = (c.qd - qd_cmd_) / dt_;
    qd_cmd_ = c.qd;
    q_cmd_ += c.qd * dt_;
    remember_integral();
    out.qd_arm = c.qd;
    out.arm_scale = s_w * c.scale;
    out.arm_bend = c.bend;
    out.V_cmd_T.noalias() = J_T_ * c.qd;
    if (waiting_.cols() > 0) {  // the newest in, the oldest out
      waiting_.col(waiting_head_) = out.V_cmd_T;
      waiting_head_ = (waiting_head_ + 1) % waiting_.cols();
    }
    status |= c.status;
  } else {
    status |= proxy_.step(out.V_cmd_T, dt_);
  }
  out.status = status;
  return out;
}

}  // namespace dvf_rt
