#include "dvf_rt/arm/twist_to_joints.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSlack = 1e-12;  // [rad/s] a bound met to rounding

// The largest next acceleration [rad/s^2] after which the acceleration can still be brought
// to zero at the jerk limit without the velocity passing v_max (D = v_max - qd >= 0):
// qdd dt + qdd^2 / (2 j) <= D.
double velocity_cap(double D, double jerk, double dt) {
  if (D < 0.0) return D / dt;
  return jerk * (-dt + std::sqrt(dt * dt + 2.0 * D / jerk));
}

// How far [rad] a joint moving toward a limit at v [rad/s] with acceleration a0 [rad/s^2]
// travels before it can be at rest, braking as hard as the acceleration limit A and the jerk
// limit J allow: the jerk -J until the deceleration peaks at Ap <= A, held, then +J back to
// zero as the velocity reaches zero (Ap = sqrt(J v + a0^2 / 2) when it stays under A).
double stopping_distance(double v, double a0, double A, double J) {
  if (v <= 0.0 && a0 <= 0.0) return 0.0;
  if (v < 0.0) {  // moving away but accelerating back: the velocity it will reach at a = 0
    v += a0 * a0 / (2.0 * J);
    if (v <= 0.0) return 0.0;
    a0 = 0.0;
  }
  double Ap = std::sqrt(J * v + 0.5 * a0 * a0);
  if (Ap < -a0) {  // decelerating harder than needed: ease off, at rest when a reaches 0
    const double t = -a0 / J;
    return std::max(0.0, v * t + a0 * t * t / 2.0 + J * t * t * t / 6.0);
  }
  Ap = std::min(Ap, A);
  const double t1 = (a0 + Ap) / J;
  const double v1 = v + a0 * t1 - J * t1 * t1 / 2.0;
  const double t2 = std::max(0.0, (v1 - Ap * Ap / (2.0 * J)) / Ap);
  const double v2 = v1 - Ap * t2;
  const double t3 = Ap / J;
  return v * t1 + a0 * t1 * t1 / 2.0 - J * t1 * t1 * t1 / 6.0 + v1 * t2 - Ap * t2 * t2 / 2.0 +
         v2 * t3 - Ap * t3 * t3 / 2.0 + J * t3 * t3 * t3 / 6.0;
}

