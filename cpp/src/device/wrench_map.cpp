#include "dvf_rt/device/wrench_map.hpp"

namespace dvf_rt {

Vec6 map_wrench_to_proxy(const Vec6& F_b_stylus, const SE3& g_stylus, const SE3& g_proxy,
                         const Mat3& R_map, double scale) {
  const Mat3 R = g_proxy.R.transpose() * R_map * g_stylus.R;
  Vec6 F;
  F << R * F_b_stylus.head<3>(), R * F_b_stylus.tail<3>();
  return scale * F;
}

}  // namespace dvf_rt
