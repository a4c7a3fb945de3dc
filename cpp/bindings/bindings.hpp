// One registration function per header of the public C++ API.
#pragma once

#include <pybind11/pybind11.h>

namespace dvf_rt {

void bind_se3(pybind11::module_& m);
void bind_compliance(pybind11::module_& m);
void bind_reference(pybind11::module_& m);
void bind_controller(pybind11::module_& m);
void bind_device(pybind11::module_& m);

}  // namespace dvf_rt
