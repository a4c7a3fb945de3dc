#include "dvf_rt/sim/simulator.hpp"

#include <cmath>
#include <deque>
#include <stdexcept>
#include <string>

namespace dvf_rt {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SimConfig: " + what);
}

// Whole number of haptic steps in `seconds`, or -1 when it is not one.
long whole_steps(double seconds, double rate) {
  const double steps = seconds * rate;
  const double rounded = std::round(steps);
  return std::abs(steps - rounded) <= 1e-9 * std::max(1.0, steps) ? static_cast<long>(rounded) : -1;
}

template <int R, int C>
void put(std::vector<double>& out, int row, const Eigen::Matrix<double, R, C>& M) {
  double* dst = out.data() + static_cast<size_t>(row) * R * C;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) dst[i * C + j] = M(i, j);
}

}  // namespace

void check_sim_config(const SimConfig& c) {
  require(std::isfinite(c.duration) && c.duration > 0.0, "duration must be > 0 [s]");
  require(std::isfinite(c.haptic_rate) && c.haptic_rate > 0.0, "haptic_rate must be > 0 [Hz]");
  require(std::isfinite(c.control_rate) && c.control_rate > 0.0 && c.control_rate <= c.haptic_rate,
          "control_rate must be in (0, haptic_rate] [Hz]");
  require(whole_steps(1.0 / c.control_rate, c.haptic_rate) > 0,
          "haptic_rate (" + std::to_string(c.haptic_rate) +
              " Hz) must be a whole multiple of control_rate (" + std::to_string(c.control_rate) +
              " Hz)");
  require(std::isfinite(c.transport_delay) && c.transport_delay >= 0.0 &&
              whole_steps(c.transport_delay, c.haptic_rate) >= 0,
          "transport_delay must be >= 0 and a whole number of haptic steps");
  require(c.g0.R.allFinite() && c.g0.p.allFinite(), "g0 must be finite");
  check_config(c.controller, "SimConfig.controller");
  if (c.device != nullptr) {
    require(c.device_q0.size() == c.device->dof() && c.device_q0.allFinite(),
            "device_q0 must hold the device's " + std::to_string(c.device->dof()) +
                " finite joint angles");
    require(c.device->within_limits(c.device_q0.data()), "device_q0 is outside the joint limits");
    require(c.estimator.sample_rate == c.haptic_rate && c.virtual_device.rate == c.haptic_rate,
            "the estimator and the virtual device must run at haptic_rate");
    require(std::isfinite(c.force_scale) && c.force_scale > 0.0, "force_scale must be > 0");
    require((c.device_to_proxy.transpose() * c.device_to_proxy - Mat3::Identity())
                        .cwiseAbs()
                        .maxCoeff() < 1e-6 &&
                c.device_to_proxy.determinant() > 0.0,
            "device_to_proxy must be a rotation");
    require(std::isfinite(c.hand_stiffness) && c.hand_stiffness >= 0.0,
            "hand_stiffness must be >= 0 [N/m]");
  }
}

SimLog simulate(const SourceFactory& make_source, const SimConfig& config,
                const WrenchProfileConfig& profile) {
  check_sim_config(config);
  const std::unique_ptr<ReferenceSource> control_source = make_source();
  const std::unique_ptr<ReferenceSource> truth_source = make_source();
  const double dt = 1.0 / config.haptic_rate;
  const long ratio = whole_steps(1.0 / config.control_rate, config.haptic_rate);
  const long delay = whole_steps(config.transport_delay, config.haptic_rate);
  const int n = static_cast<int>(std::round(config.duration * config.haptic_rate));

  DvfStep step(*control_source, config.controller, {ratio * dt, delay * dt});
  WrenchProfile hand(profile);
  Proxy proxy(config.g0);

  std::unique_ptr<VirtualDevice> device;
  std::unique_ptr<WrenchEstimator> estimator;
  if (config.device != nullptr) {
    device =
        std::make_unique<VirtualDevice>(*config.device, config.device_q0, config.virtual_device);
    estimator = std::make_unique<WrenchEstimator>(*config.device, config.estimator);
  }
  const Vec3 stylus_start = device ? device->stylus_pose().p : Vec3::Zero();

  SimLog log;
  log.n = n;
  log.t.resize(n);
  for (auto* v : {&log.g, &log.g_d}) v->resize(static_cast<size_t>(n) * 16);
  for (auto* v : {&log.log_e, &log.F_b, &log.F_hand, &log.V_adm, &log.V_fb, &log.V_ff, &log.V_cmd,
                  &log.V_d}) {
    v->resize(static_cast<size_t>(n) * 6);
  }
  log.e_p.resize(n);
  log.e_r.resize(n);
  log.status.resize(n);

  struct Pending {
    long release;
    Vec6 V;
  };
  std::deque<Pending> pipeline;
  Vec6 V_active = Vec6::Zero();
  StepOutput last;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const SE3& g = proxy.pose();
    const Reference truth = truth_source->reference(g, t);
    Vec6 F_world = hand.sample(t, dt, truth.g_d);
    uint32_t device_status = kOk;
    WrenchEstimate est;
    if (device) {
      const SE3 stylus = device->stylus_pose();
      F_world.tail<3>() -= config.hand_stiffness * (stylus.p - stylus_start);
      device->step(body_wrench(stylus, F_world));
      device_status = estimator->push(device->time(), device->measured().data());
      est = estimator->estimate(device->time());
      device_status |= est.status;
    }
    const Vec6 F_hand = body_wrench(g, F_world);
    const Vec6 F_b =
        device ? map_wrench_to_proxy(est.F_b, est.g, g, config.device_to_proxy, config.force_scale)
               : F_hand;
    if (k % ratio == 0) {
      last = step.update(t, g, F_b, V_active);
      pipeline.push_back({k + delay, last.control.V_cmd});
    }
    while (!pipeline.empty() && pipeline.front().release <= k) {
      V_active = pipeline.front().V;
      pipeline.pop_front();
    }

    const Vec6 log_e = se3_log(truth.g_d.inverse() * g);
    log.t[k] = t;
    put(log.g, k, g.matrix());
    put(log.g_d, k, truth.g_d.matrix());
    put(log.log_e, k, log_e);
    log.e_p[k] = (g.p - truth.g_d.p).norm();
    log.e_r[k] = log_e.head<3>().norm();
    put(log.F_b, k, F_b);
    put(log.F_hand, k, F_hand);
    put(log.V_adm, k, last.control.terms.V_adm);
    put(log.V_fb, k, last.control.terms.V_fb);
    put(log.V_ff, k, last.control.terms.V_ff);
    put(log.V_cmd, k, V_active);
    put(log.V_d, k, truth.V_d);
    log.status[k] = last.control.status | truth.status | device_status;

    proxy.step(V_active, dt);
  }
  return log;
}

}  // namespace dvf_rt
