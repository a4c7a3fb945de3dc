// The bus on LCM (lcm::LCM underneath; its header stays in lcm_bus.cpp).
#pragma once

#include <memory>
#include <string>

#include "dvf_rt/daemon/bus.hpp"

namespace dvf_rt {

class LcmBus final : public Bus {
 public:
  // Throws std::runtime_error, saying what to do, when LCM cannot start on `url`.
  explicit LcmBus(const std::string& url);
  ~LcmBus() override;
  void subscribe(const std::string& channel, Handler handler, int queue) override;
  bool publish(const std::string& channel, const void* data, int size) override;
  void handle(int timeout_ms) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dvf_rt
