// Python bindings of compliance.hpp (paper eqs. 16-18, Table 1). Screws are rows (m, 6).
#include "bindings.hpp"
#include "convert.hpp"
#include "dvf_rt/math/compliance.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

namespace {

using RowScrews = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

// An (m, 6) array of screws; a single 6-vector is one screw.
Eigen::MatrixXd screw_rows(const py::handle& obj, const std::string& where) {
  const cv::Array a = cv::as_array(obj, where);
  if (a.ndim() == 1 && a.shape(0) == 6) return cv::vector<6>(obj, where).transpose();
  if (a.ndim() != 2 || a.shape(1) != 6) {
    throw py::value_error(where + ": expected shape (m, 6), got " + cv::shape_str(a));
  }
  Eigen::MatrixXd S = Eigen::Map<const RowScrews>(a.data(), a.shape(0), 6);
  check_finite(S, where);
  return S;
}

RowScrews rows_of(const ScrewSet& set) { return set.S.leftCols(set.size).transpose(); }

RowScrews rows_of(const Eigen::MatrixXd& basis) { return basis.transpose(); }

Mat6 compliance_matrix(const py::handle& obj, const std::string& where) {
  const Mat6 C = cv::matrix<6, 6>(obj, where);
  if ((C - C.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, C.cwiseAbs().maxCoeff())) {
    throw py::value_error(where + ": not symmetric; a compliance matrix is symmetric PSD");
  }
  return C;
}

}  // namespace

