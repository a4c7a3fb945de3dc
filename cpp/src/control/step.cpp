#include "dvf_rt/control/step.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dvf_rt {

DvfStep::DvfStep(ReferenceSource& source, const ControllerConfig& config, const StepTiming& timing)
    : source_(source),
      controller_(config, timing.control_period),
      timing_(timing),
      lead_(servo_lead(timing.servo)) {
  if (!(std::isfinite(timing.control_period) && timing.control_period > 0.0)) {
    throw std::invalid_argument("DvfStep: control_period must be > 0, got " +
                                std::to_string(timing.control_period));
  }
  if (!(std::isfinite(timing.transport_delay) && timing.transport_delay >= 0.0)) {
    throw std::invalid_argument("DvfStep: transport_delay must be >= 0, got " +
                                std::to_string(timing.transport_delay));
  }
  check_servo_model_config(timing.servo, "DvfStep: servo");
}

const StepOutput& DvfStep::update(double t, const SE3& X_WT, const Vec6& F_T,
                                  const Vec6& V_active) noexcept {
  // The pose carried over the delay (none without one: X_WT itself, exactly).
  const bool carry =
      timing_.transport_delay > 0.0 && controller_.config().feedforward == FeedForward::kDFT;
  return update_forecast(
      t, X_WT, F_T, carry ? X_WT * se3_exp(timing_.transport_delay * V_active) : X_WT, V_active);
}

const StepOutput& DvfStep::update_forecast(double t, const SE3& X_WT, const Vec6& F_T,
                                           const SE3& carried, const Vec6& V_in_effect) noexcept {
  const double T = timing_.control_period;
  const bool dft = controller_.config().feedforward == FeedForward::kDFT;
  out_.t_ref = dft ? t + timing_.transport_delay + timing_.servo.delay + 0.5 * T : t;
  SE3 X_WT_at = X_WT;
  if (dft) {
    // One fixed-point step on the pose at t_ref: predicted with the command in effect, then
    // with the preview of the command the law gives there.
    X_WT_at = carried * se3_exp((0.5 * T) * V_in_effect);
    const Reference& guess = source_.reference(X_WT_at, out_.t_ref);
    if (F_T.allFinite()) {
      dvf_law(controller_.config(), X_WT_at, guess.g_d, guess.V_d, guess.screws, F_T,
              out_.law.terms);
      X_WT_at = carried * se3_exp((0.5 * T) * controller_.preview(out_.law.terms, T));
    }
  }
  // With a servo model: V_d fed forward through the servo's inverse (control/servo_model.hpp),
  // its derivatives by central differences at the same pose.
  const bool lead = dft && lead_.any();
  Vec6 before = Vec6::Zero(), after = Vec6::Zero();
  if (lead) {
    before = source_.reference(X_WT_at, out_.t_ref - T).V_d;
    after = source_.reference(X_WT_at, out_.t_ref + T).V_d;
  }
  const Reference& r = source_.reference(X_WT_at, out_.t_ref);
  Vec6 V_ff = r.V_d;
  if (lead) {
    V_ff += (lead_.lead_1 / (2.0 * T)) * (after - before) +
            (lead_.lead_2 / (T * T)) * (after - 2.0 * r.V_d + before);
  }
  controller_.update(X_WT_at, r.g_d, V_ff, r.screws, F_T, T, out_.law);
  out_.law.status |= r.status;
  out_.reference = r;
  return out_;
}

const StepOutput& DvfStep::stop() noexcept {
  out_.t_ref = 0.0;
  controller_.stop(timing_.control_period, out_.law);
  return out_;
}

}  // namespace dvf_rt
