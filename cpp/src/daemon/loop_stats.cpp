#include "dvf_rt/daemon/loop_stats.hpp"

#include <algorithm>
#include <cmath>

namespace dvf_rt {
namespace {
// p-th quantile of the first n values of `v` (reorders them), no allocation.
double quantile(std::array<double, LoopStats::kCapacity>& v, size_t n, double p) {
  if (n == 0) return 0.0;
  const size_t k = std::min(n - 1, static_cast<size_t>(std::floor(p * static_cast<double>(n - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.begin() + static_cast<long>(n));
  return v[k];
}
}  // namespace

void LoopStats::add(double lateness, bool slept, double compute, double dt) noexcept {
  if (lateness > dt) ++overruns_;
  if (ticks_ < kCapacity) compute_[ticks_++] = compute;
  if (slept && wakes_ < kCapacity) wake_[wakes_++] = lateness;
  if (slept) wake_max_ = std::max(wake_max_, lateness);
  compute_max_ = std::max(compute_max_, compute);
}

LoopWindow LoopStats::take(double dt) noexcept {
  LoopWindow w;
  w.window = static_cast<double>(ticks_) * dt;
  w.wake_p50 = quantile(wake_, wakes_, 0.5);
  w.wake_p99 = quantile(wake_, wakes_, 0.99);
  w.wake_max = wake_max_;
  w.compute_p50 = quantile(compute_, ticks_, 0.5);
  w.compute_p99 = quantile(compute_, ticks_, 0.99);
  w.compute_max = compute_max_;
  ticks_ = wakes_ = 0;
  wake_max_ = compute_max_ = 0.0;
  return w;
}

}  // namespace dvf_rt
