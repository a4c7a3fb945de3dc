// The real-time loop's timing over a status window: wake-up latency (ticks the thread slept
// until; a tick run at once to catch up an overrun is no wake-up) and compute time, with their
// p50, p99 and maximum, and the overruns since start. Fixed storage, for the real-time thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace dvf_rt {

struct LoopWindow {
  double window = 0.0;                                    // [s] ticks covered times the tick period
  double wake_p50 = 0.0, wake_p99 = 0.0, wake_max = 0.0;  // [s]
  double compute_p50 = 0.0, compute_p99 = 0.0, compute_max = 0.0;  // [s]
};

class LoopStats {
 public:
  static constexpr size_t kCapacity = 10000;  // ticks a window holds (10 s at 1 kHz)

  // One tick: how late it started [s], whether the thread slept until it, its compute [s];
  // `dt`: the tick period [s] (later than that is an overrun).
  void add(double lateness, bool slept, double compute, double dt) noexcept;
  // The window so far, which then starts anew.
  LoopWindow take(double dt) noexcept;
  int64_t overruns() const { return overruns_; }

 private:
  std::array<double, kCapacity> wake_{}, compute_{};
  size_t ticks_ = 0, wakes_ = 0;
  double wake_max_ = 0.0, compute_max_ = 0.0;
  int64_t overruns_ = 0;
};

}  // namespace dvf_rt
