// The surgeon's wrench from the device's joints (paper eq. 29):
//
//   J^T(q) F^s = M(q) qdd + C(q, qd) qd (+ joint friction),   F^b = Ad*_g F^s
//
// with gravity removed (the device compensates it) and the standard M qdd + C qd + G = tau,
// tau = J^T F convention (MATH.md). J is the spatial Jacobian with rotation first, so
// V^s = J qd and F^s = (m, f) is the wrench about the base origin in base axes.
#pragma once

#include <cstdint>
#include <string>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

// How the joint torque of the hand is found from the joints.
//   sg:       eq. 29, tau = M qdd + C qd, with qd and qdd from a Savitzky-Golay filter on the
//             down-sampled joints (linear phase, a constant delay of 100 ms by default);
//   observer: the generalized-momentum disturbance observer (De Luca and Mattone; Haddadin,
//             De Luca and Albu-Schaeffer, T-RO 2017) at the full sample rate: with p = M qd,
//             m = p - p(0) - int (C^T qd - tau_f) dt is the integral of the external torque,
//             and the residual r, the derivative of m through K^2 s / (s + K)^2, follows it
//             through K^2 / (s + K)^2 (second order: the momentum's noise is rolled off; group
//             delay 2 / K), from joint positions and velocities only (no qdd).
//             p and C^T qd by one recursive pass over the chain (device_momentum, exact).
//             qd comes from a short Savitzky-Golay filter;
//             the joint friction's velocity from adaptive windowing on the raw encoders (below).
enum class EstimatorMode : int8_t { kSavitzkyGolay = 0, kObserver = 1 };
const char* estimator_mode_name(EstimatorMode mode);
bool parse_estimator_mode(const std::string& name, EstimatorMode* mode);

struct EstimatorConfig {
  EstimatorMode mode = EstimatorMode::kSavitzkyGolay;
  double sample_rate = 1000.0;  // [Hz] joint samples pushed (the Omni's servo loop)
  int downsample = 5;           // [-] keep every n-th sample (the paper: 200 Hz)
  // Savitzky-Golay filter on the down-sampled joints: a polynomial of `order` fitted by least
  // squares to the last `window` samples (odd) gives q, qd and qdd at the window's centre.
  // Linear phase: every frequency is delayed by exactly (window - 1) / 2 samples of
  // downsample / sample_rate (100 ms for the defaults); its response is flat well past the
  // hand's few hertz, and it differentiates a polynomial of `order` exactly.
  int window = 41;
  int order = 4;
  // The least squares run on the dimensionless J' = diag(I, I / L) J (rad and m mixed
  // otherwise): in its singular values a normal pose of the Omni is ~0.2-0.3, one within
  // 0.1 rad of the wrist or elbow singularity < 0.15.
  double length_scale = 0.1;         // [m] L
  double damping = 0.05;             // [-] largest damping lambda
  double singular_threshold = 0.05;  // [-] sigma_min of J' below which lambda > 0 (flagged)
  bool compensate_friction = true;   // add the model's joint friction to eq. 29
  double max_gap = 0.02;             // [s] samples further apart than this are a gap
  // A sample whose joints moved faster than this multiple of the URDF velocity limits since
  // the last accepted one is an encoder glitch: rejected (a gap longer than max_gap restarts
  // the filter from whatever the encoders then read, so a real re-zeroing is taken).
  double max_speed_factor = 5.0;  // [-]
  double decay_time = 0.02;       // [s] time constant of the estimate's decay in a gap
  // observer: the gain K (group delay 2 / K) and the window of the order-2
  // Savitzky-Golay filter for q and qd at the full rate (delay (window - 1) / 2 samples).
  double observer_gain = 300.0;  // [1/s]
  int velocity_window = 21;      // [-] odd
  // observer: the joint velocity in the friction model by first-order adaptive windowing
  // (Janabi-Sharifi, Hayward and Chen, IEEE T-CST 2000) on the raw joints: the slope of the
  // longest window, up to friction_window samples, whose end-fit line passes within
  // encoder_step of every sample in it. A joint crawling inside the Coulomb band moves a few
  // encoder steps in a window the short filter cannot see past; a fast one gets a short
  // window. 0: the filter's qd.
  int friction_window = 60;    // [-] samples
  double encoder_step = 1e-4;  // [rad] the encoders' resolution
};

