// The DVF controller (paper eqs. 19-27, Table 2).
//
//   V^b = K_c C^b F^b + U,   U = Ad_{g^-1} V_d - K_p log(g_d^-1 g)        (eqs. 19, 23)
//   K_c = diag(c_r I3, c_p I3),   K_p = k_p diag(k_r I3, I3)
//
// All twists are body-frame (tool) velocities (omega, v); F^b = (m, f) is the manual wrench in
// the tool frame; V_d is the spatial reference velocity of eq. 12. In code, with the frames in
// the names: g = X_WT (the tool T in the world W), g_d = X_WD (the reference D), V_d = V_WD,
// F^b = F_T. Controller::update() is the
// real-time part: allocation-free, noexcept, a status bit set instead. Its output invariant:
// the command is finite and within the speed and acceleration limits, always.
#pragma once

#include <cstdint>
#include <string>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/math/compliance.hpp"
#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// Values match controller_config_t in lcm_types/.
enum class FeedForward : int8_t { kNone = 0, kDC = 1, kDFT = 2 };
enum class FeedbackLaw : int8_t { kSeparate = 1, kDoubleGeodesic = 2, kLogarithmic = 3 };

struct ControllerConfig {
  double k_p = 10.0;  // [1/s] log-feedback gain
  double k_r = 1.0;   // [-] rotation-translation ratio
  double c_r = 0.1;   // [rad/(s N m)] rotational admittance gain
  double c_p = 0.1;   // [m/(s N)] translational admittance gain (100 mm/s per N)
  FeedForward feedforward = FeedForward::kDFT;
  FeedbackLaw law = FeedbackLaw::kLogarithmic;
  // Safe defaults: limits on, wide enough for the paper's experiments (the 40 rad/s sphere
  // moves its surface at up to dr w = 0.2 m/s and dr w^2 = 8 m/s^2). 0 disables a limit.
  double v_max = 0.5;        // [m/s] proxy linear speed limit
  double w_max = 10.0;       // [rad/s] proxy angular speed limit
  double a_max = 20.0;       // [m/s^2] proxy linear acceleration limit
  double alpha_max = 400.0;  // [rad/s^2] proxy angular acceleration limit
  double blend_time = 0.05;  // [s] bumpless transfer after a change of gains or modes
};

// Names of the modes, as the bindings, the configuration files and the LCM messages spell them.
const char* feedforward_name(FeedForward mode);
const char* law_name(FeedbackLaw law);
// The mode named `name`; false when there is none.
bool parse_feedforward(const std::string& name, FeedForward* mode);
bool parse_law(const std::string& name, FeedbackLaw* law);

// What is wrong with a configuration, or nullptr when it is valid (no allocation). Given the
// control period T > 0 it also requires k_p max(k_r, 1) T < 2: below that the discrete loop
// x_{k+1} = (1 - k T) x_k of eq. 24 under sample-and-hold contracts, beyond it it diverges.
const char* config_problem(const ControllerConfig& config, double period = 0.0) noexcept;
// Throws std::invalid_argument "<where>: <problem>" for an invalid configuration.
void check_config(const ControllerConfig& config, const std::string& where, double period = 0.0);

// Whether V is finite, within the speed limits, and V - V_prev within the acceleration limits
// over dt (relative tolerance 1e-9).
bool within_limits(const ControllerConfig& config, const Vec6& V, const Vec6& V_prev,
                   double dt) noexcept;
// The stop ramp: V_prev brought toward zero by at most the acceleration limits over dt, the
// screw axis kept; zero when no acceleration limit is set.
Vec6 stop_ramp(const ControllerConfig& config, const Vec6& V_prev, double dt) noexcept;

