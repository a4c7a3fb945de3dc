// Replay of a daemon's log: the daemon's own code (DaemonCore: its input arbiter, safety
// machine, cycle and record) on a log-backed bus with a virtual clock. Each recorded control
// cycle lists the messages the live daemon drained at each of its ticks and when they arrived
// (proxy_state_t's arrivals); the bus hands the same logged messages to the daemon at those
// ticks and times, the daemon runs its ticks with the recorded loop timing, and what it
// publishes is compared with the recorded cycle, field by field (cycle_record.hpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "dvf_rt/daemon/config.hpp"
#include "dvf_rt/daemon/log_reader.hpp"
#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

struct ReplayResult {
  long recorded_cycles = 0;  // control cycles of the run the log holds
  long cycles = 0;           // of them compared
  long ticks = 0;            // haptic ticks replayed
  // Per compared field of the record: the largest |recorded - replayed|.
  std::vector<std::pair<std::string, double>> max_diff;
  std::string stopped;  // why the replay ended before the last cycle, "" when it did not
};

// The log's intact events replayed on `config` (its cycle, channels and proxy start; with
// start_from_log the first recorded proxy pose instead: exact for the identity, quaternions
// round). Throws std::invalid_argument, saying why, for a log that cannot be replayed: no
// proxy_state_t of this daemon's layout (proxy_state_t::SCHEMA).
ReplayResult replay_log(const LogReader& log, const DaemonConfig& config, const DeviceModel& device,
                        bool start_from_log);

}  // namespace dvf_rt
