// A simulated arm to test the fixture against, behind a joint velocity interface like a real
// arm's (libfranka's, which drake-franka-driver serves): the arm model's own rigid-body
// dynamics (M qdd + C qd + G + tau_f = tau, M and C from KDL) under a decentralised joint
// servo, integrated linearly implicitly (stable for any gains). Each period the servo takes the
// velocity command received `delay` earlier, low-pass filtered, integrates it into a position
// reference and tracks both:
//   tau = G(q) + K_p (q_d - q) + K_d (qd_d - qd),
// K_p = M_ii(q0) w^2 and K_d = 2 zeta w M_ii(q0) per joint (w = 2 pi bandwidth), so each joint
// alone is a second-order servo of that bandwidth, the arm's inertial coupling left in. The
// command stream is checked as a maker's driver checks it (libfranka's limit reflexes): a
// command past a joint's velocity, acceleration or jerk limit, or a reference past its
// position limit, stops the arm (a reflex: the reference freezes, the servo brings the joints
// to rest) until recover(). Not for the real-time loop: it is the arm's side of the wire.
#pragma once

#include <cstdint>

#include "dvf_rt/arm/arm_model.hpp"

namespace dvf_rt {

struct ArmServoConfig {
  double rate = 1000.0;  // [Hz] commands in, states out (a 1 kHz interface, as the Panda's)
  int substeps = 4;      // [-] integration steps per period
  // An assumption of the order of a collaborative arm's joint servo, not a maker's figure.
  double bandwidth = 20.0;     // [Hz] each joint's natural frequency alone, at q0
  double damping_ratio = 1.0;  // [-]
  double delay = 0.001;        // [s] from a command's arrival to its use, whole periods
  // First-order low-pass on the command (libfranka's optional lowpassFilter), 0: none.
  double filter_cutoff = 0.0;  // [Hz]
  double quantization = 0.0;   // [rad] encoder step of the measured joints, 0: exact
};

// Throws std::invalid_argument naming the bad field.
void check_arm_servo_config(const ArmServoConfig& config);

// Why the arm stopped (bits): the command stream past a limit, as the driver saw it.
enum ArmReflex : uint32_t {
  kReflexNone = 0,
  kReflexPosition = 1u << 0,      // the integrated command left [lower, upper]
  kReflexVelocity = 1u << 1,      // |qd_c| > velocity limit
  kReflexAcceleration = 1u << 2,  // |d qd_c / dt| > acceleration limit
  kReflexJerk = 1u << 3,          // |d^2 qd_c / dt^2| > jerk limit
  kReflexBadCommand = 1u << 4,    // non-finite or of the wrong size
  kReflexUserStop = 1u << 5,      // its user stop pressed (stop_by_user)
};

class ArmSim {
 public:
  // Throws std::invalid_argument for a bad configuration or q0 (dof values within the limits).
  ArmSim(const ArmModel& arm, const ArmServoConfig& config, const VecX& q0);

  // One period: `qd_c` [rad/s] is the command that arrived this period (it acts `delay` later);
  // nullptr: none arrived, the last one is held (as a driver holds its last command).
  void step(const VecX* qd_c);

  double time() const { return t_; }  // [s] since the start
  const VecX& q() const { return q_; }
  const VecX& qd() const { return qd_; }
  // The encoders' q (quantised) and the arm's qd, as the driver reports them.
  const VecX& measured_position() const { return q_meas_; }
  const VecX& q_desired() const { return q_d_; }      // [rad] the servo's reference
  const VecX& qd_desired() const { return qd_d_; }    // [rad/s] the filtered command in use
  const VecX& qdd_desired() const { return qdd_d_; }  // [rad/s^2] its rate
  const VecX& torque() const { return tau_; }         // [N m] the servo's, gravity excluded
  uint32_t reflex() const { return reflex_; }         // ArmReflex bits, 0 while moving
  // The driver's error recovery: the reflex cleared, the command history reset to rest.
  void recover();
  // The user stop pressed: the arm stops as for a reflex, until recover().
  void stop_by_user() { reflex_ |= kReflexUserStop; }
  // A fault to test against: blocked (an obstacle), the joints stay where they are, at rest,
  // while the servo's reference goes on with the commands.
  void set_blocked(bool blocked) { blocked_ = blocked; }
  bool blocked() const { return blocked_; }
  const ArmModel& arm() const { return arm_; }
  const ArmServoConfig& config() const { return config_; }

 private:
  void check_command(const VecX& qd_c);
  void measure();  // q_meas_: the encoders' reading of q_

  const ArmModel& arm_;
  ArmServoConfig config_;
  DeviceDataPtr data_;
  double t_ = 0.0;
  long delay_ticks_;
  VecX q_, qd_, q_meas_, q_d_, qd_d_, qdd_d_, tau_, K_p_, K_d_;
  VecX last_, last_rate_, q_cmd_;  // the received stream: command, its rate, its integral
  Eigen::MatrixXd queue_;          // the commands in flight, one column per period of delay
  long head_ = 0;
  uint32_t reflex_ = kReflexNone;
  bool blocked_ = false;
  VecX ra_, rhs_, tau_f_;
  Eigen::MatrixXd lhs_;
};

}  // namespace dvf_rt
