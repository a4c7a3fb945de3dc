// One control cycle of the DVF: reference on the constraint, then the controller. The
// simulator and the daemon both run this, so the same inputs and timing give the same outputs.
#pragma once

#include "dvf_rt/control/controller.hpp"
#include "dvf_rt/control/servo_model.hpp"
#include "dvf_rt/reference/source.hpp"

namespace dvf_rt {

struct StepTiming {
  double control_period = 0.005;  // [s] T: the command is held for T (sample-and-hold)
  double transport_delay = 0.0;   // [s] command to proxy
  ServoModelConfig servo;         // with an arm: its servo as dft sees it (perfect: all zero)
};

struct StepOutput {
  ControllerOutput law;  // the controller's output for this cycle
  Reference reference;   // at the instant the law was evaluated for
  double t_ref = 0.0;    // [s] that instant: t, or t + delay + servo delay + T/2 with DFT
};

// One control cycle. With feed-forward `dft` the reference is forecast to the instant the
// command acts on average, t + delay + T/2, and looked up at the proxy pose predicted there:
// its pose when the command starts to act (after the commands still in flight) moved by the
// command itself over T/2. That command depends on the lookup, so it is found by one
// fixed-point step: predicted with the command in effect, the law is evaluated there, and the
// lookup repeated at the pose its preview predicts. The forecast covers the environment's
// motion and the proxy's own (the drift ~ v^2 T / (2 r k_p) of a discrete proxy sliding along a
// curved surface, and the lag ~ a T^2 / 4 of a prediction with the previous command).
// With a servo model (control/servo_model.hpp) the instant is the servo's delay later, and the
// reference's velocity is fed forward through the servo's inverse, its time derivatives by
// central differences over T at the predicted pose (two more lookups).
// `none` and `dc` use the reference at t.
class DvfStep {
 public:
  // Throws for a bad timing or a config the period cannot run (config_problem with T).
  DvfStep(ReferenceSource& source, const ControllerConfig& config, const StepTiming& timing);
  // One control cycle at run-relative time t [s] on the proxy pose X_WT, the manual wrench in the
  // tool frame F_T and the command the proxy is executing, V_active.
  // The result lives in the step until its next call.
  const StepOutput& update(double t, const SE3& X_WT, const Vec6& F_T,
                           const Vec6& V_active) noexcept;
  // The same with the proxy's pose when the new command starts to act, `carried`, and the
  // command in effect then, V_in_effect (dft; ignored otherwise): the real-time cycle carries
  // the pose through the commands in flight (DelayLine::carry).
  const StepOutput& update_forecast(double t, const SE3& X_WT, const Vec6& F_T, const SE3& carried,
                                    const Vec6& V_in_effect) noexcept;
  // HOLD: the stop ramp over one period; the reference is not looked up (the last one kept).
  const StepOutput& stop() noexcept;
  // Run-time change, validated against the period; refused whole (false) when invalid.
  bool configure(const ControllerConfig& config) noexcept { return controller_.configure(config); }
  const Controller& controller() const { return controller_; }

 private:
  ReferenceSource& source_;
  Controller controller_;
  StepTiming timing_;
  ServoLead lead_;
  StepOutput out_;  // the last cycle's (its reference is what stop() keeps)
};

}  // namespace dvf_rt
