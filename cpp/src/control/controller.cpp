#include "dvf_rt/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dvf_rt {
namespace {

bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

// Largest s in (0, 1] with |s x| <= limit (limit 0: none).
double limit_scale(const Vec3& x, double limit) {
  const double n = x.norm();
  return (limit > 0.0 && n > limit) ? limit / n : 1.0;
}

}  // namespace

const char* config_problem(const ControllerConfig& c) {
  if (!(std::isfinite(c.k_p) && c.k_p > 0.0)) return "k_p must be finite and > 0";
  if (!(std::isfinite(c.k_r) && c.k_r > 0.0)) return "k_r must be finite and > 0";
  if (!non_negative(c.c_r)) return "c_r must be finite and >= 0";
  if (!non_negative(c.c_p)) return "c_p must be finite and >= 0";
  if (c.feedforward != FeedForward::kNone && c.feedforward != FeedForward::kDC &&
      c.feedforward != FeedForward::kDFT) {
    return "feedforward must be none (0), dc (1) or dft (2)";
  }
  if (c.law != FeedbackLaw::kSeparate && c.law != FeedbackLaw::kDoubleGeodesic &&
      c.law != FeedbackLaw::kLogarithmic) {
    return "law must be separate (1), double_geodesic (2) or logarithmic (3)";
  }
  if (!(non_negative(c.v_max) && non_negative(c.w_max) && non_negative(c.a_max) &&
        non_negative(c.alpha_max))) {
    return "limits v_max, w_max, a_max, alpha_max must be finite and >= 0 (0: no limit)";
  }
  if (!non_negative(c.blend_time)) return "blend_time must be finite and >= 0";
  return nullptr;
}

void check_config(const ControllerConfig& config, const std::string& where) {
  if (const char* problem = config_problem(config)) {
    throw std::invalid_argument(where + ": " + problem);
  }
}

namespace {

// Table 2 feedback from the precomputed log(g_d^-1 g) = (psi, q); all three laws share psi.
Vec6 feedback_from_log(FeedbackLaw law, double k_p, double k_r, const SE3& g, const SE3& g_d,
                       const Vec6& log_e) {
  Vec3 trans = log_e.tail<3>();  // logarithmic: q
  if (law == FeedbackLaw::kSeparate) trans = g.p - g_d.p;
  if (law == FeedbackLaw::kDoubleGeodesic) trans = g.R.transpose() * (g.p - g_d.p);
  Vec6 V;
  V << -k_p * k_r * log_e.head<3>(), -k_p * trans;
  return V;
}

}  // namespace

Vec6 feedback_twist(FeedbackLaw law, double k_p, double k_r, const SE3& g, const SE3& g_d) {
  return feedback_from_log(law, k_p, k_r, g, g_d, se3_log(g_d.inverse() * g));
}

ControlTerms dvf_law(const ControllerConfig& c, const SE3& g, const SE3& g_d, const Vec6& V_d,
                     const ScrewSet& screws, const Vec6& F_b) {
  ControlTerms out;
  const SE3 g_inv = g.inverse();
  const Mat6 Ad_inv = adjoint(g_inv);
  // C^b from the spatial screws: each screw moved to the body frame, eq. 18.
  ScrewSet body = screws;
  for (int i = 0; i < body.size; ++i) body.S.col(i) = Ad_inv * screws.S.col(i);
  const Vec6 CF = compliance(body) * F_b;
  out.V_adm << c.c_r * CF.head<3>(), c.c_p * CF.tail<3>();
  out.log_e = se3_log(g_d.inverse() * g);
  out.V_fb = feedback_from_log(c.law, c.k_p, c.k_r, g, g_d, out.log_e);
  if (c.feedforward != FeedForward::kNone) out.V_ff = Ad_inv * V_d;
  out.e_p = (g.p - g_d.p).norm();
  out.e_r = out.log_e.head<3>().norm();
  return out;
}

Controller::Controller(const ControllerConfig& config) : config_(config) {
  check_config(config, "Controller");
}

bool Controller::configure(const ControllerConfig& config) {
  if (config_problem(config) != nullptr) return false;
  config_ = config;
  blend_pending_ = has_prev_;
  return true;
}

void Controller::reset() {
  has_prev_ = false;
  blend_pending_ = false;
  blend_left_ = 0.0;
  V_prev_.setZero();
}

ControllerOutput Controller::update(const SE3& g, const SE3& g_d, const Vec6& V_d,
                                    const ScrewSet& screws, const Vec6& F_b, double dt) {
  ControllerOutput out;
  Vec6 F = F_b;
  if (!F.allFinite()) {  // a bad wrench sample moves nothing: the admittance part is zero
    F.setZero();
    out.status |= kBadWrench;
  }
  out.terms = dvf_law(config_, g, g_d, V_d, screws, F);
  Vec6 V = out.terms.V_adm + out.terms.V_fb + out.terms.V_ff;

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

  const double s_speed =
      std::min(limit_scale(V.head<3>(), config_.w_max), limit_scale(V.tail<3>(), config_.v_max));
  if (s_speed < 1.0) {
    V *= s_speed;
    out.status |= kSpeedLimited;
  }
  if (has_prev_ && dt > 0.0) {
    const Vec6 dV = V - V_prev_;
    const double s_acc = std::min(limit_scale(dV.head<3>(), config_.alpha_max * dt),
                                  limit_scale(dV.tail<3>(), config_.a_max * dt));
    if (s_acc < 1.0) {
      V = V_prev_ + s_acc * dV;
      out.status |= kAccelLimited;
    }
  }
  out.V_cmd = V;
  V_prev_ = V;
  has_prev_ = true;
  return out;
}

}  // namespace dvf_rt
