// How a stream's time stamps become times on the daemon's run clock (one column of the input
// arbiter's policy table, chosen per stream in the configuration's [clocks] section).
#pragma once

#include <cstdint>
#include <string>

namespace dvf_rt {

enum class ClockPolicy : int8_t {
  // utime is the sender's wall clock, not known to agree with this host's (another host): its
  // time is utime mapped by the smallest delay seen (ClockMap), so the sample counts as taken
  // the smallest transport delay later than it was. Right for a send time; for an acquisition
  // stamp it would hide a pipeline's fixed latency.
  kSendTime = 0,
  // utime is on a wall clock this host's agrees with (this host, or one synchronised to it):
  // mapped exactly by the host's own wall-to-run offset; a sample is exactly as old as it is,
  // whether its stamp is a send time or an acquisition time.
  kWall = 1,
  // the message's time is when it arrived (requests, heartbeats).
  kArrival = 2,
};

bool parse_clock_policy(const std::string& name, ClockPolicy* policy);  // "send-time", ...
const char* clock_policy_name(ClockPolicy policy);

// A stamp's time on the run clock [s] for kWall: `utime` [us] on the wall clock, and the wall
// clock's reading minus the run clock's, `wall_offset_ns` [ns] (Clock::wall_offset_ns).
inline double wall_stamp_time(int64_t utime, int64_t wall_offset_ns) noexcept {
  return 1e-9 * static_cast<double>(utime * 1000 - wall_offset_ns);
}

}  // namespace dvf_rt