void bind_compliance(py::module_& m) {
  m.def(
      "compliance_from_screws",
      [](const py::object& S, const py::object& c, bool require_independent) {
        const Eigen::MatrixXd rows = screw_rows(S, "compliance_from_screws: S");
        Eigen::VectorXd cv_;
        if (c.is_none()) {
          cv_ = Eigen::VectorXd::Ones(rows.rows());
        } else {
          const cv::Array a = cv::as_array(c, "compliance_from_screws: c");
          if (a.ndim() != 1) {
            throw py::value_error("compliance_from_screws: c: expected shape (m,), got " +
                                  cv::shape_str(a));
          }
          cv_ = Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
        }
        return compliance(make_screw_set(rows, cv_, require_independent, "compliance_from_screws"));
      },
      py::arg("S"), py::arg("c") = py::none(), py::arg("require_independent") = true,
      "C = sum_i c_i S_i S_i^T (eq. 16) from screws S (m, 6) and compliances c (m,), "
      "default all 1.");
  m.def(
      "compliance_change_frame",
      [](const py::object& C, const py::object& g) {
        return compliance_change_frame(compliance_matrix(C, "compliance_change_frame: C"),
                                       cv::pose(g, "compliance_change_frame: g"));
      },
      py::arg("C"), py::arg("g"),
      "C^a = Ad_g C^b Ad_g^T for dX^a = Ad_g dX^b (eq. 18 as corrected in MATH.md).");
  m.def(
      "numerical_rank",
      [](const py::object& M, double tol) {
        const cv::Array a = cv::as_array(M, "numerical_rank: M");
        if (a.ndim() != 2) throw py::value_error("numerical_rank: M: expected a 2-d array");
        const Eigen::MatrixXd A = Eigen::Map<
            const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            a.data(), a.shape(0), a.shape(1));
        check_finite(A, "numerical_rank: M");
        return numerical_rank(A, tol);
      },
      py::arg("M"), py::arg("tol") = 1e-9, "Singular values above tol * the largest.");
  m.def(
      "allowable_subspace",
      [](const py::object& C, double tol) {
        return rows_of(allowable_subspace(compliance_matrix(C, "allowable_subspace: C"), tol));
      },
      py::arg("C"), py::arg("tol") = 1e-9, "Orthonormal rows spanning range(C): allowed twists.");
  m.def(
      "constrained_subspace",
      [](const py::object& C, double tol) {
        return rows_of(constrained_subspace(compliance_matrix(C, "constrained_subspace: C"), tol));
      },
      py::arg("C"), py::arg("tol") = 1e-9,
      "Orthonormal rows spanning null(C): wrenches that produce no twist.");
  m.def(
      "screw_intersection",
      [](const py::object& A, const py::object& B, double tol) {
        return rows_of(screw_intersection(screw_rows(A, "screw_intersection: A").transpose(),
                                          screw_rows(B, "screw_intersection: B").transpose(), tol));
      },
      py::arg("A"), py::arg("B"), py::arg("tol") = 1e-9,
      "Orthonormal rows spanning span(A) & span(B): motions both primitives allow.");
  m.def(
      "screw_sum",
      [](const py::object& A, const py::object& B, double tol) {
        return rows_of(screw_sum(screw_rows(A, "screw_sum: A").transpose(),
                                 screw_rows(B, "screw_sum: B").transpose(), tol));
      },
      py::arg("A"), py::arg("B"), py::arg("tol") = 1e-9,
      "Orthonormal rows spanning span(A) + span(B), redundancy removed.");
  m.def(
      "unit_screw",
      [](const py::object& S) { return unit_screw(cv::vector<6>(S, "unit_screw: S")); },
      py::arg("S"), "Scaled to |psi| = 1, or |q| = 1 for a pure translation.");

  m.def(
      "unit_screw_at",
      [](const py::object& S, const py::object& g) {
        return unit_screw_at(cv::vector<6>(S, "unit_screw_at: S"), cv::pose(g, "unit_screw_at: g"));
      },
      py::arg("S"), py::arg("g"), "Scaled so that the point of g moves at unit speed.");

  // Primitives (Table 1), spatial frame, as rows.
  m.def(
      "screws_fixed_configuration",
      [](const py::object& g_d, const py::object& g) {
        return rows_of(screws_fixed_configuration(cv::pose(g_d, "screws_fixed_configuration: g_d"),
                                                  cv::pose(g, "screws_fixed_configuration: g"),
                                                  1.0));
      },
      py::arg("g_d"), py::arg("g"), "Table 1: S = log(g_d^-1 g) as a unit screw (none at g_d).");
  m.def(
      "screws_trajectory_tracking",
      [](const py::object& V_d, const py::object& g_d, const py::object& g) {
        return rows_of(
            screws_trajectory_tracking(cv::vector<6>(V_d, "screws_trajectory_tracking: V_d"),
                                       cv::pose(g_d, "screws_trajectory_tracking: g_d"),
                                       cv::pose(g, "screws_trajectory_tracking: g"), 1.0, 1.0));
      },
      py::arg("V_d"), py::arg("g_d"), py::arg("g"),
      "Table 1: S1 = V_d, S2 = log(g_d^-1 g), unit, zero and parallel ones dropped.");
  m.def(
      "screw_rotation_about_line",
      [](const py::object& s, const py::object& r) {
        return screw_rotation_about_line(cv::vector<3>(s, "screw_rotation_about_line: s"),
                                         cv::vector<3>(r, "screw_rotation_about_line: r"));
      },
      py::arg("s"), py::arg("r"), "Table 1: S = (s, r x s).");
  m.def(
      "screws_plane",
      [](const py::object& v1, const py::object& v2, const py::object& r) {
        const Vec3 a = cv::vector<3>(v1, "screws_plane: v1");
        const Vec3 b = cv::vector<3>(v2, "screws_plane: v2");
        if (a.cross(b).norm() <= 1e-12 * a.norm() * b.norm() || a.norm() == 0.0) {
          throw py::value_error(
              "screws_plane: v1 and v2 are parallel or zero; they must span "
              "the plane");
        }
        return rows_of(screws_plane(a, b, cv::vector<3>(r, "screws_plane: r"), 1.0, 1.0));
      },
      py::arg("v1"), py::arg("v2"), py::arg("r"),
      "Table 1: (0, v1), (0, v2), (n, r x n) with n the plane's normal.");
  m.def(
      "screws_surface",
      [](const py::object& g_d) {
        return rows_of(screws_surface(cv::pose(g_d, "screws_surface: g_d"), 1.0, 1.0));
      },
      py::arg("g_d"), "The sphere set: (0, r_x), (0, r_y), (r_z, p_d x r_z).");
  m.def(
      "screws_line",
      [](const py::object& s, const py::object& r, bool allow_roll) {
        const Vec3 d = cv::vector<3>(s, "screws_line: s");
        if (d.norm() == 0.0) throw py::value_error("screws_line: s is zero; expected a direction");
        return rows_of(screws_line(d, cv::vector<3>(r, "screws_line: r"), allow_roll, 1.0, 1.0));
      },
      py::arg("s"), py::arg("r"), py::arg("allow_roll") = true,
      "Stay on a line: slide along s through r, optionally roll about it.");
  m.def(
      "screws_remote_center",
      [](const py::object& center, const py::object& shaft) {
        const Vec3 d = cv::vector<3>(shaft, "screws_remote_center: shaft");
        if (d.norm() == 0.0) {
          throw py::value_error("screws_remote_center: shaft is zero; expected a direction");
        }
        return rows_of(screws_remote_center(cv::vector<3>(center, "screws_remote_center: center"),
                                            d, 1.0, 1.0));
      },
      py::arg("center"), py::arg("shaft"),
      "Remote centre of motion: pivot about three axes through center, insert along shaft.");
}

}  // namespace dvf_rt