// Throws std::invalid_argument "<where>: ..." for a bad configuration.
void check_estimator_config(const EstimatorConfig& config, const std::string& where);

struct WrenchEstimate {
  double t = 0.0;  // [s] time the estimate refers to: last sample - delay()
  // Frames: B the device base, S the stylus.
  Vec6 F_B = Vec6::Zero();  // [N m, N] manual wrench about the base origin, base axes (F^s)
  Vec6 F_S = Vec6::Zero();  // [N m, N] the same in the stylus frame, Ad*_{X_BS} F_B (F^b)
  SE3 X_BS;                 // stylus pose in the base frame (filtered joints)
  uint32_t status = kOk;    // kSingular, kGap, kStale, kRejectedSample (this sample)
};

struct EstimatorCounters {
  long accepted = 0, non_finite = 0, backwards = 0, out_of_limits = 0, jumps = 0, gaps = 0;
};

// First-order adaptive windowing (Janabi-Sharifi, Hayward and Chen 2000): the longest window
// m in [1, windows] whose end-fit line from y_m to y_0 passes within `band` of every sample
// between them, y_i the sample i back from y[newest] in a ring of `rows` (windows < rows).
// The slope is then (y_0 - y_m) / m per sample.
int adaptive_window(const double* y, int rows, int newest, int windows, double band) noexcept;

class WrenchEstimator {
 public:
  WrenchEstimator(const DeviceModel& model, const EstimatorConfig& config);  // throws
  // One joint sample (n = dof values) at time t [s]. A non-finite sample, a time that does not
  // advance, angles outside the joint limits, or a jump past max_speed_factor times the
  // velocity limits are rejected (counted, flagged kRejectedSample, ignored).
  // After a gap longer than max_gap the filter restarts from the new sample.
  uint32_t push(double t, const double* q) noexcept;
  // The latest estimate as seen at time t: past max_gap since the last accepted sample it
  // decays as exp(-(t - t_last - max_gap) / decay_time) and is flagged kStale; it is zero and
  // kStale too until the filter's window has filled (at the start and after a gap). A
  // non-finite t gives zero, flagged kStale | kBadInput.
  WrenchEstimate estimate(double t) const noexcept;
  const EstimatorCounters& counters() const { return counters_; }
  const EstimatorConfig& config() const { return config_; }
  // The estimate's delay [s]: sg, the filter's; observer, the velocity filter's plus 2 / K
  // (its group delay at low frequency; the friction term's adaptive window adds up to half
  // its length for a joint that crawls).
  double delay() const;

 private:
  void update_estimate() noexcept;
  // tau_ext by the momentum observer at the filtered q_f_, qd_f_ (observer mode).
  void observe() noexcept;
  // qd_fric_ by adaptive windowing on the raw samples in ring_ (observer mode).
  void friction_velocity() noexcept;
  // J^T F = tau_ by damped least squares with J_ at the stylus pose g, then Ad* (eq. 29),
  // into last_.
  void solve_wrench(const SE3& g) noexcept;

  const DeviceModel& model_;
  EstimatorConfig config_;
  DeviceDataPtr data_;
  VecX c0_, c1_, c2_;  // filter rows for q, qd, qdd (oldest first)
  // The last down-sampled samples: `window` of them, or for the observer (every sample) also
  // the adaptive window's friction_window + 1, whichever is more.
  Eigen::Matrix<double, Eigen::Dynamic, 6> ring_;
  int head_ = 0, filled_ = 0;  // next row to write, rows written
  int downsample_, window_;    // of the filter in use (observer: 1 and velocity_window)
  VecX q_last_, q_f_, qd_f_, qdd_f_, tau_, tau_f_;
  // Momentum observer state and buffers (sized once).
  bool observer_started_ = false;
  VecX p0_, integral_, residual_, m_filtered_, p_, beta_;
  Mat6X J_;
  SE3 X_BS_;      // observer: the stylus pose of the momentum pass
  VecX qd_fric_;  // the friction's velocity
  bool started_ = false;
  double t_last_ = 0.0;
  bool jump_pending_ = false;  // a jump was rejected since the last accepted sample
  double t_jump_ = 0.0;        // [s] its time
  long count_ = 0;
  uint32_t status_ = kOk;
  WrenchEstimate last_;
  EstimatorCounters counters_;
};

}  // namespace dvf_rt
