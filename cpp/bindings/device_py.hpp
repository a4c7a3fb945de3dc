// The device model as Python sees it: the model with its own workspace.
#pragma once

#include <memory>

#include "dvf_rt/device.hpp"

namespace dvf_rt {

struct PyDevice {
  DeviceModel model;
  std::unique_ptr<DeviceData> data;
  explicit PyDevice(DeviceModel m)
      : model(std::move(m)), data(std::make_unique<DeviceData>(model)) {}
};

}  // namespace dvf_rt
