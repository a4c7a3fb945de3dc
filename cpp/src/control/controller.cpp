#include "dvf_rt/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {
namespace {

bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

// |x| without overflow for any finite x (a huge error must scale down, not turn into NaN).
[[gnu::noinline]] double scaled_norm(const Vec3& x) {
  const double m = x.cwiseAbs().maxCoeff();
  return (m == 0.0 || !std::isfinite(m)) ? m : m * (x / m).norm();
}

inline double safe_norm(const Vec3& x) {
  const double n2 = x.squaredNorm();
  return n2 > 1e-280 && n2 < 1e280 ? std::sqrt(n2) : scaled_norm(x);  // no under/overflow
}

// Largest s in (0, 1] with |s x| <= limit (limit 0: none); a square root only when it binds.
double limit_scale(const Vec3& x, double limit) {
  if (limit <= 0.0 || x.squaredNorm() <= limit * limit) return 1.0;
  const double n = safe_norm(x);
  return n > limit ? limit / n : 1.0;
}

bool within(const Vec3& x, double limit) {
  if (limit <= 0.0) return true;
  const double bound = limit * (1.0 + 1e-9);
  const double n2 = x.squaredNorm();  // no square root unless it could overflow
  return n2 < 1e280 ? n2 <= bound * bound : safe_norm(x) <= bound;
}

constexpr std::pair<FeedForward, const char*> kFeedForwardNames[] = {
    {FeedForward::kNone, "none"}, {FeedForward::kDC, "dc"}, {FeedForward::kDFT, "dft"}};
constexpr std::pair<FeedbackLaw, const char*> kLawNames[] = {
    {FeedbackLaw::kSeparate, "separate"},
    {FeedbackLaw::kDoubleGeodesic, "double_geodesic"},
    {FeedbackLaw::kLogarithmic, "logarithmic"}};

template <typename E, size_t N>
const char* name_of(E value, const std::pair<E, const char*> (&names)[N]) {
  for (const auto& [v, n] : names)
    if (v == value) return n;
  return nullptr;
}

template <typename E, size_t N>
bool parse(const std::string& name, const std::pair<E, const char*> (&names)[N], E* out) {
  for (const auto& [v, n] : names) {
    if (name == n) {
      *out = v;
      return true;
    }
  }
  return false;
}

}  // namespace

const char* feedforward_name(FeedForward mode) { return name_of(mode, kFeedForwardNames); }
const char* law_name(FeedbackLaw law) { return name_of(law, kLawNames); }
bool parse_feedforward(const std::string& name, FeedForward* mode) {
  return parse(name, kFeedForwardNames, mode);
}
bool parse_law(const std::string& name, FeedbackLaw* law) { return parse(name, kLawNames, law); }

const char* config_problem(const ControllerConfig& c, double period) noexcept {
  if (!(std::isfinite(c.k_p) && c.k_p > 0.0)) return "k_p must be finite and > 0";
  if (!(std::isfinite(c.k_r) && c.k_r > 0.0)) return "k_r must be finite and > 0";
  if (!non_negative(c.c_r)) return "c_r must be finite and >= 0";
  if (!non_negative(c.c_p)) return "c_p must be finite and >= 0";
  if (feedforward_name(c.feedforward) == nullptr) {
    return "feedforward must be none (0), dc (1) or dft (2)";
  }
  if (law_name(c.law) == nullptr) {
    return "law must be separate (1), double_geodesic (2) or logarithmic (3)";
  }
  if (!(non_negative(c.v_max) && non_negative(c.w_max) && non_negative(c.a_max) &&
        non_negative(c.alpha_max))) {
    return "limits v_max, w_max, a_max, alpha_max must be finite and >= 0 (0: no limit)";
  }
  if (!non_negative(c.blend_time)) return "blend_time must be finite and >= 0";
  if (period > 0.0 && !(c.k_p * std::max(c.k_r, 1.0) * period < 2.0)) {
    return "k_p max(k_r, 1) T must be < 2 for the discrete loop to converge (T: control "
           "period); lower k_p or k_r, or raise the control rate";
  }
  return nullptr;
}

void check_config(const ControllerConfig& config, const std::string& where, double period) {
  if (const char* problem = config_problem(config, period)) {
    throw std::invalid_argument(where + ": " + problem);
  }
}

