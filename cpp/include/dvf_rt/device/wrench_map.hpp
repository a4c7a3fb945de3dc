// The device-to-proxy mapping of the test bed: the stylus wrench seen by the proxy.
#pragma once

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// Maps the stylus-frame wrench F_S to the proxy's tool frame T: with R_WB the rotation from
// the device base B to the proxy's world W (identity: parallel axes, as in the paper) and
// `scale` the force scale, F_T = scale (R_WT^T R_WB R_BS m, R_WT^T R_WB R_BS f).
Vec6 map_wrench_to_proxy(const Vec6& F_S, const SE3& X_BS, const SE3& X_WT, const Mat3& R_WB,
                         double scale) noexcept;

}  // namespace dvf_rt
