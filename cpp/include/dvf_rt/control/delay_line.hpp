// The transport delay between the controller and the proxy: each command is released a fixed
// number of ticks after it was issued, and the proxy executes the latest released one
// (sample-and-hold). A fixed ring sized at set-up: push() and release() never allocate.
#pragma once

#include <vector>

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

class DelayLine {
 public:
  // Commands issued every `period` ticks, each released `delay` ticks later.
  DelayLine(long delay, long period);
  // Issue V at tick k (ticks increase by `period`): it is released at k + delay.
  void push(long k, const Vec6& V) noexcept;
  // The command in effect at tick k: the newest released by k (zero before the first).
  const Vec6& release(long k) noexcept;
  // The pose g at the start of tick k carried `ticks` ticks forward (eq. 28) by the commands
  // that will be in effect: `active` until the first command in flight is released, then each
  // from its release tick (a Smith predictor of the delay). *last: the one in effect at the end.
  SE3 carry(const SE3& g, long k, long ticks, double dt, const Vec6& active,
            Vec6* last) const noexcept;
  // Forget the commands in flight; `active` becomes the command in effect.
  void reset(const Vec6& active = Vec6::Zero()) noexcept;
  long delay() const { return delay_; }

 private:
  struct Pending {
    long release;
    Vec6 V;
  };
  long delay_;
  std::vector<Pending> ring_;  // capacity delay / period + 1: never more in flight
  size_t head_ = 0, size_ = 0;
  Vec6 active_ = Vec6::Zero();
};

}  // namespace dvf_rt
