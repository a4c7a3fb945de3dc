// The daemon's configuration: a TOML file plus `--set key=value` flags over built-in defaults.
// Every key has a unit, a default and a check; a bad value is refused at start with
// "<file>:<key>: <what is wrong>; expected <what>" (ConfigError, exit code 2).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "dvf_rt/common/channels.hpp"
#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/daemon/clock_policy.hpp"
#include "dvf_rt/daemon/safety.hpp"

namespace dvf_rt {

struct ChannelNames {
  std::string joint_state = kJointStateChannel.channel;
  std::string environment = kEnvironmentChannel.channel;
  std::string config = kConfigChannel.channel;
  std::string command = kCommandChannel.channel;
  std::string proxy_state = kProxyStateChannel.channel;
  std::string status = kStatusChannel.channel;
  std::string arm_status = kArmStatusChannel.channel;
  std::string arm_command = kArmCommandChannel.channel;
};
// The arm the fixture acts on (docs/robot.md); none without a URDF: the proxy test bed.
struct ArmConfig {
  std::string urdf;                                           // "": no arm
  std::string base = "panda_link0", tool = "panda_hand_tcp";  // the chain, W to E
  Vec3 tool_xyz = Vec3::Zero(), tool_rpy = Vec3::Zero();      // [m], [rad] X_ET on E
  std::vector<double> acceleration, jerk;  // [rad/s^2], [rad/s^3] per joint (the maker's)
  // [rad] the joints the cycle starts from; the arm's own state replaces them whenever the
  // daemon is not ARMED and its joint command is at rest
  std::vector<double> q0;
  // [m] the box the tool's origin must stay in, in W: x, y, z lower then upper bounds (the
  // arm makers' Cartesian limits); empty: none. The twist is scaled to stop before its faces
  // (cycle.workspace: its margin and deceleration); the measured tool outside it gives HOLD.
  std::vector<double> workspace;
};

// The clock policy of the streams whose stamps a configuration may choose (the others' are
// fixed by what they are: requests and heartbeats count by their arrival).
struct StreamClocks {
  ClockPolicy joint_state = ClockPolicy::kSendTime;
  ClockPolicy environment = ClockPolicy::kSendTime;
};

// Authenticated messages (docs/security.md, daemon/message_auth.hpp).
struct SecurityConfig {
  std::string keys;     // folder of the role keys (ROLE.key); "": an open bus
  double window = 1.0;  // [s] a signed message's stamp this far from this host's clock: stale
};

inline CycleConfig daemon_cycle_defaults() {
  CycleConfig c;
  c.estimator.mode = EstimatorMode::kObserver;
  return c;
}

struct DaemonConfig {
  std::string source = "flags";  // the file it was read from, for messages
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  ChannelNames channels;
  StreamClocks clocks;
  // rates, delay, controller, estimator, device-to-proxy mapping; the daemon estimates the
  // hand's wrench by the momentum observer (docs/estimator.md: better than eq. 29's sg in
  // every case measured), the core's EstimatorConfig keeps the paper's sg
  CycleConfig cycle = daemon_cycle_defaults();
  std::string urdf;  // the device model ("": the shipped PHANToM Omni)
  std::string base = "base", tip = "stylus";
  Vec3 proxy_position = Vec3(0.0, 0.0, 0.017);  // [m] proxy start in W
  Vec3 proxy_rpy = Vec3::Zero();                // [rad] its orientation, roll-pitch-yaw
  Vec3 device_rpy = Vec3::Zero();               // [rad] device base in W (device_to_proxy)
  ArmConfig arm;
  SafetyConfig safety;
  SecurityConfig security;
  double status_rate = 20.0;  // [Hz]
  bool realtime = true;       // SCHED_FIFO and mlockall when permitted
  int priority = 80;          // [-] SCHED_FIFO priority
  int cpu = -1;               // [-] CPU of the real-time thread (its LCM threads kept off it)
  double duration = 0.0;      // [s] stop after this long, 0: at a signal
};

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The proxy's start pose X_WT0 (proxy_position, proxy_rpy).
inline SE3 start_pose(const DaemonConfig& config) {
  SE3 X_WT0;
  X_WT0.p = config.proxy_position;
  X_WT0.R = rotation_from_rpy(config.proxy_rpy);
  return X_WT0;
}

// Defaults, then the file (if not empty), then each "key=value" (TOML value syntax) in order.
// Throws ConfigError.
DaemonConfig load_daemon_config(const std::string& file, const std::vector<std::string>& sets);
// The effective configuration as TOML, every key with its unit and meaning.
std::string config_as_toml(const DaemonConfig& config);

}  // namespace dvf_rt
