// The device-to-proxy mapping of the test bed: the stylus wrench seen by the proxy.
#pragma once

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// Maps a stylus-frame wrench to the proxy's body frame: with R_map the rotation from the
// device base to the proxy's world (identity: parallel axes, as in the paper) and `scale` the
// force scale, F^b_proxy = scale (R_p^T R_map R_s m, R_p^T R_map R_s f).
Vec6 map_wrench_to_proxy(const Vec6& F_b_stylus, const SE3& g_stylus, const SE3& g_proxy,
                         const Mat3& R_map, double scale);

}  // namespace dvf_rt
