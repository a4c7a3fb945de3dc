// The DVF controller (paper eqs. 19-27, Table 2).
//
//   V^b = K_c C^b F^b + U,   U = Ad_{g^-1} V_d - K_p log(g_d^-1 g)        (eqs. 19, 23)
//   K_c = diag(c_r I3, c_p I3),   K_p = k_p diag(k_r I3, I3)
//
// All twists are body-frame (tool) velocities (omega, v); F^b = (m, f) is the manual wrench in
// the tool frame; V_d is the spatial reference velocity of eq. 12. Controller::update() is the
// real-time part: allocation-free, no exceptions, a status bit set instead.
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
  FeedForward feedforward = FeedForward::kDC;
  FeedbackLaw law = FeedbackLaw::kLogarithmic;
  double v_max = 0.0;        // [m/s] proxy linear speed limit, 0: none
  double w_max = 0.0;        // [rad/s] proxy angular speed limit, 0: none
  double a_max = 0.0;        // [m/s^2] proxy linear acceleration limit, 0: none
  double alpha_max = 0.0;    // [rad/s^2] proxy angular acceleration limit, 0: none
  double blend_time = 0.05;  // [s] bumpless transfer after a change of gains or modes
};

// What is wrong with a configuration, or nullptr when it is valid (no allocation).
const char* config_problem(const ControllerConfig& config);
// Throws std::invalid_argument "<where>: <problem>" for an invalid configuration.
void check_config(const ControllerConfig& config, const std::string& where);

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
Vec6 feedback_twist(FeedbackLaw law, double k_p, double k_r, const SE3& g, const SE3& g_d);

// Eqs. 19 and 23 without limits. `screws` are the allowable screws in the spatial frame (their
// compliances c_i included); C^b = Ad_{g^-1} C^s Ad_{g^-1}^T (eq. 18 corrected).
ControlTerms dvf_law(const ControllerConfig& config, const SE3& g, const SE3& g_d, const Vec6& V_d,
                     const ScrewSet& screws, const Vec6& F_b);

struct ControllerOutput {
  ControlTerms terms;
  Vec6 V_cmd = Vec6::Zero();  // body velocity to apply, after blending and limits
  uint32_t status = kOk;
};

// The law with what a real device needs: speed and acceleration limits that scale the whole
// twist (its screw axis is kept), and bumpless transfer: after configure(), the jump between
// the last command and the new law's output decays linearly over blend_time.
class Controller {
 public:
  explicit Controller(const ControllerConfig& config);  // throws on an invalid config
  // Run-time change; an invalid config is refused (returns false, the old one stays).
  bool configure(const ControllerConfig& config);
  ControllerOutput update(const SE3& g, const SE3& g_d, const Vec6& V_d, const ScrewSet& screws,
                          const Vec6& F_b, double dt);
  const ControllerConfig& config() const { return config_; }
  // Forget the last command (the next update has no acceleration limit and no blend).
  void reset();

 private:
  ControllerConfig config_;
  Vec6 V_prev_ = Vec6::Zero();
  bool has_prev_ = false;
  bool blend_pending_ = false;
  Vec6 blend_offset_ = Vec6::Zero();
  double blend_left_ = 0.0;
};

}  // namespace dvf_rt
