// dvf-rtd: the real-time daemon, the only code that knows LCM, threads and clocks: the
// steppable DaemonCore (daemon_core.hpp) wired to an LcmBus and the monotonic clock in three
// threads. The receive thread runs the bus's handlers (decode, stamp, queue); the real-time
// thread wakes on an absolute CLOCK_MONOTONIC schedule and runs DaemonCore::tick (never blocks,
// never allocates, never throws); the publish thread sends the records the ticks queued. The
// operating system's real-time set-up is realtime_setup.hpp's.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "dvf_rt/daemon/config.hpp"
#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

// Exit codes of dvf-rtd.
enum ExitCode : int {
  kExitOk = 0,         // stopped by SIGINT/SIGTERM or after run.duration; STOPPED published
  kExitFailure = 1,    // an internal error after start (a message on stderr)
  kExitBadConfig = 2,  // bad flags or configuration: "<file>:<key>: what; expected ..."
  kExitLcmFailed = 3,  // LCM could not start on the URL (no multicast route, bad URL)
};

class Daemon {
 public:
  // Throws std::runtime_error when LCM cannot start (exit code 3).
  Daemon(const DaemonConfig& config, const DeviceModel& device);
  ~Daemon();
  // Runs until `stop` is set or run.duration has passed; returns the exit code.
  int run(const std::atomic<bool>& stop);
  int64_t run_id() const;
  bool authenticated() const;  // security.keys given: inputs signed, outputs signed

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dvf_rt
