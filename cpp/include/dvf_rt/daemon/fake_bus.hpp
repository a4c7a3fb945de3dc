// An in-process bus for tests (Drake's DrakeLcm test double, in spirit): publish() queues a copy
// for every subscriber of the channel and keeps one in published(); handle() delivers what
// waits, in publication order. Single-threaded; a subscription's queue drops beyond its size as
// LCM's does.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "dvf_rt/daemon/bus.hpp"

namespace dvf_rt {

class FakeBus final : public Bus {
 public:
  struct Message {
    std::string channel;
    std::vector<uint8_t> data;
  };

  void subscribe(const std::string& channel, Handler handler, int queue) override;
  bool publish(const std::string& channel, const void* data, int size) override;
  void handle(int timeout_ms) override;

  // Everything published so far, in order; clear_published() forgets it.
  const std::vector<Message>& published() const { return published_; }
  void clear_published() { published_.clear(); }
  long dropped() const { return dropped_; }  // messages a full subscription queue refused

 private:
  struct Subscription {
    std::string channel;
    Handler handler;
    int queue;
    int waiting = 0;
  };
  struct Pending {
    size_t subscription;
    std::vector<uint8_t> data;
  };
  std::vector<Subscription> subscriptions_;
  std::deque<Pending> pending_;
  std::vector<Message> published_;
  long dropped_ = 0;
};

}  // namespace dvf_rt
