// What a reference source hands the controller each cycle: the reference configuration on the
// constraint, its velocity (eq. 12) and the allowable screws there (eqs. 13-15).
#pragma once

#include <cstdint>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/math/compliance.hpp"

namespace dvf_rt {

struct Reference {
  SE3 g_d;
  Vec6 V_d = Vec6::Zero();  // spatial, eq. 12
  ScrewSet screws;          // allowable screws, spatial frame, c_i = 1
  uint32_t status = kOk;
};

}  // namespace dvf_rt
