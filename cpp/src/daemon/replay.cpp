#include "dvf_rt/daemon/replay.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_rt/daemon/safety.hpp"
#include "dvf_rt/reference/measured_environment.hpp"
#include "messages.hpp"

namespace dvf_rt {
namespace {

template <typename M>
bool decode(const LogEvent& e, M* m) noexcept {
  return lcm_decode(e.data, e.size, m);
}

// A proxy state whose tick arrays the decoder may size (a daemon runs at most 64 ticks per
// control cycle).
bool proxy_state(const LogEvent& e, dvf_lcm::proxy_state_t* m) noexcept {
  return length_within(e.data, e.size, kProxyTicksOffset, 64) && decode(e, m);
}

// The fields compared, in proxy_state_t's order.
enum Field { kP, kLogE, kEp, kEr, kF, kVd, kVadm, kVfb, kVff, kVcmd, kStatus, kFields };
const char* const kFieldNames[kFields] = {"p_WT",    "log_e",  "e_p",    "e_r",     "F_T",   "V_WD",
                                          "V_adm_T", "V_fb_T", "V_ff_T", "V_cmd_T", "status"};

template <typename A, typename B>
double max_abs(const A& recorded, const B& replayed, int n) {
  double d = 0.0;
  for (int i = 0; i < n; ++i) d = std::max(d, std::abs(recorded[i] - replayed[i]));
  return d;
}

}  // namespace

ReplayResult replay_log(const LogReader& log, const DaemonConfig& config, const DeviceModel& device,
                        bool start_from_log) {
  const ChannelNames& ch = config.channels;
  // Pass 1: the inputs by seq, the first of each seq the daemon could have used (in the order
  // they were logged, which is the order they arrived). Joint samples go into one flat array.
  std::unordered_map<int64_t, std::pair<size_t, int>> joints;  // seq -> (offset, count)
  std::vector<double> joint_values;
  std::unordered_map<int64_t, dvf_lcm::environment_t> envs;
  std::unordered_map<int64_t, ControllerConfig> configs;
  const LogEvent* first_proxy = nullptr;
  for (const LogEvent& e : log.events()) {
    if (e.channel == ch.joint_state) {
      dvf_lcm::joint_state_t m{};
      if (!length_within(e.data, e.size, kJointCountOffset, 1 << 10) || !decode(e, &m) ||
          m.num_joints < 0 || static_cast<int>(m.position.size()) != m.num_joints) {
        continue;
      }
      if (joints.emplace(m.seq, std::make_pair(joint_values.size(), m.num_joints)).second) {
        joint_values.insert(joint_values.end(), m.position.begin(), m.position.end());
      }
    } else if (e.channel == ch.environment) {
      dvf_lcm::environment_t m{};
      EnvironmentState state;
      if (length_within(e.data, e.size, kEnvCountOffset, EnvironmentState::kMaxParams) &&
          decode(e, &m) && environment_state_from(m, 0.0, &state) &&
          environment_state_problem(state) == nullptr) {
        envs.emplace(m.seq, m);
      }
    } else if (e.channel == ch.config) {
      dvf_lcm::controller_config_t m{};
      if (decode(e, &m)) configs.emplace(m.seq, controller_config_from(m));
    } else if (e.channel == ch.proxy_state && first_proxy == nullptr) {
      dvf_lcm::proxy_state_t m{};
      if (proxy_state(e, &m)) first_proxy = &e;
    }
  }
  if (first_proxy == nullptr) {
    throw std::invalid_argument("no proxy_state_t on " + ch.proxy_state + ": nothing to replay");
  }

  SE3 X_WT0;
  X_WT0.p = config.proxy_position;
  X_WT0.R = rotation_from_rpy(config.proxy_rpy);
  if (start_from_log) {
    dvf_lcm::proxy_state_t m{};
    proxy_state(*first_proxy, &m);
    const double* q = m.quat_WT;
    X_WT0.p = Vec3(m.p_WT[0], m.p_WT[1], m.p_WT[2]);
    X_WT0.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  }
  MeasuredEnvironment environment;  // as the daemon's: a placeholder until the first state
  environment.set_horizon(environment_horizon(config.safety));
  RtCycle cycle(environment, config.cycle, X_WT0, &device);

  // Pass 2: every control cycle's ticks fed as the daemon fed them.
  ReplayResult result;
  double diff[kFields] = {};
  int64_t env_seq = -1, config_seq = -1;
  dvf_lcm::proxy_state_t m{};
  for (const LogEvent& e : log.events()) {
    if (e.channel != ch.proxy_state || !proxy_state(e, &m)) continue;
    if (m.tick != cycle.tick()) {  // a control cycle is missing: its ticks' inputs are unknown
      result.stopped = "the control cycle at tick " + std::to_string(cycle.tick()) +
                       " is not in the log (the next one is at tick " + std::to_string(m.tick) +
                       "): replayed the " + std::to_string(result.cycles) + " cycles before it";
      break;
    }
    for (int i = 0; i < m.num_ticks; ++i) {
      if (m.env_seq[i] != env_seq && m.env_seq[i] >= 0) {
        const auto it = envs.find(m.env_seq[i]);
        EnvironmentState state;
        if (it != envs.end() && environment_state_from(it->second, m.t_env[i], &state)) {
          environment.set_state(state);
        }
        env_seq = m.env_seq[i];
      }
      if (m.config_seq[i] != config_seq && m.config_seq[i] >= 0) {
        const auto it = configs.find(m.config_seq[i]);
        if (it != configs.end()) cycle.configure(it->second);
        config_seq = m.config_seq[i];
      }
      cycle.set_hold(m.hold[i] != 0);
      CycleInput in;
      if (m.joint_seq[i] >= 0) {
        const auto it = joints.find(m.joint_seq[i]);
        const std::string which = "joint sample seq " + std::to_string(m.joint_seq[i]) +
                                  ", fed at tick " + std::to_string(m.tick + i);
        if (it == joints.end()) {  // lost before the logger: what follows cannot be fed
          result.stopped = which + ", is not in the log (lost before the logger): replayed the " +
                           std::to_string(result.cycles) + " cycles before it";
          break;
        }
        if (it->second.second != device.dof()) {
          throw std::invalid_argument(which + ", has " + std::to_string(it->second.second) +
                                      " joints; the device has " + std::to_string(device.dof()));
        }
        in.q = joint_values.data() + it->second.first;
        in.t_q = m.t_joint[i];
      }
      const CycleOutput& out = cycle.update(in);
      ++result.ticks;
      if (i != 0) continue;
      const ControlTerms& terms = out.control.control.terms;
      diff[kP] = std::max(diff[kP], max_abs(m.p_WT, out.X_WT.p, 3));
      diff[kLogE] = std::max(diff[kLogE], max_abs(m.log_e, terms.log_e, 6));
      diff[kEp] = std::max(diff[kEp], std::abs(m.e_p - terms.e_p));
      diff[kEr] = std::max(diff[kEr], std::abs(m.e_r - terms.e_r));
      diff[kF] = std::max(diff[kF], max_abs(m.F_T, out.F_T, 6));
      diff[kVd] = std::max(diff[kVd], max_abs(m.V_WD, out.control.reference.V_d, 6));
      diff[kVadm] = std::max(diff[kVadm], max_abs(m.V_adm_T, terms.V_adm, 6));
      diff[kVfb] = std::max(diff[kVfb], max_abs(m.V_fb_T, terms.V_fb, 6));
      diff[kVff] = std::max(diff[kVff], max_abs(m.V_ff_T, terms.V_ff, 6));
      diff[kVcmd] = std::max(diff[kVcmd], max_abs(m.V_cmd_T, out.V_cmd_T, 6));
      diff[kStatus] = std::max(
          diff[kStatus], std::abs(static_cast<double>(m.status) - static_cast<double>(out.status)));
    }
    if (!result.stopped.empty()) break;
    ++result.cycles;
  }
  for (int f = 0; f < kFields; ++f) result.max_diff.emplace_back(kFieldNames[f], diff[f]);
  return result;
}

}  // namespace dvf_rt
