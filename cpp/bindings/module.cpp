// dvf_rt.core: the C++ core bound to Python. LCM stays out of this module.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "dvf_rt/common/version.hpp"

namespace dvf_rt {
namespace {
thread_local std::string g_kept_error;
}  // namespace

void keep_python_error(const std::string& where, const char* what) noexcept {
  try {
    if (g_kept_error.empty()) g_kept_error = where + " raised: " + what;
  } catch (...) {  // out of memory while keeping the message: the NaN is flagged all the same
  }
}

void raise_kept_python_error() {
  if (g_kept_error.empty()) return;
  const std::string message = std::move(g_kept_error);
  g_kept_error.clear();
  throw std::runtime_error(message);
}

}  // namespace dvf_rt

PYBIND11_MODULE(core, m) {
  m.doc() = "dvf_rt core: SE(3) dynamic virtual fixture (C++, Eigen, Orocos KDL)";
  m.attr("__version__") = dvf_rt::version();
  m.def(
      "build_info",
      [] {
        return std::map<std::string, std::string>{{"dvf_rt", dvf_rt::version()},
                                                  {"eigen", dvf_rt::eigen_version()},
                                                  {"kdl", dvf_rt::kdl_version()},
                                                  {"pybind11", PYBIND11_VERSION_STR}};
      },
      "Versions of the core and the libraries it was built with.");
  dvf_rt::bind_se3(m);
  dvf_rt::bind_compliance(m);
  dvf_rt::bind_reference(m);
  dvf_rt::bind_arm(m);  // before simulate, whose defaults include an ArmServo
  dvf_rt::bind_controller(m);
  dvf_rt::bind_device(m);
  dvf_rt::bind_cycle(m);
  dvf_rt::bind_contract(m);
}
