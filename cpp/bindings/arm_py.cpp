// Python bindings of arm/arm_model.hpp and arm/twist_to_joints.hpp.
#include "arm_py.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "defaults.hpp"
#include "dvf_rt/arm/arm_model.hpp"
#include "dvf_rt/arm/twist_to_joints.hpp"
#include "dvf_rt/arm/workspace.hpp"
#include "dvf_rt/control/servo_model.hpp"
#include "dvf_rt/sim/arm_sim.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

VecX py_joints(const py::handle& obj, int n, const std::string& where) {
  const cv::Array a = cv::as_array(obj, where);
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(where + ": expected shape (" + std::to_string(n) + ",), got " +
                          cv::shape_str(a));
  }
  const VecX v = Eigen::Map<const VecX>(a.data(), n);
  check_finite(v, where);
  return v;
}

namespace {

VecX joints(const py::handle& obj, int n, const std::string& where) {
  return py_joints(obj, n, where);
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
                       double singular_threshold, double direction_tolerance,
                       double position_margin) {
             TwistToJointsConfig c;
             c.dt = dt;
             c.centering_gain = centering_gain;
             c.centering_accel = centering_accel;
             c.singular_threshold = singular_threshold;
             c.direction_tolerance = direction_tolerance;
             c.position_margin = position_margin;
             return new TwistToJoints(arm.arm, c);
           }),
           py::arg("arm"), solve.arg("dt", kSolve.dt),
           solve.arg("centering_gain", kSolve.centering_gain),
           solve.arg("centering_accel", kSolve.centering_accel),
           solve.arg("singular_threshold", kSolve.singular_threshold),
           solve.arg("direction_tolerance", kSolve.direction_tolerance),
           solve.arg("position_margin", kSolve.position_margin), py::keep_alive<1, 2>())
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

  const ArmServoConfig kServo{};
  Defaults servo;
  py::class_<ArmServoConfig>(
      m, "ArmServo",
      "A simulated arm's joint servo and interface (sim/arm_sim.hpp): "
      "rate [Hz], integration substeps, bandwidth [Hz] and damping ratio, command "
      "delay [s], command low-pass cutoff [Hz] (0: none), encoder step "
      "[rad] (0: exact).")
      .def(py::init([](double rate, int substeps, double bandwidth, double damping_ratio,
                       double delay, double filter_cutoff, double quantization) {
             ArmServoConfig c;
             c.rate = rate;
             c.substeps = substeps;
             c.bandwidth = bandwidth;
             c.damping_ratio = damping_ratio;
             c.delay = delay;
             c.filter_cutoff = filter_cutoff;
             c.quantization = quantization;
             check_arm_servo_config(c);
             return c;
           }),
           servo.arg("rate", kServo.rate), servo.arg("substeps", kServo.substeps),
           servo.arg("bandwidth", kServo.bandwidth),
           servo.arg("damping_ratio", kServo.damping_ratio), servo.arg("delay", kServo.delay),
           servo.arg("filter_cutoff", kServo.filter_cutoff),
           servo.arg("quantization", kServo.quantization))
      .def_property_readonly_static("DEFAULTS", servo.getter(), "The constructor's defaults.")
      .def_readonly("rate", &ArmServoConfig::rate)
      .def_readonly("substeps", &ArmServoConfig::substeps)
      .def_readonly("bandwidth", &ArmServoConfig::bandwidth)
      .def_readonly("damping_ratio", &ArmServoConfig::damping_ratio)
      .def_readonly("delay", &ArmServoConfig::delay)
      .def_readonly("filter_cutoff", &ArmServoConfig::filter_cutoff)
      .def_readonly("quantization", &ArmServoConfig::quantization);

  const ServoModelConfig kModel{};
  Defaults model;
  py::class_<ServoModelConfig>(
      m, "ServoModel",
      "An arm's joint servo as the dft forecast sees it (control/servo_model.hpp): bandwidth "
      "[Hz] (0: infinite), command delay [s], command low-pass cutoff [Hz] (0: none); all zero: "
      "a perfect servo.")
      .def(py::init([](double bandwidth, double delay, double filter_cutoff) {
             ServoModelConfig c;
             c.bandwidth = bandwidth;
             c.delay = delay;
             c.filter_cutoff = filter_cutoff;
             check_servo_model_config(c, "ServoModel");
             return c;
           }),
           model.arg("bandwidth", kModel.bandwidth), model.arg("delay", kModel.delay),
           model.arg("filter_cutoff", kModel.filter_cutoff))
      .def_property_readonly_static("DEFAULTS", model.getter(), "The constructor's defaults.")
      .def_readonly("bandwidth", &ServoModelConfig::bandwidth)
      .def_readonly("delay", &ServoModelConfig::delay)
      .def_readonly("filter_cutoff", &ServoModelConfig::filter_cutoff);

  const WorkspaceBox kBox{};
  Defaults box;
  py::class_<WorkspaceBox>(
      m, "Workspace",
      "The box an arm's tool keeps (arm/workspace.hpp): lower and upper [m] of its origin in W "
      "(None: unbounded), the margin [m] the commands keep inside its faces, the deceleration "
      "[m/s^2] the twist is scaled down to stop it with (WORKSPACE).")
      .def(py::init([](const py::object& lower, const py::object& upper, double margin,
                       double deceleration) {
             WorkspaceBox b;
             if (lower.is_none() != upper.is_none()) {
               throw py::value_error("Workspace: give both lower and upper, or neither");
             }
             if (!lower.is_none()) {
               b.lower = cv::vector<3>(lower, "Workspace: lower");
               b.upper = cv::vector<3>(upper, "Workspace: upper");
             }
             b.margin = margin;
             b.deceleration = deceleration;
             check_workspace_box(b, "Workspace");
             return b;
           }),
           py::arg("lower") = py::none(), py::arg("upper") = py::none(),
           box.arg("margin", kBox.margin), box.arg("deceleration", kBox.deceleration))
      .def_property_readonly_static("DEFAULTS", box.getter(), "The constructor's defaults.")
      .def_readonly("lower", &WorkspaceBox::lower)
      .def_readonly("upper", &WorkspaceBox::upper)
      .def_readonly("margin", &WorkspaceBox::margin)
      .def_readonly("deceleration", &WorkspaceBox::deceleration)
      .def_property_readonly("bounded", &WorkspaceBox::bounded)
      .def(
          "scale",
          [](const WorkspaceBox& b, const py::object& p_W, const py::object& pd_W, double dt) {
            return workspace_scale(b, cv::vector<3>(p_W, "Workspace.scale: p_W"),
                                   cv::vector<3>(pd_W, "Workspace.scale: pd_W"), dt);
          },
          py::arg("p_W"), py::arg("pd_W"), py::arg("dt"),
          "The largest s in [0, 1] for the twist whose origin velocity is pd_W [m/s] at p_W "
          "[m]: from s the tool could still stop before each face.");

  py::class_<ArmSim>(m, "ArmSim",
                     "A simulated arm behind a joint velocity interface: the model's forward "
                     "dynamics under a decentralised joint servo (sim/arm_sim.hpp), the "
                     "command stream checked against the limits as a maker's driver does.")
      .def(py::init([](const PyArm& arm, const py::object& q0, const ArmServoConfig& servo) {
             return new ArmSim(arm.arm, servo, joints(q0, arm.arm.dof(), "ArmSim: q0"));
           }),
           py::arg("arm"), py::arg("q0"), py::arg_v("servo", ArmServoConfig(), "ArmServo()"),
           py::keep_alive<1, 2>())
      .def_property_readonly_static(
          "REFLEXES",
          [](const py::object&) {
            py::dict d;
            d["position"] = static_cast<uint32_t>(kReflexPosition);
            d["velocity"] = static_cast<uint32_t>(kReflexVelocity);
            d["acceleration"] = static_cast<uint32_t>(kReflexAcceleration);
            d["jerk"] = static_cast<uint32_t>(kReflexJerk);
            d["bad_command"] = static_cast<uint32_t>(kReflexBadCommand);
            d["user_stop"] = static_cast<uint32_t>(kReflexUserStop);
            return d;
          },
          "The reflex bits by name.")
      .def(
          "step",
          [](ArmSim& a, const py::object& qd_c) {
            if (qd_c.is_none()) return a.step(nullptr);
            // A non-finite command is the arm's to refuse (a reflex), not the binding's.
            const cv::Array v = cv::as_array(qd_c, "ArmSim.step: qd_c");
            const int n = a.arm().dof();
            if (v.ndim() != 1 || v.shape(0) != n) {
              throw py::value_error("ArmSim.step: qd_c: expected shape (" + std::to_string(n) +
                                    ",), got " + cv::shape_str(v));
            }
            const VecX c = Eigen::Map<const VecX>(v.data(), n);
            a.step(&c);
          },
          py::arg("qd_c") = py::none(),
          "One period: the velocity command [rad/s] that arrived (None: the last one held).")
      .def_property_readonly("time", &ArmSim::time, "[s]")
      .def_property_readonly("q", &ArmSim::q, "[rad] true joints")
      .def_property_readonly("qd", &ArmSim::qd, "[rad/s]")
      .def_property_readonly("measured_position", &ArmSim::measured_position,
                             "[rad] the encoders' reading")
      .def_property_readonly("q_desired", &ArmSim::q_desired, "[rad] the servo's reference")
      .def_property_readonly("qd_desired", &ArmSim::qd_desired, "[rad/s]")
      .def_property_readonly("qdd_desired", &ArmSim::qdd_desired, "[rad/s^2]")
      .def_property_readonly("torque", &ArmSim::torque, "[N m] the servo's, gravity excluded")
      .def_property_readonly("reflex", &ArmSim::reflex, "REFLEXES bits; 0 while moving")
      .def("recover", &ArmSim::recover, "Error recovery: the reflex cleared, at rest.")
      .def("stop_by_user", &ArmSim::stop_by_user,
           "The user stop pressed: stopped as for a reflex until recover().")
      .def_property("blocked", &ArmSim::blocked, &ArmSim::set_blocked,
                    "A fault: blocked, the joints stay where they are while the servo's "
                    "reference goes on.");
}

}  // namespace dvf_rt