bool within_limits(const ControllerConfig& c, const Vec6& V, const Vec6& V_prev,
                   double dt) noexcept {
  if (!V.allFinite()) return false;
  if (!within(V.head<3>(), c.w_max) || !within(V.tail<3>(), c.v_max)) return false;
  const Vec6 dV = V - V_prev;
  return within(dV.head<3>(), c.alpha_max * dt) && within(dV.tail<3>(), c.a_max * dt);
}

Vec6 stop_ramp(const ControllerConfig& c, const Vec6& V_prev, double dt) noexcept {
  if (!V_prev.allFinite()) return Vec6::Zero();
  const double s = std::min(limit_scale(V_prev.head<3>(), c.alpha_max * dt),
                            limit_scale(V_prev.tail<3>(), c.a_max * dt));
  return (1.0 - s) * V_prev;
}

namespace {

// Table 2 feedback from the precomputed log(g_d^-1 g) = (psi, q); all three laws share psi.
Vec6 feedback_from_log(FeedbackLaw law, double k_p, double k_r, const SE3& X_WT, const SE3& X_WD,
                       const Vec6& log_e) {
  Vec3 trans = log_e.tail<3>();  // logarithmic: q
  if (law == FeedbackLaw::kSeparate) trans = X_WT.p - X_WD.p;
  if (law == FeedbackLaw::kDoubleGeodesic) trans = X_WT.R.transpose() * (X_WT.p - X_WD.p);
  Vec6 V;
  V << -k_p * k_r * log_e.head<3>(), -k_p * trans;
  return V;
}

// Ad_{g^-1} V = (R^T w, R^T (v - p x w)) for V = (w, v), without forming the 6x6 matrix.
[[gnu::always_inline]] inline void to_body(const SE3& X_WT, const Vec6& V, Vec3* w_b, Vec3* v_b) {
  w_b->noalias() = X_WT.R.transpose() * V.head<3>();
  v_b->noalias() = X_WT.R.transpose() * (V.tail<3>() - X_WT.p.cross(V.head<3>()));
}

}  // namespace

Vec6 feedback_twist(FeedbackLaw law, double k_p, double k_r, const SE3& X_WT, const SE3& X_WD) {
  if (!(std::isfinite(k_p) && k_p > 0.0 && std::isfinite(k_r) && k_r > 0.0)) {
    throw std::invalid_argument("feedback_twist: k_p and k_r must be finite and > 0, got k_p = " +
                                std::to_string(k_p) + ", k_r = " + std::to_string(k_r));
  }
  return feedback_from_log(law, k_p, k_r, X_WT, X_WD, se3_log(X_WD.inverse() * X_WT));
}

void dvf_law(const ControllerConfig& c, const SE3& X_WT, const SE3& X_WD, const Vec6& V_WD,
             const ScrewSet& screws, const Vec6& F_T, ControlTerms& out) noexcept {
  // C^b F^b = Ad_{g^-1} C^s Ad_{g^-1}^T F^b (eq. 18): the wrench to the spatial frame,
  // F^s = (R m + p x R f, R f), C^s F^s = sum_i c_i S_i (S_i . F^s) (eq. 16), and back.
  Vec6 F_s;
  F_s.tail<3>() = X_WT.R * F_T.tail<3>();
  F_s.head<3>() = X_WT.R * F_T.head<3>() + X_WT.p.cross(F_s.tail<3>());
  Vec6 CF_s = Vec6::Zero();
  for (int i = 0; i < screws.size; ++i) {
    CF_s += (screws.c(i) * screws.S.col(i).dot(F_s)) * screws.S.col(i);
  }
  Vec3 w_b, v_b;
  to_body(X_WT, CF_s, &w_b, &v_b);
  out.V_adm << c.c_r * w_b, c.c_p * v_b;
  out.log_e = se3_log(X_WD.inverse() * X_WT);
  out.V_fb = feedback_from_log(c.law, c.k_p, c.k_r, X_WT, X_WD, out.log_e);
  if (c.feedforward != FeedForward::kNone) {
    to_body(X_WT, V_WD, &w_b, &v_b);
    out.V_ff << w_b, v_b;
  } else {
    out.V_ff.setZero();
  }
  out.e_p = (X_WT.p - X_WD.p).norm();
  out.e_r = out.log_e.head<3>().norm();
}

