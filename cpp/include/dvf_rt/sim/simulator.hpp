// The deterministic closed-loop simulator: environment, scripted hand, DVF step, proxy.
//
// A plant around the real-time cycle (cycle/rt_cycle.hpp), the same one the daemon runs. Per
// haptic step k (t = k / haptic_rate): the hand's wrench is sampled; without a device it goes
// to the cycle in the tool frame; with one, the hand pushes the virtual device's stylus and the
// cycle gets its encoder readings (the paper's test bed). The errors are measured against the
// true reference at every step, independent of what the controller forecast.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/device/virtual_device.hpp"
#include "dvf_rt/reference/measured_surface.hpp"
#include "dvf_rt/sim/arm_sim.hpp"
#include "dvf_rt/sim/operator_arm.hpp"
#include "dvf_rt/sim/wrench_profile.hpp"

namespace dvf_rt {

struct SimConfig {
  double duration = 10.0;  // [s]
  // The real-time cycle's own configuration: rates, transport delay, law, estimator (its
  // sample_rate must be cycle.haptic_rate), the device's rotation and force scale.
  CycleConfig cycle;
  SE3 g0;  // initial proxy pose
  // > 0: the controller knows the environment only as states of `environment` sampled at this
  // rate (exact derivatives) and extrapolated between them (measured_surface.hpp), as the
  // daemon does; 0: it evaluates the closed form. The truth is always the closed form.
  double environment_rate = 0.0;         // [Hz] a divisor of cycle.haptic_rate
  const Surface* environment = nullptr;  // must outlive the run
  // Optional hardware-in-the-loop stand-in: the hand acts on this device (nullptr: directly on
  // the proxy). It must outlive the run.
  const DeviceModel* device = nullptr;
  VecX device_q0;  // [rad] initial joints of the device
  VirtualDeviceConfig virtual_device;
  // [N/m] the operator's arm (sim/operator_arm.hpp; F_hand includes its spring).
  double hand_stiffness = OperatorArm::kDefaultStiffness;
  // Optional arm (docs/robot.md): the fixture acts on its measured tool and commands its
  // joints, and a simulated arm (sim/arm_sim.hpp, lockstep: one period per tick) executes the
  // commands; g0 is then unused, the tool starting at FK(arm_q0). Must outlive the run.
  const ArmModel* arm = nullptr;
  VecX arm_q0;               // [rad]
  ArmServoConfig arm_servo;  // its rate must be cycle.haptic_rate
};

// Throws std::invalid_argument naming the bad field.
void check_sim_config(const SimConfig& config);

// One row per haptic step; matrices row-major (poses: 16 values, twists and wrenches: 6).
struct SimLog {
  int n = 0;
  std::vector<double> t;                  // [s]
  std::vector<double> X_WT, X_WD;         // tool pose and true reference, 4x4
  std::vector<double> log_e;              // (psi, q) of g_d^-1 g [rad, m]
  std::vector<double> e_p, e_r;           // [m], [rad] eq. 30
  std::vector<double> F_T;                // [N m, N] manual wrench the controller sees, tool frame
  std::vector<double> F_hand_T;           // [N m, N] the hand's true wrench, tool frame
  std::vector<double> V_adm, V_fb, V_ff;  // [rad/s, m/s] terms of the latest control cycle
  std::vector<double> V_cmd;     // [rad/s, m/s] command the proxy executes (released, held)
  std::vector<double> V_WD;      // [rad/s, m/s] true reference velocity, spatial
  std::vector<uint32_t> status;  // controller status | true reference status
  // With an arm (dof columns): its measured joints at the tick, the joint command, and the
  // arm's reflex bits (sim/arm_sim.hpp) after the tick.
  int arm_dof = 0;
  std::vector<double> q_arm, qd_cmd;  // [rad], [rad/s]
  std::vector<uint32_t> reflex;
};

using SourceFactory = std::function<std::unique_ptr<ReferenceSource>()>;

// Runs the scenario. `make_source` builds one reference source for the controller and one
// for measuring the true error (each keeps its own warm start).
SimLog simulate(const SourceFactory& make_source, const SimConfig& config,
                const WrenchProfileConfig& profile);

}  // namespace dvf_rt
