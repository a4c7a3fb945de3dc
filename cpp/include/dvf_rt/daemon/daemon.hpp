// dvf-rtd: the real-time daemon. The only code that knows LCM, threads and clocks.
//
// Three threads. The receive thread decodes LCM messages, stamps them on the run clock
// (CLOCK_MONOTONIC since start) and maps each sender's utime onto it (clock_map.hpp); it
// passes fixed-size records to the real-time thread through single-producer/single-consumer
// queues. The real-time thread wakes on an absolute CLOCK_MONOTONIC schedule, drains every
// queue (the newest message by seq wins; older and duplicate ones are counted and ignored),
// runs the safety machine and one tick of the shared cycle (RtCycle), and hands fixed-size
// records of its outputs to the publish thread through another queue. It never blocks on I/O,
// never allocates and never throws.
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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dvf_rt
