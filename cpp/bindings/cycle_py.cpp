// Python bindings of cycle/rt_cycle.hpp: the real-time cycle, tick by tick (replay, fuzzing).
#include <memory>

#include "arm_py.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "defaults.hpp"
#include "deprecated.hpp"
#include "device_py.hpp"
#include "dvf_rt/cycle/rt_cycle.hpp"
#include "source_py.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

namespace {

// The cycle with the reference source it runs on.
struct PyCycle {
  std::unique_ptr<ReferenceSource> source;
  std::unique_ptr<RtCycle> cycle;
  int dof = 0;
  int arm_dof = 0;
};

}  // namespace

void bind_cycle(py::module_& m) {
  py::class_<CycleOutput> output(m, "CycleOutput", "One tick of the real-time cycle.");
  output.def_readonly("tick", &CycleOutput::tick)
      .def_readonly("t", &CycleOutput::t, "[s] run-relative time of the tick")
      .def_property_readonly(
          "X_WT", [](const CycleOutput& o) { return o.X_WT.matrix(); },
          "proxy pose at the start of the tick (what the law saw)")
      .def_readonly("F_T", &CycleOutput::F_T, "[N m, N] manual wrench the law saw, tool frame")
      .def_readonly("estimate", &CycleOutput::estimate)
      .def_readonly("control_ran", &CycleOutput::control_ran)
      .def_property_readonly("terms", [](const CycleOutput& o) { return o.step.law.terms; })
      .def_property_readonly(
          "X_WD", [](const CycleOutput& o) { return o.step.reference.g_d.matrix(); },
          "the latest control cycle's reference pose (at t_ref)")
      .def_property_readonly(
          "V_WD", [](const CycleOutput& o) { return o.step.reference.V_d; },
          "[rad/s, m/s] its velocity, spatial (eq. 12)")
      .def_property_readonly("t_ref", [](const CycleOutput& o) { return o.step.t_ref; })
      .def_property_readonly(
          "V_law_T", [](const CycleOutput& o) { return o.step.law.V_cmd; },
          "the latest control cycle's command, before the delay line")
      .def_readonly("V_cmd_T", &CycleOutput::V_cmd_T,
                    "command the proxy (the arm's joints) executes this tick")
      .def_readonly("qd_arm", &CycleOutput::qd_arm, "[rad/s] with an arm: the joint command")
      .def_readonly("arm_scale", &CycleOutput::arm_scale, "J_T qd_arm = arm_scale V (with an arm)")
      .def_readonly("arm_bend", &CycleOutput::arm_bend, "the bend when TWIST_BENT")
      .def_readonly("status", &CycleOutput::status);
  def_renamed(output, "g_d", "X_WD");
  def_renamed(output, "V_d", "V_WD");

  const CycleConfig kCycle{};
  Defaults cycle;
  py::class_<PyCycle>(m, "RtCycle",
                      "The real-time cycle shared by simulate, the daemon and replay: estimator, "
                      "DVF step at the control rate, transport delay, proxy; or, given an arm, "
                      "the fixture on its measured tool, commanding its joints.")
      .def(
          py::init([](const py::object& environment, const py::object& X_WT0,
                      const ControllerConfig& controller, double haptic_rate, double control_rate,
                      double transport_delay, const py::object& screws, const py::object& device,
                      const py::object& device_to_proxy, double force_scale,
                      const std::string& estimator, const py::object& arm, const py::object& arm_q0,
                      const ServoModelConfig& servo_model, const WorkspaceBox& workspace) {
            CycleConfig c;
            if (!parse_estimator_mode(estimator, &c.estimator.mode)) {
              throw py::value_error("RtCycle: estimator: '" + estimator +
                                    "' is not one of sg, observer");
            }
            c.haptic_rate = haptic_rate;
            c.control_rate = control_rate;
            c.transport_delay = transport_delay;
            c.controller = controller;
            c.estimator.sample_rate = haptic_rate;
            c.device_to_proxy = cv::rotation(device_to_proxy, "RtCycle: device_to_proxy");
            c.force_scale = force_scale;
            c.servo = servo_model;
            c.workspace = workspace;
            auto out = std::make_unique<PyCycle>();
            out->source = source_factory(environment, screws)();
            const DeviceModel* model = nullptr;
            if (!device.is_none()) {
              model = &device.cast<const PyDevice&>().model;
              out->dof = model->dof();
            }
            if (arm.is_none() != X_WT0.is_none() && arm.is_none() == arm_q0.is_none()) {
              if (arm.is_none()) {
                out->cycle = std::make_unique<RtCycle>(*out->source, c,
                                                       cv::pose(X_WT0, "RtCycle: X_WT0"), model);
              } else {
                const PyArm& a = arm.cast<const PyArm&>();
                c.joints.dt = 1.0 / haptic_rate;
                out->arm_dof = a.arm.dof();
                out->cycle = std::make_unique<RtCycle>(
                    *out->source, c, a.arm, py_joints(arm_q0, a.arm.dof(), "RtCycle: arm_q0"),
                    model);
              }
              return out.release();
            }
            throw py::value_error(
                "RtCycle: give X_WT0 (the proxy's start pose), or arm and arm_q0 (the arm's "
                "start joints), not both");
          }),
          py::arg("environment"), py::arg("X_WT0") = py::none(),
          py::arg_v("controller", ControllerConfig(), "ControllerConfig()"),
          cycle.arg("haptic_rate", kCycle.haptic_rate),
          cycle.arg("control_rate", kCycle.control_rate),
          cycle.arg("transport_delay", kCycle.transport_delay), py::arg("screws") = py::none(),
          py::arg("device") = py::none(), py::arg("device_to_proxy") = kCycle.device_to_proxy,
          cycle.arg("force_scale", kCycle.force_scale),
          py::arg("estimator") = std::string(estimator_mode_name(EstimatorConfig{}.mode)),
          py::arg("arm") = py::none(), py::arg("arm_q0") = py::none(),
          py::arg_v("servo_model", ServoModelConfig(), "ServoModel()"),
          py::arg_v("workspace", WorkspaceBox(), "Workspace()"), py::keep_alive<1, 2>(),
          py::keep_alive<1, 9>(), py::keep_alive<1, 13>())
      .def(
          "update",
          [](PyCycle& c, const py::object& q, double t_q, const py::object& F_T,
             const py::object& q_arm) {
            CycleInput in;
            Eigen::VectorXd qv;
            if (!q.is_none()) {
              // Non-finite values are the cycle's to reject, not the binding's.
              const cv::Array a = cv::as_array(q, "RtCycle.update: q");
              if (c.dof == 0 || a.ndim() != 1 || a.shape(0) != c.dof) {
                throw py::value_error("RtCycle.update: q: expected shape (" +
                                      std::to_string(c.dof) + ",) of a cycle with a device, got " +
                                      cv::shape_str(a));
              }
              qv = Eigen::Map<const Eigen::VectorXd>(a.data(), c.dof);
              in.q = qv.data();
              in.t_q = t_q;
            }
            if (!F_T.is_none()) {
              const cv::Array a = cv::as_array(F_T, "RtCycle.update: F_T");
              if (a.ndim() != 1 || a.shape(0) != 6) {
                throw py::value_error("RtCycle.update: F_T: expected shape (6,), got " +
                                      cv::shape_str(a));
              }
              in.F_T = Eigen::Map<const Vec6>(a.data());
            }
            Eigen::VectorXd qa;
            if (!q_arm.is_none()) {
              // Non-finite values are the cycle's to reject (ARM_STALE).
              const cv::Array a = cv::as_array(q_arm, "RtCycle.update: q_arm");
              if (c.arm_dof == 0 || a.ndim() != 1 || a.shape(0) != c.arm_dof) {
                throw py::value_error("RtCycle.update: q_arm: expected shape (" +
                                      std::to_string(c.arm_dof) +
                                      ",) of a cycle with an arm, got " + cv::shape_str(a));
              }
              qa = Eigen::Map<const Eigen::VectorXd>(a.data(), c.arm_dof);
              in.q_arm = qa.data();
            }
            const CycleOutput out = c.cycle->update(in);
            raise_kept_python_error();
            return out;
          },
          py::arg("q") = py::none(), py::arg("t_q") = 0.0, py::arg("F_T") = py::none(),
          py::arg("q_arm") = py::none(),
          "One tick: a joint sample q at t_q [s] (with a device), or the tool-frame wrench F_T; "
          "with an arm, its measured joints q_arm [rad].")
      .def_property_readonly_static("DEFAULTS", cycle.getter(),
                                    "The constructor's defaults by name (CycleConfig's).")
      .def(
          "configure",
          [](PyCycle& c, const ControllerConfig& cfg) { return c.cycle->configure(cfg); },
          py::arg("config"), "Run-time change; False (the old one kept) when refused.")
      .def_property(
          "hold", [](const PyCycle& c) { return c.cycle->holding(); },
          [](PyCycle& c, bool h) { c.cycle->set_hold(h); },
          "HOLD: the command ramps to zero within the acceleration limits, the proxy holds.")
      .def_property_readonly("pose", [](const PyCycle& c) { return c.cycle->pose().matrix(); })
      .def_property_readonly("tick", [](const PyCycle& c) { return c.cycle->tick(); })
      .def_property_readonly("dt", [](const PyCycle& c) { return c.cycle->dt(); })
      .def_property_readonly("controller",
                             [](const PyCycle& c) { return c.cycle->controller().config(); });
}

}  // namespace dvf_rt
