#include "dvf_rt/device/wrench_map.hpp"

namespace dvf_rt {

Vec6 map_wrench_to_proxy(const Vec6& F_S, const SE3& X_BS, const SE3& X_WT, const Mat3& R_WB,
                         double scale) noexcept {
  const Mat3 R_TS = X_WT.R.transpose() * R_WB * X_BS.R;
  Vec6 F_T;
  F_T << R_TS * F_S.head<3>(), R_TS * F_S.tail<3>();
  return scale * F_T;
}

}  // namespace dvf_rt