Controller::Controller(const ControllerConfig& config, double period)
    : config_(config), period_(period) {
  require(std::isfinite(period) && period >= 0.0,
          "Controller: period must be finite and >= 0 [s] (0: not known)");
  check_config(config, "Controller", period);
}

bool Controller::configure(const ControllerConfig& config) noexcept {
  if (config_problem(config, period_) != nullptr) return false;
  config_ = config;
  blend_pending_ = true;
  return true;
}

void Controller::reset(const Vec6& V) noexcept {
  V_prev_ = V.allFinite() ? V : Vec6::Zero();
  blend_pending_ = false;
  blend_left_ = 0.0;
}

void Controller::finish(ControllerOutput& out, Vec6 V, double dt) noexcept {
  // The invariant, checked where the command leaves: finite and within every limit, or the
  // stop ramp with every term zeroed (nothing non-finite is ever handed out).
  if (!within_limits(config_, V, V_prev_, dt)) {
    out.status |= kUnsafeCommand;
    out.terms = ControlTerms{};
    V = stop_ramp(config_, V_prev_, dt);
  }
  out.V_cmd = V;
  V_prev_ = V;
}

void Controller::stop(double dt, ControllerOutput& out) noexcept {
  out.terms = ControlTerms{};
  out.status = kHold;
  if (!(std::isfinite(dt) && dt > 0.0)) {
    out.status |= kBadTiming;
    out.V_cmd = V_prev_;
    return;
  }
  finish(out, stop_ramp(config_, V_prev_, dt), dt);
}

void Controller::update(const SE3& X_WT, const SE3& X_WD, const Vec6& V_WD, const ScrewSet& screws,
                        const Vec6& F_T, double dt, ControllerOutput& out) noexcept {
  out.status = kOk;
  if (!(std::isfinite(dt) && dt > 0.0)) {  // no time passes: nothing may change
    out.terms = ControlTerms{};
    out.status |= kBadTiming;
    out.V_cmd = V_prev_;
    return;
  }
  Vec6 F = F_T;
  if (!F.allFinite()) {  // a bad wrench sample moves nothing: the admittance part is zero
    F.setZero();
    out.status |= kBadWrench;
  }
  dvf_law(config_, X_WT, X_WD, V_WD, screws, F, out.terms);
  Vec6 V = out.terms.V_adm + out.terms.V_fb + out.terms.V_ff;
  if (!V.allFinite()) {
    finish(out, V, dt);
    return;
  }

  if (blend_pending_) {
    blend_offset_ = V_prev_ - V;
    blend_left_ = config_.blend_time;
    blend_pending_ = false;
  }
  if (blend_left_ > 0.0) {
    V += (blend_left_ / config_.blend_time) * blend_offset_;
    blend_left_ = std::max(0.0, blend_left_ - dt);
    out.status |= kBlending;
  }

  finish(out, limited(V, dt, &out.status), dt);
}

Vec6 Controller::limited(Vec6 V, double dt, uint32_t* status) const noexcept {
  const double s_speed =
      std::min(limit_scale(V.head<3>(), config_.w_max), limit_scale(V.tail<3>(), config_.v_max));
  if (s_speed < 1.0) {
    V *= s_speed;
    *status |= kSpeedLimited;
  }
  const Vec6 dV = V - V_prev_;
  const double s_acc = std::min(limit_scale(dV.head<3>(), config_.alpha_max * dt),
                                limit_scale(dV.tail<3>(), config_.a_max * dt));
  if (s_acc < 1.0) {
    V = V_prev_ + s_acc * dV;
    *status |= kAccelLimited;
  }
  return V;
}

Vec6 Controller::preview(const ControlTerms& terms, double dt) const noexcept {
  Vec6 V = terms.V_adm + terms.V_fb + terms.V_ff;
  if (!V.allFinite() || !(std::isfinite(dt) && dt > 0.0)) return V_prev_;
  const Vec6 offset = blend_pending_ ? Vec6(V_prev_ - V) : blend_offset_;
  const double left = blend_pending_ ? config_.blend_time : blend_left_;
  if (left > 0.0) V += (left / config_.blend_time) * offset;
  uint32_t ignored = kOk;
  return limited(V, dt, &ignored);
}

}  // namespace dvf_rt
