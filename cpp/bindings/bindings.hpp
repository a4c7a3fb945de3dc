// One registration function per header of the public C++ API.
#pragma once

#include <pybind11/pybind11.h>

#include <cmath>
#include <limits>
#include <string>

namespace dvf_rt {

// Python overrides (Curve, Surface subclasses) are called from C++ code that may not throw
// (the real-time cycle is noexcept). An override that raises is answered with NaN, which the
// C++ side flags and survives; the first error is kept and raised again as RuntimeError once
// the C++ call returns to Python (raise_kept_python_error after each such call).
void keep_python_error(const std::string& where, const char* what) noexcept;
void raise_kept_python_error();

// f() under the GIL, or `fallback` when it raises (the error kept).
template <typename R, typename F>
R call_python_override(const char* where, const R& fallback, const F& f) noexcept {
  pybind11::gil_scoped_acquire gil;
  try {
    return f();
  } catch (const std::exception& e) {
    keep_python_error(where, e.what());
  }
  return fallback;
}

void bind_se3(pybind11::module_& m);
void bind_compliance(pybind11::module_& m);
void bind_reference(pybind11::module_& m);
void bind_controller(pybind11::module_& m);
void bind_device(pybind11::module_& m);
void bind_cycle(pybind11::module_& m);
void bind_contract(pybind11::module_& m);
void bind_arm(pybind11::module_& m);

}  // namespace dvf_rt
