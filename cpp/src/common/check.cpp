#include "dvf_rt/common/check.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dvf_rt {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void check_finite(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& where) {
  for (Eigen::Index j = 0; j < M.cols(); ++j) {
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      if (!std::isfinite(M(i, j))) {
        std::ostringstream msg;
        msg << where << ": entry ";
        if (M.cols() == 1) {
          msg << i;
        } else {
          msg << "(" << i << ", " << j << ")";
        }
        msg << " is " << M(i, j) << "; expected a finite number";
        throw std::invalid_argument(msg.str());
      }
    }
  }
}

void check_rotation(const Mat3& R, const std::string& where) {
  check_finite(R, where);
  const double orth = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  if (orth > kRotationTolerance || std::abs(det - 1.0) > kRotationTolerance) {
    std::ostringstream msg;
    msg << where << ": not a rotation matrix (max |R^T R - I| = " << orth << ", det = " << det
        << "); expected an orthonormal matrix with det +1 within " << kRotationTolerance;
    throw std::invalid_argument(msg.str());
  }
}

void check_pose(const Mat4& g, const std::string& where) {
  check_finite(g, where);
  const double bottom = (g.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (bottom > kRotationTolerance) {
    std::ostringstream msg;
    msg << where << ": last row is (" << g.row(3) << "); expected (0 0 0 1) in a homogeneous "
        << "transformation within " << kRotationTolerance;
    throw std::invalid_argument(msg.str());
  }
  check_rotation(g.topLeftCorner<3, 3>(), where + " (rotation block)");
}

}  // namespace dvf_rt
