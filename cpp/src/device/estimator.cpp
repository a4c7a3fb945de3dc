#include "dvf_rt/device/estimator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "device_data.hpp"

namespace dvf_rt {

// ---- Estimator ----------------------------------------------------------------------------

const char* estimator_mode_name(EstimatorMode mode) {
  return mode == EstimatorMode::kObserver ? "observer" : "sg";
}

bool parse_estimator_mode(const std::string& name, EstimatorMode* mode) {
  if (name == "sg")
    *mode = EstimatorMode::kSavitzkyGolay;
  else if (name == "observer")
    *mode = EstimatorMode::kObserver;
  else
    return false;
  return true;
}

void check_estimator_config(const EstimatorConfig& c, const std::string& where) {
  const auto require = [&](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(where + ": " + what);
  };
  require(std::isfinite(c.sample_rate) && c.sample_rate > 0.0, "sample_rate must be > 0 [Hz]");
  require(c.downsample >= 1, "downsample must be >= 1");
  require(c.order >= 2, "order must be >= 2 (qdd needs a quadratic at least)");
  require(c.window % 2 == 1 && c.window >= c.order + 2,
          "window must be odd and at least order + 2 samples");
  require(std::isfinite(c.damping) && c.damping >= 0.0, "damping must be >= 0");
  require(std::isfinite(c.length_scale) && c.length_scale > 0.0, "length_scale must be > 0 [m]");
  require(std::isfinite(c.singular_threshold) && c.singular_threshold > 0.0,
          "singular_threshold must be > 0");
  require(std::isfinite(c.max_gap) && c.max_gap > 0.0, "max_gap must be > 0 [s]");
  require(std::isfinite(c.decay_time) && c.decay_time > 0.0, "decay_time must be > 0 [s]");
  require(std::isfinite(c.max_speed_factor) && c.max_speed_factor >= 1.0,
          "max_speed_factor must be >= 1");
  require(c.mode == EstimatorMode::kSavitzkyGolay || c.mode == EstimatorMode::kObserver,
          "mode must be sg or observer");
  require(std::isfinite(c.observer_gain) && c.observer_gain > 0.0 &&
              c.observer_gain < 0.5 * c.sample_rate,
          "observer_gain must be > 0 and < sample_rate / 2 [1/s] (the discrete observer)");
  require(c.velocity_window % 2 == 1 && c.velocity_window >= 5,
          "velocity_window must be odd and at least 5 samples");
  require(c.friction_window >= 0 && c.friction_window <= 1000,
          "friction_window must be 0 (off) to 1000 samples");
  require(std::isfinite(c.encoder_step) && c.encoder_step > 0.0, "encoder_step must be > 0 [rad]");
}

WrenchEstimator::WrenchEstimator(const DeviceModel& model, const EstimatorConfig& config)
    : model_(model),
      config_(config),
      data_(make_device_data(model)),
      downsample_(config.mode == EstimatorMode::kObserver ? 1 : config.downsample),
      window_(config.mode == EstimatorMode::kObserver ? config.velocity_window : config.window),
      q_last_(model.dof()),
      q_f_(model.dof()),
      qd_f_(model.dof()),
      qdd_f_(model.dof()),
      tau_(model.dof()),
      tau_f_(model.dof()),
      p0_(VecX::Zero(model.dof())),
      integral_(VecX::Zero(model.dof())),
      residual_(VecX::Zero(model.dof())),
      m_filtered_(VecX::Zero(model.dof())),
      p_(VecX::Zero(model.dof())),
      beta_(VecX::Zero(model.dof())),
      J_(6, model.dof()),
      qd_fric_(VecX::Zero(model.dof())) {
  check_estimator_config(config, "WrenchEstimator");
  if (model.dof() != 6) {
    throw std::invalid_argument("WrenchEstimator: the device has " + std::to_string(model.dof()) +
                                " joints; the wrench estimate needs 6 (J^T F = tau is square)");
  }
  // Savitzky-Golay rows: with A_kj = tau_k^j at tau_k = (k - h) dt, the least-squares
  // polynomial's value and derivatives at the centre are the rows of (A^T A)^-1 A^T.
  const int N = window_;
  const int h = (N - 1) / 2;
  const int order = config.mode == EstimatorMode::kObserver ? 2 : config.order;
  const double dt = downsample_ / config.sample_rate;
  Eigen::MatrixXd A(N, order + 1);
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j <= order; ++j) A(k, j) = std::pow((k - h) * dt, j);
  }
  const Eigen::MatrixXd P = A.completeOrthogonalDecomposition().pseudoInverse();
  c0_ = P.row(0).transpose();
  c1_ = P.row(1).transpose();
  c2_ = 2.0 * P.row(2).transpose();
  // observer: the ring also holds the adaptive window's friction_window + 1 raw samples
  const bool observer = config.mode == EstimatorMode::kObserver;
  ring_.setZero(observer ? std::max(N, config.friction_window + 1) : N, 6);
}

