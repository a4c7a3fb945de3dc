#include "dvf_rt/device/estimator.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "device_data.hpp"

namespace dvf_rt {

// ---- Estimator ----------------------------------------------------------------------------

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
}

WrenchEstimator::WrenchEstimator(const DeviceModel& model, const EstimatorConfig& config)
    : model_(model),
      config_(config),
      data_(make_device_data(model)),
      q_last_(model.dof()),
      q_f_(model.dof()),
      qd_f_(model.dof()),
      qdd_f_(model.dof()),
      tau_(model.dof()),
      tau_f_(model.dof()),
      J_(6, model.dof()) {
  check_estimator_config(config, "WrenchEstimator");
  if (model.dof() != 6) {
    throw std::invalid_argument("WrenchEstimator: the device has " + std::to_string(model.dof()) +
                                " joints; the wrench estimate needs 6 (J^T F = tau is square)");
  }
  // Savitzky-Golay rows: with A_kj = tau_k^j at tau_k = (k - h) dt, the least-squares
  // polynomial's value and derivatives at the centre are the rows of (A^T A)^-1 A^T.
  const int N = config.window;
  const int h = (N - 1) / 2;
  const double dt = config.downsample / config.sample_rate;
  Eigen::MatrixXd A(N, config.order + 1);
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j <= config.order; ++j) A(k, j) = std::pow((k - h) * dt, j);
  }
  const Eigen::MatrixXd P = A.completeOrthogonalDecomposition().pseudoInverse();
  c0_ = P.row(0).transpose();
  c1_ = P.row(1).transpose();
  c2_ = 2.0 * P.row(2).transpose();
  ring_.setZero(N, 6);
}

double WrenchEstimator::delay() const {
  return 0.5 * (config_.window - 1) * config_.downsample / config_.sample_rate;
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
    count_ = 0;
    filled_ = 0;
    head_ = 0;
  } else if (++count_ % config_.downsample != 0) {
    return flags;
  }
  ring_.row(head_) = Eigen::Map<const Eigen::Matrix<double, 1, 6>>(q);
  head_ = (head_ + 1) % config_.window;
  filled_ = std::min(filled_ + 1, config_.window);
  status_ = flags;
  if (filled_ < config_.window) return flags | kStale;
  update_estimate();
  return last_.status;
}

void WrenchEstimator::update_estimate() noexcept {
  q_f_.setZero();
  qd_f_.setZero();
  qdd_f_.setZero();
  for (int k = 0; k < config_.window; ++k) {  // oldest sample first
    const auto row = ring_.row((head_ + k) % config_.window);
    q_f_ += c0_(k) * row.transpose();
    qd_f_ += c1_(k) * row.transpose();
    qdd_f_ += c2_(k) * row.transpose();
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
  const SE3 g = device_jacobian(model_, *data_, q_f_, &J_);
#ifdef DVF_RT_INJECT_ALLOCATION
  // Only in dvf-rt-rtcheck-faulty: the hidden temporary the allocation check must catch.
  const VecX hidden = q_f_ + qd_f_;
  tau_(0) += 0.0 * hidden(0);
#endif
  // J^T F = tau by damped least squares on J' = D J, D = diag(I, I / L), F' = D^-1 F:
  // J' = U S V^T gives F' = U S/(S^2 + l^2) V^T tau, with l^2 = l_max^2 (1 - (s_min / eps)^2)
  // below the threshold eps (Nakamura and Hanafusa), and F = D F'.
  Mat6 J6 = J_;
  J6.bottomRows<3>() /= config_.length_scale;
  const Eigen::JacobiSVD<Mat6> svd(J6, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec6 s = svd.singularValues();
  const double eps = config_.singular_threshold;
  const double s_min = s(5);
  double lambda2 = 0.0;
  uint32_t status = status_;
  if (s_min < eps) {
    lambda2 = config_.damping * config_.damping * (1.0 - (s_min / eps) * (s_min / eps));
    status |= kSingular;
  }
  Vec6 scaled = svd.matrixV().transpose() * Eigen::Map<const Vec6>(tau_.data());
  for (int i = 0; i < 6; ++i) scaled(i) *= s(i) / (s(i) * s(i) + lambda2);
  last_.t = t_last_ - delay();
  last_.F_B = svd.matrixU() * scaled;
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
  if (!started_ || filled_ < config_.window) {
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
