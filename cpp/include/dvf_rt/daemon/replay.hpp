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
#include "dvf_rt/daemon/message_auth.hpp"
#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

// The run's tags checked with the deployment's keys: every input handed to the daemon, as the
// live daemon checked it (role, tag, sender's counter, stamp against the recorded arrival), and
// every record of the run in the log (the daemon's key, its counter advancing; a log has no
// present, so not its freshness).
struct TagCheck {
  long checked = 0;
  long refused = 0;
  std::string first_refused;  // which message and why, "" when none was
};

struct ReplayResult {
  long recorded_cycles = 0;  // control cycles of the run the log holds
  long cycles = 0;           // of them compared
  long ticks = 0;            // haptic ticks replayed
  // Per compared field of the record: the largest |recorded - replayed|.
  std::vector<std::pair<std::string, double>> max_diff;
  std::string stopped;        // why the replay ended before the last cycle, "" when it did not
  bool signed_run = false;    // the run's records carry tags (it ran with security.keys)
  bool tags_checked = false;  // keys were given: `tags` says what was found
  TagCheck tags;
};

// The log's intact events replayed on `config` (its cycle, channels and proxy start; with
// start_from_log the first recorded proxy pose instead: exact for the identity, quaternions
// round). Throws std::invalid_argument, saying why, for a log that cannot be replayed: no
// proxy_state_t of this daemon's layout (proxy_state_t::SCHEMA). With `keys` the run's tags are
// checked too (TagCheck); without, the messages are taken as the run took them.
ReplayResult replay_log(const LogReader& log, const DaemonConfig& config, const DeviceModel& device,
                        bool start_from_log, const RoleKeys* keys = nullptr);

}  // namespace dvf_rt
