// dvf_rt.core: the C++ core bound to Python. LCM stays out of this module.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <string>

#include "bindings.hpp"
#include "dvf_rt/common/version.hpp"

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
  dvf_rt::bind_controller(m);
  dvf_rt::bind_device(m);
}
