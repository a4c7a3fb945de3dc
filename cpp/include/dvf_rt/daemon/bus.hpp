// The message bus the daemon is driven through (after Drake's DrakeLcmInterface): raw bytes
// per channel, published and handed to subscribers. LcmBus is the production one (lcm_bus.hpp);
// FakeBus (fake_bus.hpp) delivers in process, so a test steps the daemon tick by tick without
// sockets; replay drives the daemon on a log-backed bus (replay.cpp).
#pragma once

#include <functional>
#include <string>

namespace dvf_rt {

class Bus {
 public:
  // The bytes of one message, called on the thread that calls handle().
  using Handler = std::function<void(const void* data, int size)>;

  virtual ~Bus() = default;
  // `queue`: messages that may wait for handle() before the bus drops newer ones [-].
  virtual void subscribe(const std::string& channel, Handler handler, int queue) = 0;
  // False when the message could not be sent.
  virtual bool publish(const std::string& channel, const void* data, int size) = 0;
  // Hands waiting messages to their handlers, waiting up to `timeout_ms` for the first.
  virtual void handle(int timeout_ms) = 0;
};

}  // namespace dvf_rt
