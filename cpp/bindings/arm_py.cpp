// Python bindings of arm/arm_model.hpp and arm/twist_to_joints.hpp.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "defaults.hpp"
#include "dvf_rt/arm/arm_model.hpp"
#include "dvf_rt/arm/twist_to_joints.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

namespace {

struct PyArm {
  ArmModel arm;
  DeviceDataPtr data;
  explicit PyArm(ArmModel a) : arm(std::move(a)), data(make_device_data(arm.chain())) {}
};

// n finite values, as a joint vector.
VecX joints(const py::handle& obj, int n, const std::string& where) {
  const cv::Array a = cv::as_array(obj, where);
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(where + ": expected shape (" + std::to_string(n) + ",), got " +
                          cv::shape_str(a));
  }
  const VecX v = Eigen::Map<const VecX>(a.data(), n);
  check_finite(v, where);
  return v;
}

Mat6X jacobian(const py::handle& obj, int n, const std::string& where) {
  const cv::Array a = cv::as_array(obj, where);
  if (a.ndim() != 2 || a.shape(0) != 6 || a.shape(1) != n) {
    throw py::value_error(where + ": expected shape (6, " + std::to_string(n) + "), got " +
                          cv::shape_str(a));
  }
  const Mat6X J =
      Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(a.data(), 6, n);
  check_finite(J, where);
  return J;
}

}  // namespace

void bind_arm(py::module_& m) {
  py::class_<PyArm>(m, "ArmModel",
                    "An arm from a URDF (KDL): the chain from `base` to `tool_link`, the tool "
                    "X_ET on it, and the acceleration [rad/s^2] and jerk [rad/s^3] limits a "
                    "URDF lacks.")
      .def(py::init([](const std::string& urdf, const std::string& base,
                       const std::string& tool_link, const py::object& acceleration,
                       const py::object& jerk, const py::object& X_ET) {
             DeviceModel chain = DeviceModel::from_urdf_file(urdf, base, tool_link);
             const int n = chain.dof();
             return new PyArm(ArmModel(std::move(chain), cv::pose(X_ET, "ArmModel: X_ET"),
                                       joints(acceleration, n, "ArmModel: acceleration"),
                                       joints(jerk, n, "ArmModel: jerk")));
           }),
           py::arg("urdf_path"), py::arg("base"), py::arg("tool_link"), py::arg("acceleration"),
           py::arg("jerk"), py::arg("X_ET") = Mat4(Mat4::Identity()))
      .def_property_readonly("dof", [](const PyArm& a) { return a.arm.dof(); })
      .def_property_readonly("joint_names",
                             [](const PyArm& a) { return a.arm.chain().joint_names(); })
      .def_property_readonly("lower", [](const PyArm& a) { return a.arm.limits().lower; })
      .def_property_readonly("upper", [](const PyArm& a) { return a.arm.limits().upper; })
      .def_property_readonly("velocity", [](const PyArm& a) { return a.arm.limits().velocity; })
      .def_property_readonly("acceleration",
                             [](const PyArm& a) { return a.arm.limits().acceleration; })
      .def_property_readonly("jerk", [](const PyArm& a) { return a.arm.limits().jerk; })
      .def_property_readonly("X_ET", [](const PyArm& a) { return a.arm.X_ET().matrix(); })
      .def(
          "tool_pose",
          [](PyArm& a, const py::object& q) {
            return arm_tool_pose(a.arm, *a.data, joints(q, a.arm.dof(), "ArmModel.tool_pose: q"))
                .matrix();
          },
          py::arg("q"), "X_WT = FK(q) X_ET, 4 x 4.")
      .def(
          "tool_jacobian",
          [](PyArm& a, const py::object& q) {
            Mat6X J(6, a.arm.dof());
            arm_tool_jacobian(a.arm, *a.data, joints(q, a.arm.dof(), "ArmModel.tool_jacobian: q"),
                              &J);
            return J;
          },
          py::arg("q"), "The tool's body Jacobian J_T (V^b_T = J_T qd, rotation first).");

  const TwistToJointsConfig kSolve{};
  Defaults solve;
  py::class_<JointCommand>(m, "JointCommand", "One tick's joint velocities.")
      .def_readonly("qd", &JointCommand::qd, "[rad/s]")
      .def_readonly("scale", &JointCommand::scale, "s: J_T qd = s V_T")
      .def_readonly("scale_cap", &JointCommand::scale_cap,
                    "the largest s that can still level off at 1 (the jerk limits)")
      .def_readonly("saturated", &JointCommand::saturated, "joints at a bound")
      .def_readonly("bend", &JointCommand::bend, "|J qd off the line of V| / |V|")
      .def_readonly("status", &JointCommand::status);
  py::class_<TwistToJoints>(m, "TwistToJoints",
                            "The tool's twist to joint velocities by saturation in the null "
                            "space: the twist's direction kept, its magnitude scaled to the "
                            "joints' limits this tick.")
      .def(py::init([](const PyArm& arm, double dt, double centering_gain, double centering_accel,
                       double singular_threshold, double direction_tolerance) {
             TwistToJointsConfig c;
             c.dt = dt;
             c.centering_gain = centering_gain;
             c.centering_accel = centering_accel;
             c.singular_threshold = singular_threshold;
             c.direction_tolerance = direction_tolerance;
             return new TwistToJoints(arm.arm, c);
           }),
           py::arg("arm"), solve.arg("dt", kSolve.dt),
           solve.arg("centering_gain", kSolve.centering_gain),
           solve.arg("centering_accel", kSolve.centering_accel),
           solve.arg("singular_threshold", kSolve.singular_threshold),
           solve.arg("direction_tolerance", kSolve.direction_tolerance), py::keep_alive<1, 2>())
      .def_property_readonly_static("DEFAULTS", solve.getter(), "The constructor's defaults.")
      .def(
          "solve",
          [](TwistToJoints& s, const py::object& J_T, const py::object& q,
             const py::object& qd_prev, const py::object& qdd_prev, const py::object& V_T) {
            const int n = static_cast<int>(s.lower_bound().size());
            return s.solve(jacobian(J_T, n, "TwistToJoints.solve: J_T"),
                           joints(q, n, "TwistToJoints.solve: q"),
                           joints(qd_prev, n, "TwistToJoints.solve: qd_prev"),
                           joints(qdd_prev, n, "TwistToJoints.solve: qdd_prev"),
                           cv::vector<6>(V_T, "TwistToJoints.solve: V_T"));
          },
          py::arg("J_T"), py::arg("q"), py::arg("qd_prev"), py::arg("qdd_prev"), py::arg("V_T"),
          "This tick's command (a copy).")
      .def_property_readonly("lower_bound", &TwistToJoints::lower_bound,
                             "this tick's velocity bounds [rad/s]")
      .def_property_readonly("upper_bound", &TwistToJoints::upper_bound);
}

}  // namespace dvf_rt
