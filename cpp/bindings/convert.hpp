// numpy <-> fixed-size Eigen conversion with the checks the Python API promises:
// wrong shape, non-numeric or non-finite input raises ValueError naming the argument.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt::py_convert {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The argument as a C-contiguous float64 array; ValueError if it cannot be one.
inline Array as_array(const py::handle& obj, const std::string& where) {
  if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj) || obj.is_none()) {
    throw py::value_error(where + ": expected a numeric array, got " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  }
  Array a = Array::ensure(obj);
  if (!a) {
    throw py::value_error(where + ": expected a numeric array, got " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  }
  return a;
}

inline std::string shape_str(const Array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += std::to_string(a.shape(i));
    s += (a.ndim() == 1 || i + 1 < a.ndim()) ? "," : "";
    if (i + 1 < a.ndim()) s += " ";
  }
  return s + ")";
}

// Fixed-size vector of length N.
template <int N>
Eigen::Matrix<double, N, 1> vector(const py::handle& obj, const std::string& where) {
  const Array a = as_array(obj, where);
  if (a.ndim() != 1 || a.shape(0) != N) {
    throw py::value_error(where + ": expected shape (" + std::to_string(N) + ",), got " +
                          shape_str(a));
  }
  Eigen::Matrix<double, N, 1> v = Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
  check_finite(v, where);
  return v;
}

// Fixed-size R x C matrix.
template <int R, int C>
Eigen::Matrix<double, R, C> matrix(const py::handle& obj, const std::string& where) {
  const Array a = as_array(obj, where);
  if (a.ndim() != 2 || a.shape(0) != R || a.shape(1) != C) {
    throw py::value_error(where + ": expected shape (" + std::to_string(R) + ", " +
                          std::to_string(C) + "), got " + shape_str(a));
  }
  Eigen::Matrix<double, R, C> M =
      Eigen::Map<const Eigen::Matrix<double, R, C, (C == 1 ? Eigen::ColMajor : Eigen::RowMajor)>>(
          a.data());
  check_finite(M, where);
  return M;
}

// A (n, *shape) float64 array holding the row-major values v (n rows).
inline py::array_t<double> table(const std::vector<double>& v, long n,
                                 std::vector<py::ssize_t> shape) {
  shape.insert(shape.begin(), n);
  py::array_t<double> out(shape);
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

inline Mat3 rotation(const py::handle& obj, const std::string& where) {
  const Mat3 R = matrix<3, 3>(obj, where);
  check_rotation(R, where);
  return R;
}

inline SE3 pose(const py::handle& obj, const std::string& where) {
  const Mat4 g = matrix<4, 4>(obj, where);
  check_pose(g, where);
  return SE3::from_matrix(g);
}

}  // namespace dvf_rt::py_convert
