// The clock the daemon is given: its run clock (seconds since the run's start, on which tick k
// is at k / haptic_rate) and the wall clock its messages are stamped with. MonotonicClock runs
// on CLOCK_MONOTONIC and CLOCK_REALTIME; VirtualClock is set by a test or by replay, so the
// daemon runs in simulated time, deterministically.
#pragma once

#include <cstdint>

namespace dvf_rt {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const noexcept = 0;       // [s] run clock
  virtual int64_t wall_us() const noexcept = 0;  // [us] wall clock (CLOCK_REALTIME)
  // [ns] the wall clock's reading minus the run clock's, now: how a stamp on this host's wall
  // clock becomes a run-clock time (ClockPolicy::kWall).
  virtual int64_t wall_offset_ns() const noexcept = 0;
  // Until the run clock reads `t` [s] (at once when it already does).
  virtual void sleep_until(double t) noexcept = 0;
};

class MonotonicClock final : public Clock {
 public:
  MonotonicClock() { start(); }
  void start() noexcept;  // the run clock's zero is now
  double now() const noexcept override;
  int64_t wall_us() const noexcept override;
  int64_t wall_offset_ns() const noexcept override;  // the two clocks read back to back
  void sleep_until(double t) noexcept override;      // absolute clock_nanosleep, EINTR retried

 private:
  int64_t start_ns_ = 0;  // [ns] CLOCK_MONOTONIC at the start
};

class VirtualClock final : public Clock {
 public:
  // `wall0_us`: the wall clock when the run clock reads 0.
  explicit VirtualClock(int64_t wall0_us = 1700000000000000) : wall_offset_ns_(wall0_us * 1000) {}
  void set(double t) noexcept { t_ = t; }
  // The wall clock's offset from the run clock from now on (replay: as the run recorded it).
  void set_wall_offset_ns(int64_t offset) noexcept { wall_offset_ns_ = offset; }
  double now() const noexcept override { return t_; }
  int64_t wall_us() const noexcept override;
  int64_t wall_offset_ns() const noexcept override { return wall_offset_ns_; }
  void sleep_until(double t) noexcept override {
    if (t > t_) t_ = t;
  }

 private:
  int64_t wall_offset_ns_;
  double t_ = 0.0;
};

}  // namespace dvf_rt
