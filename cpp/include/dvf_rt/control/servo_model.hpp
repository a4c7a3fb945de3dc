// The forecast's model of an arm's joint servo (docs/robot.md, "The forecast through the
// servo"): the servo a velocity command goes through before it moves the tool, as the dft
// forecast sees it. Every joint has the same decoupled servo (the simulated arm's,
// sim/arm_sim.hpp, or an identified one): the command waits `delay`, passes a first-order
// low-pass F(s) = 1 / (1 + s / w_c), and a position-and-velocity servo of natural frequency w
// and damping zeta tracks its integral, q = H(s) q_d with
//   H(s) = (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2) = 1 - s^2 / w^2 + O(s^3):
// at low frequency the tool overshoots the command by (W / w)^2 at frequency W, whatever zeta.
// With the Jacobian taken as constant over a few ticks, the tool's twist is the same filter of
// the commanded twist. The forecast uses it twice: the reference is forecast `delay` further
// (the commands waiting in the servo carry the pose there), and the reference's velocity is
// fed forward through the servo's inverse to second order,
//   1 / (F(s) H(s)) = 1 + s / w_c + s^2 / w^2 + O(s^3),
// so that the tool, not the command, moves with the reference. All zero: a perfect servo (the
// forecast as for the proxy).
#pragma once

#include <string>

namespace dvf_rt {

struct ServoModelConfig {
  double bandwidth = 0.0;      // [Hz] w / 2 pi, 0: infinite
  double delay = 0.0;          // [s] command to servo (the cycle: a whole number of ticks)
  double filter_cutoff = 0.0;  // [Hz] w_c / 2 pi of the command filter, 0: none
  // All zero: a perfect servo, no model.
  bool perfect() const { return bandwidth == 0.0 && delay == 0.0 && filter_cutoff == 0.0; }
};

// Throws std::invalid_argument "<where>.<field> ..." for a model that is not one.
void check_servo_model_config(const ServoModelConfig& config, const std::string& where);

// The inverse's coefficients: V_ff = V_d + lead_1 dV_d/dt + lead_2 d^2V_d/dt^2.
struct ServoLead {
  double lead_1 = 0.0;  // [s] 1 / w_c
  double lead_2 = 0.0;  // [s^2] 1 / w^2
  bool any() const { return lead_1 != 0.0 || lead_2 != 0.0; }
};
ServoLead servo_lead(const ServoModelConfig& config);

}  // namespace dvf_rt
