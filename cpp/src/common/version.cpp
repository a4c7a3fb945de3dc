#include "dvf_rt/common/version.hpp"

#include <Eigen/Core>

#define DVF_STR2(x) #x
#define DVF_STR(x) DVF_STR2(x)

namespace dvf_rt {

const char* version() { return DVF_RT_VERSION; }

const char* eigen_version() {
  return DVF_STR(EIGEN_WORLD_VERSION) "." DVF_STR(EIGEN_MAJOR_VERSION) "." DVF_STR(
      EIGEN_MINOR_VERSION);
}

const char* kdl_version() { return DVF_KDL_VERSION; }

}  // namespace dvf_rt
