// Python bindings of se3.hpp (paper eqs. 1-11, 25). Thin: convert, check, call.
#include <cmath>

#include "bindings.hpp"
#include "convert.hpp"
#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

namespace {

// Skew-symmetry check for vee(): relative tolerance on the symmetric part.
void check_skew(const Mat3& M, const std::string& where) {
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  const double sym = (M + M.transpose()).cwiseAbs().maxCoeff();
  if (sym > 1e-9 * scale) {
    throw py::value_error(where + ": not skew-symmetric (max |M + M^T| = " + std::to_string(sym) +
                          "); expected an element of so(3)");
  }
}

size_t leading_dim(const py::handle& obj, const std::string& where) {
  const cv::Array a = cv::as_array(obj, where);
  return a.ndim() >= 1 ? static_cast<size_t>(a.shape(0)) : 0;
}

}  // namespace

void bind_se3(py::module_& m) {
  m.def(
      "hat",
      [](const py::object& x) -> py::object {
        if (leading_dim(x, "hat: x") == 6) return py::cast(hat(cv::vector<6>(x, "hat: x")));
        return py::cast(Mat3(hat(cv::vector<3>(x, "hat: x"))));
      },
      py::arg("x"),
      "Cross-product matrix of a 3-vector (3x3), or the 4x4 matrix [[psi^, q], [0, 0]] of a "
      "6-vector (psi, q), eq. 1.");
  m.def(
      "vee",
      [](const py::object& M) -> py::object {
        if (leading_dim(M, "vee: M") == 4) {
          const Mat4 A = cv::matrix<4, 4>(M, "vee: M");
          check_skew(A.topLeftCorner<3, 3>(), "vee: M (rotation block)");
          if (A.row(3).cwiseAbs().maxCoeff() != 0.0) {
            throw py::value_error("vee: M: last row must be zero in an element of se(3)");
          }
          return py::cast(vee(A));
        }
        const Mat3 A = cv::matrix<3, 3>(M, "vee: M");
        check_skew(A, "vee: M");
        return py::cast(Vec3(vee(A)));
      },
      py::arg("M"), "Inverse of hat: a 3x3 skew matrix to a 3-vector, a 4x4 se(3) matrix to 6.");
  m.def(
      "so3_exp", [](const py::object& psi) { return so3_exp(cv::vector<3>(psi, "so3_exp: psi")); },
      py::arg("psi"), "Rodrigues' formula, eq. 6.");
  m.def(
      "so3_log", [](const py::object& R) { return so3_log(cv::rotation(R, "so3_log: R")); },
      py::arg("R"), "Rotation vector psi, |psi| in [0, pi] (eq. 9 corrected).");
  m.def(
      "so3_left_jacobian",
      [](const py::object& psi) {
        return so3_left_jacobian(cv::vector<3>(psi, "so3_left_jacobian: psi"));
      },
      py::arg("psi"), "A(psi) of eq. 8.");
  m.def(
      "so3_left_jacobian_inv",
      [](const py::object& psi) {
        return so3_left_jacobian_inv(cv::vector<3>(psi, "so3_left_jacobian_inv: psi"));
      },
      py::arg("psi"), "A(psi)^-1.");
  m.def(
      "so3_project",
      [](const py::object& M) { return so3_project(cv::matrix<3, 3>(M, "so3_project: M")); },
      py::arg("M"), "Nearest rotation matrix (polar decomposition).");
  m.def(
      "se3_exp",
      [](const py::object& X) { return se3_exp(cv::vector<6>(X, "se3_exp: X")).matrix(); },
      py::arg("X"), "exp of X = (psi, q) as a 4x4 pose, eqs. 7-8.");
  m.def(
      "se3_log", [](const py::object& g) { return se3_log(cv::pose(g, "se3_log: g")); },
      py::arg("g"), "log of a 4x4 pose as (psi, q), eq. 10.");
  m.def(
      "se3_inv", [](const py::object& g) { return cv::pose(g, "se3_inv: g").inverse().matrix(); },
      py::arg("g"), "Inverse pose.");
  m.def(
      "rotation_from_rpy",
      [](const py::object& rpy) {
        return rotation_from_rpy(cv::vector<3>(rpy, "rotation_from_rpy: rpy"));
      },
      py::arg("rpy"), "Rz(yaw) Ry(pitch) Rx(roll): the orientation of configuration files.");
  m.def(
      "adjoint", [](const py::object& g) { return adjoint(cv::pose(g, "adjoint: g")); },
      py::arg("g"), "Ad_g = [[R, 0], [p^ R, R]], eq. 4.");
  m.def(
      "dual_adjoint",
      [](const py::object& g) { return dual_adjoint(cv::pose(g, "dual_adjoint: g")); },
      py::arg("g"), "Ad*_g = Ad_g^T (eq. 5 corrected).");
  m.def(
      "ad", [](const py::object& X) { return ad(cv::vector<6>(X, "ad: X")); }, py::arg("X"),
      "ad_X = [[w^, 0], [v^, w^]], eq. 4.");
  m.def(
      "se3_norm",
      [](const py::object& x) {
        if (leading_dim(x, "se3_norm: x") == 4) return se3_norm(cv::pose(x, "se3_norm: g"));
        return se3_norm(cv::vector<6>(x, "se3_norm: X"));
      },
      py::arg("x"),
      "||g||_G of a 4x4 pose, or ||X|| = 1/2 sqrt(2 psi.psi + q.q) of a 6-vector, eq. 11.");
  m.def(
      "dexp_inv",
      [](const py::object& X) {
        const Vec6 x = cv::vector<6>(X, "dexp_inv: X");
        if (x.head<3>().norm() >= 2.0 * M_PI) {
          throw py::value_error("dexp_inv: X: |psi| = " + std::to_string(x.head<3>().norm()) +
                                " >= 2 pi, where B_X is singular; expected |psi| < 2 pi");
        }
        return dexp_inv(x);
      },
      py::arg("X"), "B_X of eq. 25: d/dt log(e) = B_X V_e for e' = e V_e.");
}

}  // namespace dvf_rt
