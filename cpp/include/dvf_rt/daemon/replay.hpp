// Replay of a daemon's log through the same real-time cycle: the inputs each tick used, as
// proxy_state_t records them (joint sample and environment state by seq, their times on the
// run clock, the configuration in effect, HOLD), are fed to an RtCycle built from the daemon's
// configuration, and its outputs compared with the recorded ones.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "dvf_rt/daemon/config.hpp"
#include "dvf_rt/daemon/log_reader.hpp"
#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

struct ReplayResult {
  long cycles = 0;  // control cycles replayed
  long ticks = 0;   // haptic ticks replayed
  // Per compared field of proxy_state_t: the largest |recorded - replayed|.
  std::vector<std::pair<std::string, double>> max_diff;
  std::string stopped;  // why the replay ended before the last cycle, "" when it did not
};

// The log's intact events replayed on `config` (its cycle, channels and proxy start; with
// start_from_log the first recorded proxy pose instead: exact for the identity, quaternions
// round). Throws std::invalid_argument, saying why, for a log that cannot be replayed: no
// proxy_state_t, or a joint sample a tick used that is not in it.
ReplayResult replay_log(const LogReader& log, const DaemonConfig& config, const DeviceModel& device,
                        bool start_from_log);

}  // namespace dvf_rt
