// A constructor's keyword defaults, each spelled once: Defaults::arg gives the keyword
// argument with its default and enters that default in a dict, which the class exposes as
// DEFAULTS (for the peers' and the scenario's options), so that the two cannot differ.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

class Defaults {
 public:
  template <typename T>
  pybind11::arg_v arg(const char* name, const T& value) {
    by_name_[name] = pybind11::cast(value);
    return pybind11::arg_v(name, value);
  }
  // A 3-vector's default is a tuple in DEFAULTS (hashable, as a dataclass field's must be).
  pybind11::arg_v arg(const char* name, const Vec3& value) {
    by_name_[name] = pybind11::make_tuple(value.x(), value.y(), value.z());
    return pybind11::arg_v(name, value);
  }
  // The DEFAULTS property's getter: a copy of the defaults entered, by name (in no set order:
  // the arguments of one call are evaluated in an order C++ leaves open).
  auto getter() const {
    return [d = by_name_](const pybind11::object&) { return pybind11::dict(d.attr("copy")()); };
  }

 private:
  pybind11::dict by_name_;
};

}  // namespace dvf_rt