double WrenchEstimator::delay() const {
  const double filter = 0.5 * (window_ - 1) * downsample_ / config_.sample_rate;
  return config_.mode == EstimatorMode::kObserver ? filter + 2.0 / config_.observer_gain : filter;
}

uint32_t WrenchEstimator::push(double t, const double* q) noexcept {
  const int n = model_.dof();
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(q[i])) {
      ++counters_.non_finite;
      return kRejectedSample;
    }
  }
  if (!std::isfinite(t) || (started_ && t <= t_last_)) {
    ++counters_.backwards;
    return kRejectedSample;
  }
  if (!model_.within_limits(q)) {
    ++counters_.out_of_limits;
    return kRejectedSample;
  }
  const bool gap = started_ && t - t_last_ > config_.max_gap;
  if (started_ && !gap) {
    // After a rejected jump the allowed travel stays what it was at the jump: a lone glitch is
    // skipped, a lasting offset is refused until the gap restarts the filter.
    const double elapsed = (jump_pending_ ? t_jump_ : t) - t_last_;
    const double span = config_.max_speed_factor * elapsed;
    for (int i = 0; i < n; ++i) {
      if (std::abs(q[i] - q_last_(i)) > span * model_.velocity_limit()(i)) {
        ++counters_.jumps;
        if (!jump_pending_) t_jump_ = t;
        jump_pending_ = true;
        return kRejectedSample;
      }
    }
  }
  jump_pending_ = false;
  uint32_t flags = kOk;
  if (gap) {
    ++counters_.gaps;
    started_ = false;
    flags |= kGap;
  }
  t_last_ = t;
  for (int i = 0; i < n; ++i) q_last_(i) = q[i];
  ++counters_.accepted;
  if (!started_) {
    started_ = true;
    observer_started_ = false;
    count_ = 0;
    filled_ = 0;
    head_ = 0;
  } else if (++count_ % downsample_ != 0) {
    return flags;
  }
  ring_.row(head_) = Eigen::Map<const Eigen::Matrix<double, 1, 6>>(q);
  const int rows = static_cast<int>(ring_.rows());
  head_ = (head_ + 1) % rows;
  filled_ = std::min(filled_ + 1, rows);
  status_ = flags;
  if (filled_ < window_) return flags | kStale;
  update_estimate();
  return last_.status;
}

void WrenchEstimator::update_estimate() noexcept {
  q_f_.setZero();
  qd_f_.setZero();
  qdd_f_.setZero();
  const bool sg = config_.mode == EstimatorMode::kSavitzkyGolay;
  const int rows = static_cast<int>(ring_.rows());
  for (int k = 0; k < window_; ++k) {  // the newest window_ samples, oldest first
    const auto row = ring_.row((head_ - window_ + k + rows) % rows);
    q_f_ += c0_(k) * row.transpose();
    qd_f_ += c1_(k) * row.transpose();
    if (sg) qdd_f_ += c2_(k) * row.transpose();
  }
  if (!sg) {
    observe();
    solve_wrench(X_BS_);
    return;
  }
  // eq. 29 right-hand side: M qdd + C qd (inverse dynamics without gravity) + joint friction.
  data_->q.data = q_f_;
  data_->qd.data = qd_f_;
  data_->qdd.data = qdd_f_;
  for (auto& w : data_->f_ext) w = KDL::Wrench::Zero();
  data_->id_no_gravity.CartToJnt(data_->q, data_->qd, data_->qdd, data_->f_ext, data_->tau);
  tau_ = data_->tau.data;
  if (config_.compensate_friction) {
    model_.friction_torque(qd_f_, &tau_f_);
    tau_ += tau_f_;
  }
  solve_wrench(device_jacobian(model_, *data_, q_f_, &J_));
}

void WrenchEstimator::observe() noexcept {
  // The device compensates gravity (tau_m = G), so M qdd + C qd + tau_f = tau_ext and
  // pdot = Mdot qd + M qdd = C^T qd - tau_f + tau_ext with p = M qd.
  const double dt = 1.0 / config_.sample_rate;
  // p = M qd and beta = C^T qd - tau_f, C^T qd exact from the same recursive pass as p.
  device_momentum(model_, *data_, q_f_, qd_f_, &p_, &beta_, &J_, &X_BS_);  // and J, X_BS
  if (config_.compensate_friction) {
    friction_velocity();
    model_.friction_torque(qd_fric_, &tau_f_);
    beta_ -= tau_f_;
  }
  // m = p - p(0) - int beta dt is int tau_ext dt (plus the noise of p). Its derivative through
  // K^2 s / (s + K)^2 is the residual r = K^2 / (s + K)^2 tau_ext: a second-order observer,
  // whose response to the momentum's noise falls off at high frequency (a first-order one
  // passes it with gain K), group delay 2 / K. States: x1 follows m, x2 = r its derivative.
  const double K = config_.observer_gain;
  if (!observer_started_) {  // the residual starts at zero with the momentum of now
    observer_started_ = true;
    p0_ = p_;
    integral_.setZero();
    residual_.setZero();
    m_filtered_.setZero();
  } else {
    integral_ += dt * beta_;
    residual_ += dt * (K * K * (p_ - p0_ - integral_ - m_filtered_) - 2.0 * K * residual_);
    m_filtered_ += dt * residual_;
  }
  tau_ = residual_;
}

