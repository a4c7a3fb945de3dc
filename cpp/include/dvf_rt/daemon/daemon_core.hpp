// The daemon without its threads and its operating system, steppable: its inputs come from a
// Bus (subscribed at construction; the bus's handlers stamp each message on the Clock and hand
// it to the input arbiter), and tick(k) runs one haptic tick: the arbiter's drain, the safety
// machine, the shared cycle (RtCycle) and the record. publish_pending() sends what the ticks
// queued. The production daemon (daemon.hpp) runs it on LCM and the monotonic clock in three
// threads; a test runs it on a FakeBus and a VirtualClock, tick by tick in simulated time;
// replay runs it on a log-backed bus (replay.hpp).
//
// Threads: the bus's handlers (the receive side) and publish_pending() may each run on a
// thread of their own; tick() on one more (the real-time thread). tick() never blocks, never
// allocates and never throws; it hands records to publish_pending() through lock-free queues.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>

#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/daemon/bus.hpp"
#include "dvf_rt/daemon/clock.hpp"
#include "dvf_rt/daemon/config.hpp"
#include "dvf_rt/daemon/input_arbiter.hpp"
#include "dvf_rt/daemon/loop_stats.hpp"
#include "dvf_rt/daemon/safety.hpp"
#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

// How each stream's messages are judged authentic (StreamPolicy::authenticate); empty: open.
using AuthHooks =
    std::array<std::function<AuthResult(const void* data, int size, int64_t wall_us)>, kStreams>;

class DaemonCore {
 public:
  // `device` and `bus` and `clock` must outlive it; `run_id` != 0; X_WT0: the proxy's start.
  // With `config.security.keys` it authenticates its inputs and signs its outputs with the
  // keys there; else its inputs are judged by `hooks` (replay hands the recorded verdicts).
  // Throws std::invalid_argument for a configuration the cycle cannot run or a bad key.
  DaemonCore(const DaemonConfig& config, const DeviceModel& device, Bus& bus, const Clock& clock,
             int64_t run_id, const SE3& X_WT0, const AuthHooks& hooks = {});
  ~DaemonCore();

  // Tick k, at k / haptic_rate on the run clock; `lateness` [s] and `slept` as the loop measured
  // them, `stopping` on the last. True when the safety state changed (or an arm was refused).
  bool tick(long k, double lateness, bool slept, bool stopping) noexcept;
  // The loop adds each tick's timing; the status reports it.
  LoopStats& loop_stats();
  // Encodes and publishes what the ticks queued (proxy_state_t, status_t); false when nothing
  // waited.
  bool publish_pending();

  int64_t run_id() const;
  double dt() const;  // [s] the tick period
  SafetyState safety_state() const;
  const char* safety_reason() const;
  const RtCycle& cycle() const;
  StreamCounts counts(Stream stream) const;
  bool authenticated() const;  // its inputs must be signed, its outputs are

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dvf_rt
