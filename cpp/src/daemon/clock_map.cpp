#include "dvf_rt/daemon/clock_map.hpp"

#include <algorithm>

namespace dvf_rt {

double ClockMap::map(double t_sender, double t_recv) noexcept {
  const double observed = t_recv - t_sender;
  if (!started_) {
    started_ = true;
    offset_ = observed;
  } else {
    offset_ = std::min(offset_ + drift_ * std::max(0.0, t_recv - last_recv_), observed);
  }
  last_recv_ = t_recv;
  return t_sender + offset_;
}

}  // namespace dvf_rt