// The largest next acceleration in [a_lo, a_hi] after which the joint, at qd + a dt, can still
// stop before a limit `d` [rad] ahead once this tick has moved it (a bisection: the stopping
// distance grows with a). Below a_lo when even a_lo cannot: then a_lo - 1 (empty bounds).
double position_cap(double d, double qd, double a_lo, double a_hi, double A, double J, double dt) {
  // braking is planned with 90 % of the limits: the rest absorbs the discrete steps
  const double A_plan = 0.9 * A, J_plan = 0.9 * J;
  const auto fits = [&](double a) {
    const double v = qd + a * dt;
    return stopping_distance(v, a, A_plan, J_plan) <= d - v * dt;
  };
  if (fits(a_hi)) return a_hi;
  if (!fits(a_lo)) return a_lo - 1.0;
  double lo = a_lo, hi = a_hi;
  for (int k = 0; k < 40 && hi - lo > 1e-9 * (1.0 + A); ++k) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

void check_twist_to_joints_config(const TwistToJointsConfig& c) {
  require(std::isfinite(c.dt) && c.dt > 0.0, "TwistToJoints: dt must be > 0 [s]");
  require(std::isfinite(c.centering_gain) && c.centering_gain >= 0.0,
          "TwistToJoints: centering_gain must be >= 0 [1/s]");
  require(std::isfinite(c.centering_accel) && c.centering_accel >= 0.0,
          "TwistToJoints: centering_accel must be >= 0 [rad/s^2]");
  require(std::isfinite(c.singular_threshold) && c.singular_threshold > 0.0,
          "TwistToJoints: singular_threshold must be > 0");
  require(std::isfinite(c.direction_tolerance) && c.direction_tolerance > 0.0 &&
              c.direction_tolerance < 1.0,
          "TwistToJoints: direction_tolerance must be in (0, 1)");
  require(std::isfinite(c.position_margin) && c.position_margin >= 0.0,
          "TwistToJoints: position_margin must be >= 0 [rad]");
}

uint32_t joint_velocity_bounds(const ArmLimits& L, double dt, const VecX& q, const VecX& qd_prev,
                               const VecX& qdd_prev, VecX* lo, VecX* hi, double margin) noexcept {
  // the room to a limit `d` [rad] ahead: less the margin; none within it or past the limit
  // (a joint there goes no nearer; at rest it is held, moving toward the limit it is braked)
  const auto room = [margin](double d) { return d >= margin ? d - margin : 0.0; };
  uint32_t status = kOk;
  for (int i = 0; i < q.size(); ++i) {
    const double v = L.velocity[i], A = L.acceleration[i], J = L.jerk[i], qd = qd_prev[i];
    // the next acceleration: the jerk and acceleration limits, and room to level off before
    // +-v_max at the jerk limit
    double a_hi = std::min({A, qdd_prev[i] + J * dt, velocity_cap(v - qd, J, dt)});
    double a_lo = std::max({-A, qdd_prev[i] - J * dt, -velocity_cap(v + qd, J, dt)});
    // and room to stop before each position limit (mirrored for the lower one)
    const double up = position_cap(room(L.upper[i] - q[i]), qd, a_lo, a_hi, A, J, dt);
    const double down = -position_cap(room(q[i] - L.lower[i]), -qd, -a_hi, -a_lo, A, J, dt);
    const bool upper_short = up<a_lo, lower_short = down> a_hi;
    a_hi = std::min(a_hi, up);
    a_lo = std::max(a_lo, down);
    if (a_lo > a_hi) {
      // no acceleration keeps every limit: a position limit comes too fast, or the state is
      // not one these limits lead to. Brake at the acceleration limit (the jerk limit given
      // up): away from the limit that comes, else toward rest.
      status |= kLimitsInfeasible;
      const double a = upper_short ? -A : lower_short ? A : std::clamp(-qd / dt, -A, A);
      a_lo = a_hi = a;
    }
    (*hi)[i] = qd + a_hi * dt;
    (*lo)[i] = qd + a_lo * dt;
  }
  return status;
}

TwistToJoints::TwistToJoints(const ArmModel& arm, const TwistToJointsConfig& config)
    : arm_(arm), config_(config), n_(arm.dof()) {
  check_twist_to_joints_config(config);
  for (VecX* v : {&lo_, &hi_, &u_, &qd0_, &w_, &w_best_, &qdN_, &qdN_best_, &a_, &b_, &x_}) {
    v->setZero(n_);
  }
  JW_.setZero(6, n_);
  pinv_.setZero(n_, 6);
  out_.qd.setZero(n_);
}

int TwistToJoints::pseudo_inverse(const Mat6X& JW) noexcept {
  // (J W)^+ = (J W)^T U diag(1/sigma^2) U^T over the kept singular values, from the 6 x 6
  // eigen-decomposition (J W)(J W)^T = U diag(sigma^2) U^T (fixed size: no allocation).
  const Eigen::Matrix<double, 6, 6> M = JW * JW.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(M);
  const Eigen::Matrix<double, 6, 6>& U = eig.eigenvectors();
  Vec6 inv = Vec6::Zero(), lost = Vec6::Zero();
  const double floor = config_.singular_threshold * config_.singular_threshold;
  int rank = 0;
  for (int k = 0; k < 6; ++k) {
    if (eig.eigenvalues()[k] > floor) {
      inv[k] = 1.0 / eig.eigenvalues()[k];
      ++rank;
    } else {
      lost[k] = 1.0;
    }
  }
  const Eigen::Matrix<double, 6, 6> core = U * inv.asDiagonal() * U.transpose();
  pinv_.noalias() = JW.transpose() * core;
  lost_.noalias() = U * lost.asDiagonal() * U.transpose();
  return rank;
}

double TwistToJoints::scaling_factor(const VecX& a, const VecX& b, int* critical) const noexcept {
  double s_max = kInf, s_min = -kInf;
  *critical = -1;
  for (int i = 0; i < n_; ++i) {
    if (w_[i] == 0.0) continue;
    if (std::abs(a[i]) < 1e-15) {
      if (b[i] < lo_[i] - kSlack || b[i] > hi_[i] + kSlack) return -1.0;
      continue;
    }
    double up = (hi_[i] - b[i]) / a[i], down = (lo_[i] - b[i]) / a[i];
    if (a[i] < 0.0) std::swap(up, down);
    if (up < s_max) {
      s_max = up;
      *critical = i;
    }
    s_min = std::max(s_min, down);
  }
  if (s_min > s_max + kSlack || s_max < 0.0 || s_min > 1.0) return -1.0;
  return std::min(s_max, 1.0);
}

bool TwistToJoints::within(const VecX& x) const noexcept {
  return ((x.array() >= lo_.array() - kSlack) && (x.array() <= hi_.array() + kSlack)).all();
}

void TwistToJoints::split(const Mat6X& J_T, const Vec6& task, double centering) noexcept {
  // x = xN + (J W)^+ (s task - J xN) + (I - (J W)^+ J W) W x0 = s a + b (Algorithm 1)
  JW_.noalias() = J_T * w_.asDiagonal();
  pseudo_inverse(JW_);
  a_.noalias() = pinv_ * task;
  b_ = qdN_;
  b_.noalias() -= pinv_ * (J_T * qdN_);
  x_ = centering * w_.cwiseProduct(qd0_);
  b_ += x_;
  b_.noalias() -= pinv_ * (JW_ * x_);
}

double TwistToJoints::sns(const Mat6X& J_T, const Vec6& task, double centering) noexcept {
  w_.setOnes();
  qdN_.setZero();
  double s_best = -1.0;
  for (int iteration = 0; iteration <= n_; ++iteration) {
    split(J_T, task, centering);
    x_ = a_ + b_;
    if (within(x_)) return 1.0;
    int critical = -1;
    const double s = scaling_factor(a_, b_, &critical);
    if (s > s_best) {
      s_best = s;
      w_best_ = w_;
      qdN_best_ = qdN_;
    }
    // saturate the joint that limits the task most (else the one furthest past its bound),
    // at the bound it is pushed to
    int j = critical;
    if (j < 0) {
      double worst = 0.0;
      for (int i = 0; i < n_; ++i) {
        const double past = std::max(x_[i] - hi_[i], lo_[i] - x_[i]);
        if (w_[i] != 0.0 && past > worst) {
          worst = past;
          j = i;
        }
      }
    }
    if (j < 0) break;
    w_[j] = 0.0;
    qdN_[j] = x_[j] > hi_[j] ? hi_[j] : x_[j] < lo_[j] ? lo_[j] : a_[j] > 0.0 ? hi_[j] : lo_[j];
    JW_.noalias() = J_T * w_.asDiagonal();
    if (pseudo_inverse(JW_) < 6) break;  // no joints left to make up for it
  }
  if (s_best < 0.0) return -1.0;
  // the best scale seen, with its saturation set
  w_ = w_best_;
  qdN_ = qdN_best_;
  split(J_T, task, centering);
  x_ = s_best * a_ + b_;
  return s_best;
}

double TwistToJoints::best_sns(const Mat6X& J_T, const Vec6& task, VecX* x,
                               int* saturated) noexcept {
  double best = -1.0;
  for (const double centering : {1.0, 0.0}) {  // the second pass without the centering
    if (centering == 0.0 && (best >= 1.0 || config_.centering_gain == 0.0)) break;
    const double s = sns(J_T, task, centering);
    if (s > best) {
      best = s;
      *x = x_;
      *saturated = static_cast<int>((w_.array() == 0.0).count());
    }
  }
  return best;
}

double TwistToJoints::scale_cap(const ArmLimits& L, const Mat6X& J_T, const Vec6& V,
                                const VecX& qd_prev, const VecX& qdd_prev) noexcept {
  // the scale's own rate and acceleration limits: the joints' through u
  double rate_max = kInf, accel_max = kInf;
  for (int i = 0; i < n_; ++i) {
    if (std::abs(u_[i]) < 1e-12) continue;
    rate_max = std::min(rate_max, L.acceleration[i] / std::abs(u_[i]));
    accel_max = std::min(accel_max, L.jerk[i] / std::abs(u_[i]));
  }
  const double vv = V.squaredNorm();
  if (!std::isfinite(rate_max) || vv == 0.0) return 1.0;
  // the scale the joints have now and its rate: their twist's share along V
  const double s_now = (J_T * qd_prev).dot(V) / vv;
  const double rate_now = (J_T * qdd_prev).dot(V) / vv;
  // room to level off at 1: the rate r then falls by accel_max dt a tick, gaining about
  // r dt / 2 + r^2 / (2 accel_max) more, at most 1 - s_now (the discrete velocity_cap)
  const double dt = config_.dt, D = std::max(1.0 - s_now, 0.0);
  const double plan = 0.5 * accel_max;  // half: u turns while the scale levels off
  const double level = plan * (-dt / 2.0 + std::sqrt(dt * dt / 4.0 + 2.0 * D / plan));
  const double rate = std::min({rate_max, rate_now + accel_max * dt, level});
  return std::clamp(s_now + rate * dt, 0.0, 1.0);
}

double TwistToJoints::feasible_below(const Mat6X& J_T, const Vec6& V, double cap) noexcept {
  // the SNS on cap V, without the centering: s = cap s' with s' its largest scale
  const double s = sns(J_T, cap * V, 0.0);
  return s < 0.0 ? -1.0 : cap * s;
}

void TwistToJoints::approach(const ArmLimits& L, double s_target, const VecX& qd_prev,
                             const VecX& qdd_prev) noexcept {
  // each joint toward s_target u_i as fast as its jerk limit allows without overshooting it
  // (velocity_cap about the target), then into this tick's bounds
  const double dt = config_.dt;
  for (int i = 0; i < n_; ++i) {
    const double J = L.jerk[i], A = L.acceleration[i];
    const double D = s_target * u_[i] - qd_prev[i];
    // rest itself when one tick's step to it keeps the limits and can level off the next (the
    // cap's rounding leaves a residue near J dt^2 eps that it never closes: not at rest)
    const double step = D / dt;
    if (s_target * u_[i] == 0.0 && std::abs(step) <= std::min(A, J * dt) &&
        std::abs(step - qdd_prev[i]) <= J * dt) {
      x_[i] = std::clamp(0.0, lo_[i], hi_[i]);
      continue;
    }
    double a =
        D >= 0.0 ? std::min(A, velocity_cap(D, J, dt)) : std::max(-A, -velocity_cap(-D, J, dt));
    a = std::clamp(a, qdd_prev[i] - J * dt, qdd_prev[i] + J * dt);
    x_[i] = std::clamp(qd_prev[i] + a * dt, lo_[i], hi_[i]);
  }
}

const JointCommand& TwistToJoints::solve(const Mat6X& J_T, const VecX& q, const VecX& qd_prev,
                                         const VecX& qdd_prev, const Vec6& V_T) noexcept {
  const ArmLimits& L = arm_.limits();
  out_.status = kOk;
  out_.saturated = 0;
  out_.bend = 0.0;
  out_.scale_cap = 1.0;
  const bool finite =
      J_T.allFinite() && q.allFinite() && qd_prev.allFinite() && qdd_prev.allFinite();
  if (!finite) {
    // no trustworthy state: brake each joint at its acceleration limit
    for (int i = 0; i < n_; ++i) {
      const double v = std::isfinite(qd_prev[i]) ? qd_prev[i] : 0.0;
      const double step = L.acceleration[i] * config_.dt;
      out_.qd[i] = v > 0.0 ? std::max(0.0, v - step) : std::min(0.0, v + step);
    }
    out_.scale = 0.0;
    out_.status = kBadInput;
    return out_;
  }
  out_.status |= joint_velocity_bounds(L, config_.dt, q, qd_prev, qdd_prev, &lo_, &hi_,
                                       config_.position_margin);
  Vec6 V = V_T.allFinite() ? V_T : Vec6::Zero();
  if (!V_T.allFinite()) out_.status |= kBadInput;
  // the secondary task: toward the middle of each joint's range, in the null space, its
  // velocity changed at most centering_accel a tick (the task's own changes keep the jerk);
  // off, none at once (the bounds bring the joints to rest within their limits)
  const double step = config_.centering_accel * config_.dt;
  for (int i = 0; i < n_; ++i) {
    const double target =
        -centering_scale_ * config_.centering_gain * (q[i] - 0.5 * (L.lower[i] + L.upper[i]));
    qd0_[i] = centering_ ? qd0_[i] + std::clamp(target - qd0_[i], -step, step) : 0.0;
  }
  // the twist's share along directions the arm has lost cannot be realised: scale it to zero
  JW_ = J_T;
  pseudo_inverse(JW_);
  if ((lost_ * V).norm() > config_.direction_tolerance * V.norm()) {
    out_.status |= kArmSingular;
    V.setZero();
  }
  // u: the joint velocities of the whole twist (s = 1), least squares
  u_.noalias() = pinv_ * V;
  if (V.squaredNorm() == 0.0 && qd0_.squaredNorm() == 0.0) {
    // nothing asked but rest (a hold): each joint to zero as fast as its jerk limit allows
    // without overshooting it (a greedy zero would leave its acceleration to the next tick)
    approach(L, 0.0, qd_prev, qdd_prev);
    out_.qd = x_;
    out_.scale = (out_.status & kArmSingular) ? 0.0 : 1.0;
    return out_;
  }

  // The twist scaled, J qd = s V, s as large as this tick's bounds allow and no larger than a
  // scale that can still level off at 1 within the joints' acceleration and jerk limits
  // (s moves them by s' u and s'' u): greedy scaling would overshoot, then bend.
  double s = best_sns(J_T, V, &out_.qd, &out_.saturated);
  if (s >= 0.0) {
    const double cap = scale_cap(L, J_T, V, qd_prev, qdd_prev);
    out_.scale_cap = cap;
    if (s > cap && cap < 1.0) {
      // the same saturation set, the scale held back: the largest s <= cap that fits
      const double s_low = feasible_below(J_T, V, cap);
      if (s_low >= 0.0) {
        s = s_low;
        out_.qd = x_;
      }
    }
    out_.scale = (out_.status & kArmSingular) ? 0.0 : s;
    if (s < 1.0 && V.squaredNorm() > 0.0) out_.status |= kJointLimited;
  } else {
    // No multiple of V fits this tick: the joints cannot turn the tool's twist that fast
    // (after a step in V, or a tick that bent). Each joint makes for its share of V at the
    // size the joints have now, as fast as its limits allow without overshoot, until some
    // multiple of V fits again: bent meanwhile, and said.
    const Vec6 now = J_T * qd_prev;
    const double vv = V.squaredNorm();
    const double s_now = vv > 0.0 ? std::clamp(now.dot(V) / vv, 0.0, 1.0) : 0.0;
    approach(L, s_now, qd_prev, qdd_prev);
    out_.qd = x_;
    out_.scale = 0.0;
    out_.status |= kJointLimited | kTwistBent;
  }
  out_.qd = out_.qd.cwiseMax(lo_).cwiseMin(hi_);  // rounding only: within() held to kSlack
  // how far the joints' twist leaves the line of V (0: its direction kept), relative to |V|
  const Vec6 done = J_T * out_.qd;
  const double vv = V.squaredNorm();
  if (vv > 0.0) out_.bend = (done - (done.dot(V) / vv) * V).norm() / std::sqrt(vv);
  return out_;
}

}  // namespace dvf_rt
