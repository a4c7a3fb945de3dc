"""The default LCM channel of each stream, from the core (common/channels.hpp: dvf-rtd's
[channels] defaults, `dvf-rtd --print-config`), for the Python side."""

from . import core

JOINT_STATE_CHANNEL = core.CHANNELS["joint_state"][0]  # joint_state_t: the device's samples
ENVIRONMENT_CHANNEL = core.CHANNELS["environment"][0]  # environment_t: the constraint's states
CONFIG_CHANNEL = core.CHANNELS["config"][0]  # controller_config_t: run-time configurations
COMMAND_CHANNEL = core.CHANNELS["command"][0]  # command_t: arm, disarm, enable
PROXY_STATE_CHANNEL = core.CHANNELS["proxy_state"][0]  # proxy_state_t: each cycle's record
STATUS_CHANNEL = core.CHANNELS["status"][0]  # status_t: the heartbeat
ARM_STATUS_CHANNEL = core.CHANNELS["arm_status"][0]  # lcmt_panda_status: the arm's state
ARM_COMMAND_CHANNEL = core.CHANNELS["arm_command"][0]  # lcmt_panda_command: its joint command
# device_command_t: the device's motor torques (a calibration's excitation; not the daemon's)
DEVICE_COMMAND_CHANNEL = core.CHANNELS["device_command"][0]
OBSERVATION_CHANNEL = core.CHANNELS["observation"][0]  # observation_t: an imaging frame
ECG_CHANNEL = core.CHANNELS["ecg"][0]  # ecg_t: an R-wave
# environment_t: the simulated imaging peer's true motion (scoring only)
ENVIRONMENT_TRUTH_CHANNEL = core.CHANNELS["environment_truth"][0]

# dvf-rtd's [channels] keys and their default channels
DEFAULTS = {stream: core.CHANNELS[stream][0] for stream in core.DAEMON_STREAMS}
# who publishes each default channel (the role whose key signs it)
PUBLISHERS = {channel: role for channel, role in core.CHANNELS.values()}
