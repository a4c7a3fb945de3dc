#include "dvf_rt/sim/wrench_profile.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {

void check_profile(const WrenchProfileConfig& c, const char* where) {
  const std::string w = where;
  if (!(c.axis.allFinite() && c.axis.norm() > 0.0)) {
    throw std::invalid_argument(w + ": axis must be a non-zero finite vector");
  }
  if (!(std::isfinite(c.frequency) && c.frequency >= 0.0)) {
    throw std::invalid_argument(w + ": frequency must be finite and >= 0 [Hz]");
  }
  if (!(std::isfinite(c.force) && c.force >= 0.0)) {
    throw std::invalid_argument(w + ": force must be finite and >= 0 [N] (the amplitude)");
  }
  if (!(std::isfinite(c.moment) && c.moment >= 0.0)) {
    throw std::invalid_argument(w + ": moment must be finite and >= 0 [N m] (the amplitude)");
  }
  if (!(std::isfinite(c.noise_cutoff) && c.noise_cutoff > 0.0)) {
    throw std::invalid_argument(w + ": noise_cutoff must be finite and > 0 [Hz]");
  }
}

WrenchProfile::WrenchProfile(const WrenchProfileConfig& config)
    : config_(config), rng_(config.seed) {
  check_profile(config, "WrenchProfile");
  config_.axis.normalize();
  scale_ = config.intensity == Intensity::kLow    ? 0.5
           : config.intensity == Intensity::kHigh ? 2.0
                                                  : 1.0;
}

Vec6 WrenchProfile::sample(double t, double dt, const SE3& g_d) {
  const double F = scale_ * config_.force;
  const double M = scale_ * config_.moment;
  const double w = 2.0 * M_PI * config_.frequency;
  Vec6 out = Vec6::Zero();
  switch (config_.kind) {
    case WrenchKind::kNone:
      break;
    case WrenchKind::kConstant:
      out.tail<3>() = F * config_.axis;
      break;
    case WrenchKind::kSinusoid:
      out.tail<3>() = F * std::sin(w * t) * config_.axis;
      break;
    case WrenchKind::kFigureEight:
      // A velocity (cos wt, cos 2wt) traces the figure eight (sin wt, sin(2wt)/2).
      out.tail<3>() = F * (std::cos(w * t) * g_d.R.col(0) + std::cos(2.0 * w * t) * g_d.R.col(1));
      break;
    case WrenchKind::kFigureEightTwist:
      out.tail<3>() = F * (std::cos(w * t) * g_d.R.col(0) + std::cos(2.0 * w * t) * g_d.R.col(1));
      out.head<3>() = M * (std::sin(w * t + M_PI / 3.0) * g_d.R.col(2) +
                           0.5 * std::sin(3.0 * w * t) * g_d.R.col(0));
      break;
    case WrenchKind::kPivot:
      out.head<3>() = M * std::sin(w * t) * config_.axis;
      break;
    case WrenchKind::kCircle:
      out.tail<3>() = F * (-std::sin(w * t) * g_d.R.col(0) + std::cos(w * t) * g_d.R.col(1));
      break;
    case WrenchKind::kNoise: {
      // White noise through two first-order low-passes y += alpha (x - y), scaled so that the
      // output's standard deviation is the amplitude: the cascade's impulse response
      // alpha^2 (n+1) a^n, a = 1 - alpha, has energy alpha^4 (1 + a^2) / (1 - a^2)^3.
      const double alpha = 1.0 - std::exp(-2.0 * M_PI * config_.noise_cutoff * dt);
      const double a = 1.0 - alpha;
      const double gain = std::sqrt(std::pow(alpha, 4) * (1.0 + a * a) / std::pow(1.0 - a * a, 3));
      Vec6 x;
      for (int i = 0; i < 6; ++i) x(i) = normal_(rng_) / gain;
      stage1_ += alpha * (x - stage1_);
      stage2_ += alpha * (stage1_ - stage2_);
      out << M * stage2_.head<3>(), F * stage2_.tail<3>();
      break;
    }
  }
  return out;
}

Vec6 body_wrench(const SE3& g, const Vec6& F_world_at_tip) {
  Vec6 F;
  F << g.R.transpose() * F_world_at_tip.head<3>(), g.R.transpose() * F_world_at_tip.tail<3>();
  return F;
}

std::vector<Vec6> sample_profile(const WrenchProfileConfig& config, double duration, double rate,
                                 const SE3& g_d) {
  require(std::isfinite(rate) && rate > 0.0, "sample_profile: rate must be > 0 [Hz]");
  require(std::isfinite(duration) && duration >= 0.0 && duration * rate < 1e9,
          "sample_profile: duration must be >= 0 [s] and at most 1e9 samples");
  WrenchProfile hand(config);
  const long n = std::lround(duration * rate);
  std::vector<Vec6> out(static_cast<size_t>(n));
  const double dt = 1.0 / rate;  // t = k dt, the clock of the cycle and the simulator
  for (long k = 0; k < n; ++k) out[k] = hand.sample(k * dt, dt, g_d);
  return out;
}

}  // namespace dvf_rt
