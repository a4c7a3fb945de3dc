#include "dvf_rt/daemon/fake_bus.hpp"

#include <utility>

namespace dvf_rt {

void FakeBus::subscribe(const std::string& channel, Handler handler, int queue) {
  subscriptions_.push_back({channel, std::move(handler), queue});
}

bool FakeBus::publish(const std::string& channel, const void* data, int size) {
  const auto* bytes = static_cast<const uint8_t*>(data);
  std::vector<uint8_t> copy(bytes, bytes + size);
  for (size_t s = 0; s < subscriptions_.size(); ++s) {
    Subscription& sub = subscriptions_[s];
    if (sub.channel != channel) continue;
    if (sub.waiting >= sub.queue) {
      ++dropped_;
      continue;
    }
    ++sub.waiting;
    pending_.push_back({s, copy});
  }
  published_.push_back({channel, std::move(copy)});
  return true;
}

void FakeBus::handle(int) {
  // Only what waits now: a handler that publishes queues for the next call.
  for (size_t n = pending_.size(); n > 0; --n) {
    Pending p = std::move(pending_.front());
    pending_.pop_front();
    Subscription& sub = subscriptions_[p.subscription];
    --sub.waiting;
    sub.handler(p.data.data(), static_cast<int>(p.data.size()));
  }
}

}  // namespace dvf_rt