// The terms of one evaluation of the law, before limits.
struct ControlTerms {
  Vec6 V_adm = Vec6::Zero();  // K_c C^b F^b, eq. 19
  Vec6 V_fb = Vec6::Zero();   // feedback, eq. 23 or Table 2
  Vec6 V_ff = Vec6::Zero();   // Ad_{g^-1} V_d when feed-forward is on, eq. 23
  Vec6 log_e = Vec6::Zero();  // log(g_d^-1 g) = (psi, q), eq. 20
  double e_p = 0.0;           // |p - p_d|, eq. 30
  double e_r = 0.0;           // |psi|, eq. 30
};

// Feedback of Table 2 with k_w = k_p k_r, k_v = k_p, on (psi, p - p_d) (separate),
// (psi, R^T (p - p_d)) (double-geodesic) or (psi, q) = log(e) (logarithmic, eq. 23).
// Throws std::invalid_argument unless k_p and k_r are finite and > 0.
Vec6 feedback_twist(FeedbackLaw law, double k_p, double k_r, const SE3& X_WT, const SE3& X_WD);

// Eqs. 19 and 23 without limits, into `out`. `screws` are the allowable screws in the spatial
// frame (their compliances c_i included); C^b = Ad_{g^-1} C^s Ad_{g^-1}^T (eq. 18 corrected).
void dvf_law(const ControllerConfig& config, const SE3& X_WT, const SE3& X_WD, const Vec6& V_WD,
             const ScrewSet& screws, const Vec6& F_T, ControlTerms& out) noexcept;

struct ControllerOutput {
  ControlTerms terms;
  Vec6 V_cmd = Vec6::Zero();  // body velocity to apply, after blending and limits
  uint32_t status = kOk;
};

// The law with what a real device needs: speed and acceleration limits that scale the whole
// twist (its screw axis is kept), and bumpless transfer: after configure(), the jump between
// the last command and the new law's output decays linearly over blend_time. The controller
// starts at rest: its first command is acceleration-limited from zero.
class Controller {
 public:
  // Throws on an invalid config; with period T > 0 the gains must satisfy k_p max(k_r, 1) T < 2.
  explicit Controller(const ControllerConfig& config, double period = 0.0);
  // Run-time change; an invalid config is refused whole (returns false, the old one stays).
  bool configure(const ControllerConfig& config) noexcept;
  // One evaluation over the period dt, written whole into `out` (the caller's block: nothing is
  // copied). A non-finite or non-positive dt repeats the last command (kBadTiming); a
  // non-finite law output or one the limits cannot tame gives the stop ramp (kUnsafeCommand)
  // with every term zeroed.
  void update(const SE3& X_WT, const SE3& X_WD, const Vec6& V_WD, const ScrewSet& screws,
              const Vec6& F_T, double dt, ControllerOutput& out) noexcept;
  // HOLD: the stop ramp from the last command over dt (kHold); no law is evaluated.
  void stop(double dt, ControllerOutput& out) noexcept;
  // The command update() would hand out for these terms (blend and limits), changing nothing:
  // the forecast's guess of the command about to be issued. The last command for bad input.
  Vec6 preview(const ControlTerms& terms, double dt) const noexcept;
  const ControllerConfig& config() const { return config_; }
  const Vec6& last_command() const { return V_prev_; }
  // The last command becomes V (at rest by default); any blend in progress is dropped.
  void reset(const Vec6& V = Vec6::Zero()) noexcept;

 private:
  // Checks V against every limit (the stop ramp if it fails) and makes it out's command.
  void finish(ControllerOutput& out, Vec6 V, double dt) noexcept;
  // V within the speed limits, then within the acceleration limits from the last command
  // (the screw axis kept); `status` gains the flags of the limits that bind.
  Vec6 limited(Vec6 V, double dt, uint32_t* status) const noexcept;

  ControllerConfig config_;
  double period_;
  Vec6 V_prev_ = Vec6::Zero();
  bool blend_pending_ = false;
  Vec6 blend_offset_ = Vec6::Zero();
  double blend_left_ = 0.0;
};

}  // namespace dvf_rt
