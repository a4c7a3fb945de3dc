#include "dvf_rt/sim/simulator.hpp"

#include <cmath>
#include <string>

#include "dvf_rt/arm/arm_model.hpp"
#include "dvf_rt/common/check.hpp"
#include "dvf_rt/reference/measured_environment.hpp"
#include "dvf_rt/sim/operator_arm.hpp"

namespace dvf_rt {
namespace {

template <int R, int C>
void put(std::vector<double>& out, int row, const Eigen::Matrix<double, R, C>& M) {
  double* dst = out.data() + static_cast<size_t>(row) * R * C;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) dst[i * C + j] = M(i, j);
}

}  // namespace

void check_sim_config(const SimConfig& c) {
  const auto need = [](bool ok, const std::string& what) { require(ok, "SimConfig: " + what); };
  need(std::isfinite(c.duration) && c.duration > 0.0 && c.duration * c.cycle.haptic_rate < 1e9,
       "duration must be > 0 [s] and at most 1e9 haptic steps");
  if (c.arm != nullptr) {  // first: the cycle's model of the servo is in the arm's ticks
    check_arm_servo_config(c.arm_servo);
    need(c.arm_servo.rate == c.cycle.haptic_rate, "the arm must run at haptic_rate (lockstep)");
  }
  check_cycle_config(c.cycle, c.device, "SimConfig", c.arm);
  need(is_finite(c.g0), "g0 must be finite");
  check_pose(c.g0.matrix(), "SimConfig: g0");
  if (c.environment_rate != 0.0) {
    EnvironmentState s;
    need(c.environment != nullptr && c.environment->state(0.0, &s),
         "environment_rate needs a closed-form environment (sphere, plane, ellipsoid)");
    need(std::isfinite(c.environment_rate) && c.environment_rate > 0.0 &&
             whole_ticks(1.0 / c.environment_rate, c.cycle.haptic_rate) > 0,
         "environment_rate must be > 0 [Hz] and divide haptic_rate");
  }
  if (c.device != nullptr) {
    need(c.device_q0.size() == c.device->dof() && c.device_q0.allFinite(),
         "device_q0 must hold the device's " + std::to_string(c.device->dof()) +
             " finite joint angles");
    need(c.device->within_limits(c.device_q0.data()), "device_q0 is outside the joint limits");
    need(c.virtual_device.rate == c.cycle.haptic_rate,
         "the virtual device must run at haptic_rate");
    need(std::isfinite(c.hand_stiffness) && c.hand_stiffness >= 0.0,
         "hand_stiffness must be >= 0 [N/m]");
  }
  if (c.arm != nullptr) {
    need(c.arm_q0.size() == c.arm->dof() && c.arm_q0.allFinite(),
         "arm_q0 must hold the arm's " + std::to_string(c.arm->dof()) + " finite joint angles");
    need(c.arm->chain().within_limits(c.arm_q0.data()), "arm_q0 is outside the joint limits");
  }
}

