// Reference sources from Python objects: a Surface, a Curve, or a fixed 4x4 pose with screws.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "dvf_rt/math/compliance.hpp"
#include "dvf_rt/sim/simulator.hpp"

namespace dvf_rt {

// (m, 6) allowable screws, spatial frame, c_i = 1 (None: no screws).
ScrewSet screw_set_from(const pybind11::object& S, const std::string& where);
// A factory of reference sources for `env`; the object must outlive what it makes.
SourceFactory source_factory(const pybind11::object& env, const pybind11::object& screws);

}  // namespace dvf_rt
