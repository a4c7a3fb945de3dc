#include "dvf_rt/sim/arm_sim.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "../device/device_data.hpp"
#include "dvf_rt/common/check.hpp"
#include "dvf_rt/cycle/rt_cycle.hpp"

namespace dvf_rt {

void check_arm_servo_config(const ArmServoConfig& c) {
  const auto need = [](bool ok, const std::string& what) {
    require(ok, "ArmServoConfig: " + what);
  };
  need(std::isfinite(c.rate) && c.rate > 0.0, "rate must be > 0 [Hz]");
  need(c.substeps >= 1 && c.substeps <= 1000, "substeps must be in [1, 1000]");
  need(std::isfinite(c.bandwidth) && c.bandwidth > 0.0 && c.bandwidth < c.rate / 4.0,
       "bandwidth must be in (0, rate / 4) [Hz]");
  need(std::isfinite(c.damping_ratio) && c.damping_ratio > 0.0, "damping_ratio must be > 0");
  need(whole_ticks(c.delay, c.rate) >= 0 && whole_ticks(c.delay, c.rate) <= 1000,
       "delay must be a whole number of periods, at most 1000 [s]");
  need(std::isfinite(c.filter_cutoff) && c.filter_cutoff >= 0.0,
       "filter_cutoff must be >= 0 [Hz] (0: no filter)");
  need(std::isfinite(c.quantization) && c.quantization >= 0.0, "quantization must be >= 0 [rad]");
}

namespace {
const ArmServoConfig& checked(const ArmServoConfig& c) {
  check_arm_servo_config(c);
  return c;
}
}  // namespace

ArmSim::ArmSim(const ArmModel& arm, const ArmServoConfig& config, const VecX& q0)
    : arm_(arm),
      config_(checked(config)),
      data_(make_device_data(arm.chain())),
      delay_ticks_(whole_ticks(config.delay, config.rate)) {
  const int n = arm.dof();
  require(q0.size() == n && q0.allFinite(),
          "ArmSim: q0 must hold the arm's " + std::to_string(n) + " finite joint angles");
  require(arm.chain().within_limits(q0.data()), "ArmSim: q0 is outside the joint limits");
  q_ = q0;
  q_d_ = q0;
  q_cmd_ = q0;
  for (VecX* v : {&qd_, &qd_d_, &qdd_d_, &tau_, &last_, &last_rate_, &ra_, &rhs_, &tau_f_}) {
    v->setZero(n);
  }
  queue_.setZero(n, delay_ticks_ + 1);
  data_->q.data = q0;
  data_->dyn.JntToMass(data_->q, data_->M);
  const double w = 2.0 * M_PI * config.bandwidth;
  K_p_ = data_->M.data.diagonal() * w * w;
  K_d_ = data_->M.data.diagonal() * 2.0 * config.damping_ratio * w;
  measure();
}

void ArmSim::measure() {
  q_meas_ = q_;
  if (config_.quantization > 0.0) {
    for (int i = 0; i < q_.size(); ++i) {
      q_meas_(i) = config_.quantization * std::round(q_(i) / config_.quantization);
    }
  }
}

void ArmSim::check_command(const VecX& qd_c) {
  const ArmLimits& lim = arm_.limits();
  const double dt = 1.0 / config_.rate;
  constexpr double slack = 1.0 + 1e-9;  // rounding in the sender's arithmetic
  for (int i = 0; i < qd_c.size(); ++i) {
    const double rate = (qd_c(i) - last_(i)) / dt;
    if (std::abs(qd_c(i)) > lim.velocity(i) * slack) reflex_ |= kReflexVelocity;
    if (std::abs(rate) > lim.acceleration(i) * slack) reflex_ |= kReflexAcceleration;
    if (std::abs(rate - last_rate_(i)) / dt > lim.jerk(i) * slack) reflex_ |= kReflexJerk;
    const double q = q_cmd_(i) + qd_c(i) * dt;
    if (q < lim.lower(i) || q > lim.upper(i)) reflex_ |= kReflexPosition;
    last_rate_(i) = rate;
    q_cmd_(i) = q;
  }
  last_ = qd_c;
}

void ArmSim::step(const VecX* qd_c) {
  const int n = arm_.dof();
  const double dt = 1.0 / config_.rate;
  if (qd_c != nullptr && (qd_c->size() != n || !qd_c->allFinite())) {
    reflex_ |= kReflexBadCommand;
    qd_c = nullptr;
  }
  if (qd_c != nullptr) {
    check_command(*qd_c);
  } else {  // the last command held: the stream's velocity constant
    last_rate_.setZero();
    q_cmd_ += last_ * dt;
  }
  // The delay line: column head_ receives now; the one after it was received delay ago.
  const long slots = delay_ticks_ + 1;
  queue_.col(head_) = last_;
  const long used = (head_ + 1) % slots;
  head_ = used;
  // The reference: frozen by a reflex, else the filtered command in use.
  const double a = config_.filter_cutoff > 0.0 ? 2.0 * M_PI * config_.filter_cutoff * dt /
                                                     (2.0 * M_PI * config_.filter_cutoff * dt + 1.0)
                                               : 1.0;
  const VecX previous = qd_d_;
  if (reflex_ != kReflexNone) {
    qd_d_.setZero();
  } else {
    qd_d_ += a * (queue_.col(used) - qd_d_);
  }
  qdd_d_ = (qd_d_ - previous) / dt;

  // Linearly implicit Euler: the servo's stiff PD implicit, the rest (C qd, friction) explicit;
  // the servo's gravity compensation cancels G. With q+ = q + h qd+ and the reference at the
  // end of the substep, M (qd+ - qd) / h = K_p (q_d - q+) + K_d (qd_d - qd+) - C qd - tau_f:
  //   (M + h K_d + h^2 K_p) qd+ = M qd + h (K_p (q_d - q) + K_d qd_d - C qd - tau_f).
  // Stable for any gains; the coupling through M(q) and C is the arm's.
  const double h = dt / config_.substeps;
  if (blocked_) qd_.setZero();
  for (int s = 0; s < config_.substeps && !blocked_; ++s) {
    data_->q.data = q_;
    data_->qd.data = qd_;
    data_->dyn.JntToMass(data_->q, data_->M);
    data_->dyn.JntToCoriolis(data_->q, data_->qd, data_->tmp);
    arm_.chain().friction_torque(qd_, &tau_f_);
    ra_ = q_d_ + qd_d_ * (h * (s + 1));
    lhs_ = data_->M.data;
    lhs_.diagonal() += h * K_d_ + h * h * K_p_;
    rhs_ = data_->M.data * qd_ +
           h * (K_p_.cwiseProduct(ra_ - q_) + K_d_.cwiseProduct(qd_d_) - data_->tmp.data - tau_f_);
    qd_ = lhs_.ldlt().solve(rhs_);
    q_ += h * qd_;
  }
  q_d_ += qd_d_ * dt;
  tau_ = K_p_.cwiseProduct(q_d_ - q_) + K_d_.cwiseProduct(qd_d_ - qd_);
  t_ += dt;
  measure();
}

void ArmSim::recover() {
  reflex_ = kReflexNone;
  last_.setZero();
  last_rate_.setZero();
  queue_.setZero();
  qd_d_.setZero();
  q_cmd_ = q_d_;
}

}  // namespace dvf_rt
