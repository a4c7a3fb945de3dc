// Each stream's default LCM channel and who publishes it: dvf-rtd's [channels] defaults
// (daemon/config.hpp), the role whose key signs it on an authenticated bus
// (daemon/message_auth.hpp), and the Python side's (dvf_rt.channels, dvf_rt.security read them
// from dvf_rt.core.CHANNELS).
#pragma once

#include <cstdint>

namespace dvf_rt {

// Who publishes: one key per role (docs/security.md).
enum class Role : int8_t { kConsole = 0, kDevice = 1, kEnvironment = 2, kDaemon = 3 };
constexpr const char* kRoleNames[] = {"console", "device", "environment", "daemon"};
constexpr int kRoles = 4;
static_assert(sizeof(kRoleNames) / sizeof(kRoleNames[0]) == kRoles);

struct StreamChannel {
  const char* stream;   // dvf-rtd's [channels] key
  const char* channel;  // its default channel name
  Role publisher;
};

constexpr StreamChannel kJointStateChannel{"joint_state", "DVF_JOINT_STATE", Role::kDevice};
constexpr StreamChannel kEnvironmentChannel{"environment", "DVF_ENVIRONMENT", Role::kEnvironment};
constexpr StreamChannel kConfigChannel{"config", "DVF_CONFIG", Role::kConsole};
constexpr StreamChannel kCommandChannel{"command", "DVF_COMMAND", Role::kConsole};
constexpr StreamChannel kProxyStateChannel{"proxy_state", "DVF_PROXY_STATE", Role::kDaemon};
constexpr StreamChannel kStatusChannel{"status", "DVF_STATUS", Role::kDaemon};
// The arm's contract, Drake's lcmt_panda_status / lcmt_panda_command on drake-franka-driver's
// default channels (docs/robot.md): its driver (the device role's key) publishes the status.
constexpr StreamChannel kArmStatusChannel{"arm_status", "PANDA_STATUS", Role::kDevice};
constexpr StreamChannel kArmCommandChannel{"arm_command", "PANDA_COMMAND", Role::kDaemon};
// The peers' own streams, not the daemon's:
// device_command_t: the device's motor torques (a calibration's excitation)
constexpr StreamChannel kDeviceCommandChannel{"device_command", "DVF_DEVICE_COMMAND",
                                              Role::kConsole};
// observation_t and ecg_t: an imaging pipeline's frames and the ECG's R-waves, for the heart
// tracker (dvf-rt track), which publishes the environment from them (docs/environment.md)
constexpr StreamChannel kObservationChannel{"observation", "DVF_OBSERVATION", Role::kEnvironment};
constexpr StreamChannel kEcgChannel{"ecg", "DVF_ECG", Role::kEnvironment};
// environment_t: a simulated imaging peer's true motion, for scoring (never the daemon's input)
constexpr StreamChannel kEnvironmentTruthChannel{"environment_truth", "DVF_ENVIRONMENT_TRUTH",
                                                 Role::kEnvironment};
constexpr StreamChannel kPeerChannels[] = {kDeviceCommandChannel, kObservationChannel, kEcgChannel,
                                           kEnvironmentTruthChannel};

// The daemon's streams, in [channels]' order.
constexpr StreamChannel kDaemonChannels[] = {
    kJointStateChannel, kEnvironmentChannel, kConfigChannel,    kCommandChannel,
    kProxyStateChannel, kStatusChannel,      kArmStatusChannel, kArmCommandChannel};

}  // namespace dvf_rt
