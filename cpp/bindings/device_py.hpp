// The device model as Python sees it: the model with its own workspace.
#pragma once

#include <memory>

#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

struct PyDevice {
  DeviceModel model;
  DeviceDataPtr data;
  explicit PyDevice(DeviceModel m) : model(std::move(m)), data(make_device_data(model)) {}
};

}  // namespace dvf_rt
