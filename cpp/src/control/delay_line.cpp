#include "dvf_rt/control/delay_line.hpp"

#include <algorithm>
#include <cassert>
#include <string>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {

DelayLine::DelayLine(long delay, long period) : delay_(delay) {
  require(delay >= 0 && period >= 1, "DelayLine: delay must be >= 0 and period >= 1 ticks, got " +
                                         std::to_string(delay) + " and " + std::to_string(period));
  ring_.resize(static_cast<size_t>(delay / period + 1));
}

void DelayLine::push(long k, const Vec6& V) noexcept {
  // Full only if ticks did not advance by `period`: then the oldest is dropped, not overrun.
  assert(size_ < ring_.size());
  if (size_ == ring_.size()) {
    active_ = ring_[head_].V;
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  ring_[(head_ + size_) % ring_.size()] = {k + delay_, V};
  ++size_;
}

const Vec6& DelayLine::release(long k) noexcept {
  while (size_ > 0 && ring_[head_].release <= k) {
    active_ = ring_[head_].V;
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  return active_;
}

SE3 DelayLine::carry(const SE3& g, long k, long ticks, double dt, const Vec6& active,
                     Vec6* last) const noexcept {
  SE3 out = g;
  Vec6 current = active;
  size_t next = 0;  // the first command in flight not yet in effect
  const long end = k + ticks;
  for (long j = k; j < end;) {
    while (next < size_ && ring_[(head_ + next) % ring_.size()].release <= j) {
      current = ring_[(head_ + next) % ring_.size()].V;
      ++next;
    }
    const long until =
        next < size_ ? std::min(end, ring_[(head_ + next) % ring_.size()].release) : end;
    out = out * se3_exp((static_cast<double>(until - j) * dt) * current);
    j = until;
  }
  *last = current;
  return out;
}

void DelayLine::reset(const Vec6& active) noexcept {
  head_ = size_ = 0;
  active_ = active;
}

}  // namespace dvf_rt
