#include "dvf_rt/daemon/daemon.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <thread>

#include "dvf_rt/daemon/clock.hpp"
#include "dvf_rt/daemon/daemon_core.hpp"
#include "dvf_rt/daemon/lcm_bus.hpp"
#include "dvf_rt/daemon/realtime_setup.hpp"

namespace dvf_rt {
namespace {
int64_t new_run_id() {
  std::random_device rd;
  const int64_t id =
      (static_cast<int64_t>(rd()) << 31 ^ static_cast<int64_t>(rd())) & 0x7fffffffffffffff;
  return id == 0 ? 1 : id;
}
}  // namespace

struct Daemon::Impl {
  Impl(const DaemonConfig& c, const DeviceModel& d)
      : config(c), bus(c.lcm_url), core(c, d, bus, clock, new_run_id(), start_pose(c)) {}

  DaemonConfig config;
  MonotonicClock clock;
  LcmBus bus;
  DaemonCore core;
  std::atomic<bool> rt_done{false}, io_done{false};

  // The receive thread: the bus's handlers stamp, decode and queue.
  void receive_loop() {
    while (!io_done.load()) bus.handle(20);
  }
  // The publish thread: what the ticks queued goes out.
  void publish_loop() {
    while (true) {
      if (core.publish_pending()) continue;
      if (rt_done.load()) break;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  // The real-time thread: tick k at k dt on the run clock, absolute wake-ups.
  void rt_loop(const std::atomic<bool>& stop) {
    if (config.realtime) use_fifo_scheduling(config.priority);
    const double dt = core.dt();
    const long end_tick =
        config.duration > 0.0 ? std::lround(config.duration * config.cycle.haptic_rate) : -1;
    for (long k = 0;; ++k) {
      const double due = static_cast<double>(k) * dt;
      // A tick already due (the last one ended late) is run at once: no wake-up to measure.
      const bool slept = clock.now() < due;
      clock.sleep_until(due);
      const double woke = clock.now();
      const double lateness = std::max(0.0, woke - due);
      const bool stopping =
          stop.load(std::memory_order_relaxed) || (end_tick >= 0 && k >= end_tick);
      core.tick(k, lateness, slept, stopping);
      core.loop_stats().add(lateness, slept, clock.now() - woke, dt);
      if (stopping) break;
    }
  }
};

Daemon::Daemon(const DaemonConfig& config, const DeviceModel& device)
    : impl_(std::make_unique<Impl>(config, device)) {}

Daemon::~Daemon() = default;

int64_t Daemon::run_id() const { return impl_->core.run_id(); }
bool Daemon::authenticated() const { return impl_->core.authenticated(); }

int Daemon::run(const std::atomic<bool>& stop) {
  Impl& d = *impl_;
  std::optional<RealtimeSession> session;
  if (d.config.realtime) session.emplace();
  d.clock.start();
  std::thread receiver([&d] { d.receive_loop(); });
  std::thread publisher([&d] { d.publish_loop(); });
  std::thread rt([&d, &stop] { d.rt_loop(stop); });
  if (d.config.cpu >= 0) pin_threads(d.config.cpu, rt, {&receiver, &publisher});
  rt.join();
  d.rt_done = true;
  publisher.join();
  d.io_done = true;
  receiver.join();
  return kExitOk;
}

}  // namespace dvf_rt