SimLog simulate(const SourceFactory& make_source, const SimConfig& config,
                const WrenchProfileConfig& profile) {
  check_sim_config(config);
  const std::unique_ptr<ReferenceSource> truth_source = make_source();
  // With environment_rate, the law knows the surface as the daemon does: sampled states
  // (MeasuredEnvironment, its third derivative from successive states) extrapolated.
  MeasuredEnvironment* measured = nullptr;
  std::unique_ptr<ReferenceSource> control_source;
  long env_ticks = 0;
  EnvironmentState state;
  if (config.environment_rate > 0.0) {
    auto environment = std::make_unique<MeasuredEnvironment>();
    measured = environment.get();
    config.environment->state(0.0, &state);
    measured->set_state(state);
    control_source = std::move(environment);
    env_ticks = whole_ticks(1.0 / config.environment_rate, config.cycle.haptic_rate);
  } else {
    control_source = make_source();
  }
  std::unique_ptr<RtCycle> cycle_ptr;
  std::unique_ptr<ArmSim> arm_sim;
  DeviceDataPtr arm_data;
  if (config.arm != nullptr) {
    cycle_ptr = std::make_unique<RtCycle>(*control_source, config.cycle, *config.arm, config.arm_q0,
                                          config.device);
    arm_sim = std::make_unique<ArmSim>(*config.arm, config.arm_servo, config.arm_q0);
    arm_data = make_device_data(config.arm->chain());
  } else {
    cycle_ptr = std::make_unique<RtCycle>(*control_source, config.cycle, config.g0, config.device);
  }
  RtCycle& cycle = *cycle_ptr;
  const double dt = cycle.dt();
  const int n = static_cast<int>(std::round(config.duration * config.cycle.haptic_rate));
  WrenchProfile hand(profile);

  std::unique_ptr<VirtualDevice> device;
  if (config.device != nullptr) {
    device =
        std::make_unique<VirtualDevice>(*config.device, config.device_q0, config.virtual_device);
  }
  const OperatorArm arm(device ? device->stylus_pose().p : Vec3::Zero(), config.hand_stiffness);

  SimLog log;
  log.n = n;
  log.t.resize(n);
  for (auto* v : {&log.X_WT, &log.X_WD}) v->resize(static_cast<size_t>(n) * 16);
  for (auto* v : {&log.log_e, &log.F_T, &log.F_hand_T, &log.V_adm, &log.V_fb, &log.V_ff, &log.V_cmd,
                  &log.V_WD}) {
    v->resize(static_cast<size_t>(n) * 6);
  }
  if (arm_sim) {
    log.arm_dof = config.arm->dof();
    log.q_arm.resize(static_cast<size_t>(n) * log.arm_dof);
    log.qd_cmd.resize(static_cast<size_t>(n) * log.arm_dof);
    log.reflex.resize(n);
  }
  log.e_p.resize(n);
  log.e_r.resize(n);
  log.status.resize(n);

  VecX q_measured;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    // The tool: the proxy's pose, or the arm's measured (what the cycle will see this tick).
    const SE3 g = arm_sim ? arm_tool_pose(*config.arm, *arm_data, arm_sim->measured_position())
                          : cycle.pose();
    if (measured && k % env_ticks == 0) {
      config.environment->state(t, &state);
      measured->set_state(state);
    }
    const Reference& truth = truth_source->reference(g, t);
    Vec6 F_world = hand.sample(t, dt, truth.g_d);
    CycleInput in;
    if (device) {
      const SE3 X_WS = device->stylus_pose();
      F_world = arm.world_wrench(F_world, X_WS);
      device->step(body_wrench(X_WS, F_world));
      q_measured = device->measured();
      in.q = q_measured.data();
      in.t_q = device->time();
    }
    const Vec6 F_hand_T = body_wrench(g, F_world);  // the hand's wrench, the arm's spring in
    if (!device) in.F_T = F_hand_T;
    if (arm_sim) in.q_arm = arm_sim->measured_position().data();
    const CycleOutput& out = cycle.update(in);
    if (arm_sim) {
      const int m = log.arm_dof;
      std::copy_n(in.q_arm, m, log.q_arm.data() + static_cast<size_t>(k) * m);
      std::copy_n(out.qd_arm.data(), m, log.qd_cmd.data() + static_cast<size_t>(k) * m);
      arm_sim->step(&out.qd_arm);
      log.reflex[k] = arm_sim->reflex();
    }

    const Vec6 log_e = se3_log(truth.g_d.inverse() * g);
    log.t[k] = t;
    put(log.X_WT, k, g.matrix());
    put(log.X_WD, k, truth.g_d.matrix());
    put(log.log_e, k, log_e);
    log.e_p[k] = (g.p - truth.g_d.p).norm();
    log.e_r[k] = log_e.head<3>().norm();
    put(log.F_T, k, out.F_T);
    put(log.F_hand_T, k, F_hand_T);
    put(log.V_adm, k, out.step.law.terms.V_adm);
    put(log.V_fb, k, out.step.law.terms.V_fb);
    put(log.V_ff, k, out.step.law.terms.V_ff);
    put(log.V_cmd, k, out.V_cmd_T);
    put(log.V_WD, k, truth.V_d);
    log.status[k] = out.status | truth.status;
  }
  return log;
}

}  // namespace dvf_rt
