#include "dvf_rt/daemon/lcm_bus.hpp"

#include <algorithm>
#include <lcm/lcm-cpp.hpp>
#include <list>
#include <stdexcept>
#include <utility>

namespace dvf_rt {

struct LcmBus::Impl {
  lcm::LCM lc;
  std::list<Handler> handlers;  // stable addresses for LCM's callbacks
  explicit Impl(const std::string& url) : lc(url) {}
};

namespace {
// [messages] LCM holds per channel for a handling thread that is late: 16 s of joints at 1 kHz
constexpr int kReceiveBacklog = 16384;

void deliver(const lcm::ReceiveBuffer* rb, const std::string&, Bus::Handler* handler) {
  (*handler)(rb->data, static_cast<int>(rb->data_size));
}
}  // namespace

LcmBus::LcmBus(const std::string& url) : impl_(std::make_unique<Impl>(url)) {
  if (!impl_->lc.good()) {
    throw std::runtime_error("LCM could not start on " + url +
                             "; for udpm a multicast route is needed, e.g. "
                             "'ip route add 224.0.0.0/4 dev lo' (or set lcm.url)");
  }
}

LcmBus::~LcmBus() = default;

void LcmBus::subscribe(const std::string& channel, Handler handler, int queue) {
  Handler* h = &impl_->handlers.emplace_back(std::move(handler));
  // LCM queues 30 messages per subscription by default and its receive thread drops the rest,
  // counted nowhere (30 ms of joints after a stall of the handling thread). It holds at least
  // kReceiveBacklog, so that what a late handler meets overflows the arbiter's queue (`queue`),
  // which counts its drops; LCM's ring buffer bounds the bytes held.
  impl_->lc.subscribeFunction(channel, &deliver, h)
      ->setQueueCapacity(std::max(queue, kReceiveBacklog));
}

bool LcmBus::publish(const std::string& channel, const void* data, int size) {
  return impl_->lc.publish(channel, data, static_cast<unsigned>(size)) == 0;
}

void LcmBus::handle(int timeout_ms) { impl_->lc.handleTimeout(timeout_ms); }

}  // namespace dvf_rt
