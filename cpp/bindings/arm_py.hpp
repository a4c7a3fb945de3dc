// The arm model as Python sees it: the model with its own workspace.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "dvf_rt/arm/arm_model.hpp"

namespace dvf_rt {

struct PyArm {
  ArmModel arm;
  DeviceDataPtr data;
  explicit PyArm(ArmModel a) : arm(std::move(a)), data(make_device_data(arm.chain())) {}
};

// n finite values from a Python sequence, as a joint vector; ValueError naming `where`.
VecX py_joints(const pybind11::handle& obj, int n, const std::string& where);

}  // namespace dvf_rt