void WrenchEstimator::friction_velocity() noexcept {
  const int windows = std::min(filled_, config_.friction_window + 1) - 1;
  if (config_.friction_window == 0 || windows < 1) {
    qd_fric_ = qd_f_;
    return;
  }
  const int rows = static_cast<int>(ring_.rows());
  const int newest = (head_ - 1 + rows) % rows;
  for (int j = 0; j < model_.dof(); ++j) {
    const double* y = ring_.col(j).data();
    const int m = adaptive_window(y, rows, newest, windows, config_.encoder_step);
    const double y_m = y[newest - m < 0 ? newest - m + rows : newest - m];
    qd_fric_(j) = (y[newest] - y_m) / m * config_.sample_rate;
  }
}

int adaptive_window(const double* y, int rows, int newest, int windows, double band) noexcept {
  // With y_i the sample i back, the window m fits when |y_i - (y_0 - s i)| <= band for every
  // 0 < i < m, s = (y_0 - y_m) / m: s in [(y_0 - y_i - band) / i, (y_0 - y_i + band) / i], so
  // it fits when s lies in the intersection over i < m, kept as it grows: O(m), not O(m^2).
  // A residual of exactly one band (quantized samples have many) counts as within: the band
  // is widened by 1e-9 of itself, so rounding does not decide the ties.
  const auto at = [&](int i) { return y[newest - i < 0 ? newest - i + rows : newest - i]; };
  const double d = band * (1.0 + 1e-9);
  const double y0 = at(0);
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  int best = 1;
  for (int m = 2; m <= windows; ++m) {
    const double i = m - 1, y_i = at(m - 1);
    lo = std::max(lo, (y0 - y_i - d) / i);
    hi = std::min(hi, (y0 - y_i + d) / i);
    const double s = (y0 - at(m)) / m;
    if (s < lo || s > hi) break;
    best = m;
  }
  return best;
}

void WrenchEstimator::solve_wrench(const SE3& g) noexcept {
#ifdef DVF_RT_INJECT_ALLOCATION
  // Only in dvf-rt-rtcheck-faulty: the hidden temporary the allocation check must catch.
  const VecX hidden = q_f_ + qd_f_;
  tau_(0) += 0.0 * hidden(0);
#endif
  // J^T F = tau by damped least squares on J' = D J, D = diag(I, I / L), F' = D^-1 F:
  // F' = (J' J'^T + l^2 I)^-1 J' tau (with J' = U S V^T that is U S/(S^2 + l^2) V^T tau), with
  // l^2 = l_max^2 (1 - (s_min / eps)^2) below the threshold eps (Nakamura and Hanafusa), and
  // F = D F'. s_min^2 is the smallest eigenvalue of A = J' J'^T, so s_min >= eps exactly when
  // A - eps^2 I is positive definite: one Cholesky decides it, and only a singular pose pays
  // for the eigenvalue that sets l.
  Mat6 J6 = J_;
  J6.bottomRows<3>() /= config_.length_scale;
  Mat6 A = J6 * J6.transpose();
  const double eps = config_.singular_threshold;
  uint32_t status = status_;
  Mat6 shifted = A;
  shifted.diagonal().array() -= eps * eps;
  if (Eigen::LLT<Mat6>(shifted).info() != Eigen::Success) {
    const Eigen::SelfAdjointEigenSolver<Mat6> eigen(A, Eigen::EigenvaluesOnly);
    const double s_min = std::sqrt(std::max(0.0, eigen.eigenvalues()(0)));
    const double r = std::min(1.0, s_min / eps);
    A.diagonal().array() += config_.damping * config_.damping * (1.0 - r * r);
    status |= kSingular;
  }
  const Vec6 scaled = A.ldlt().solve(J6 * Eigen::Map<const Vec6>(tau_.data()));
  last_.t = t_last_ - delay();
  last_.F_B = scaled;
  last_.F_B.tail<3>() /= config_.length_scale;
  last_.F_S = dual_adjoint(g) * last_.F_B;  // F^b = Ad*_g F^s, eq. 29
  last_.X_BS = g;
  last_.status = status;
}

WrenchEstimate WrenchEstimator::estimate(double t) const noexcept {
  WrenchEstimate out = last_;
  if (!std::isfinite(t)) {
    out.F_B.setZero();
    out.F_S.setZero();
    out.status |= kStale | kBadInput;
    return out;
  }
  if (!started_ || filled_ < window_) {
    out.F_B.setZero();
    out.F_S.setZero();
    out.status |= kStale;
    return out;
  }
  const double late = t - t_last_ - config_.max_gap;
  if (late > 0.0) {
    const double k = std::exp(-late / config_.decay_time);
    out.F_B *= k;
    out.F_S *= k;
    out.status |= kStale;
  }
  return out;
}

}  // namespace dvf_rt
