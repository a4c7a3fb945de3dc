#include "dvf_rt/daemon/clock.hpp"

#include <time.h>

#include <cerrno>
#include <cmath>

namespace dvf_rt {
namespace {
int64_t ns_of(clockid_t id) {
  timespec ts;
  clock_gettime(id, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
}  // namespace

void MonotonicClock::start() noexcept { start_ns_ = ns_of(CLOCK_MONOTONIC); }

double MonotonicClock::now() const noexcept {
  return 1e-9 * static_cast<double>(ns_of(CLOCK_MONOTONIC) - start_ns_);
}

int64_t MonotonicClock::wall_us() const noexcept { return ns_of(CLOCK_REALTIME) / 1000; }

int64_t MonotonicClock::wall_offset_ns() const noexcept {
  // The wall clock between two monotonic readings: its offset from their mean is off by at most
  // half the time between them (tens of ns).
  const int64_t m0 = ns_of(CLOCK_MONOTONIC);
  const int64_t w = ns_of(CLOCK_REALTIME);
  const int64_t m1 = ns_of(CLOCK_MONOTONIC);
  return w - (m0 + (m1 - m0) / 2 - start_ns_);
}

void MonotonicClock::sleep_until(double t) noexcept {
  const int64_t due = start_ns_ + std::llround(t * 1e9);
  const timespec at{static_cast<time_t>(due / 1000000000), static_cast<long>(due % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
  }
}

int64_t VirtualClock::wall_us() const noexcept {
  return (wall_offset_ns_ + std::llround(t_ * 1e9)) / 1000;
}

}  // namespace dvf_rt
