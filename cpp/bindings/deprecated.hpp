// The Python names renamed to carry their frames (g -> X_WT, g_d -> X_WD, V_d -> V_WD,
// F_b -> F_T): the old ones work for one release and warn.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace dvf_rt {

// Raises DeprecationWarning "<where>: <old> is deprecated, use <now>" at the caller's line.
inline void warn_renamed(const char* where, const char* old_name, const char* new_name) {
  const std::string text = std::string(where) + ": " + old_name + " is deprecated, use " + new_name;
  if (PyErr_WarnEx(PyExc_DeprecationWarning, text.c_str(), 1) < 0) {
    throw pybind11::error_already_set();
  }
}

// A read-only property under its old name: warns, then reads the new one.
template <typename Class>
void def_renamed(Class& cls, const char* old_name, const char* new_name) {
  const std::string where = pybind11::str(cls.attr("__name__"));
  cls.def_property_readonly(
      old_name,
      [where, old_name, new_name](const pybind11::object& self) {
        warn_renamed(where.c_str(), old_name, new_name);
        return self.attr(new_name);
      },
      (std::string("Deprecated: ") + new_name + ".").c_str());
}

}  // namespace dvf_rt
