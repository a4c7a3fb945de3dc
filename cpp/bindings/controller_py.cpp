// Python bindings of controller.hpp, proxy.hpp, step.hpp, wrench.hpp and simulator.hpp.
#include <pybind11/stl.h>

#include <string>
#include <utility>
#include <vector>

#include "arm_py.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "defaults.hpp"
#include "deprecated.hpp"
#include "device_py.hpp"
#include "dvf_rt/control/controller.hpp"
#include "dvf_rt/control/proxy.hpp"
#include "dvf_rt/control/step.hpp"
#include "dvf_rt/sim/operator_arm.hpp"
#include "dvf_rt/sim/simulator.hpp"
#include "dvf_rt/sim/wrench_profile.hpp"
#include "source_py.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;
using namespace pybind11::literals;

namespace {

// A core name table (indexed by the enum's value) as the enum's Python spelling.
template <typename E, size_t N>
E parse_enum(const std::string& value, const char* const (&names)[N], const std::string& where) {
  std::string options;
  for (size_t i = 0; i < N; ++i) {
    if (value == names[i]) return static_cast<E>(i);
    options += (i ? ", " : "") + std::string(names[i]);
  }
  throw py::value_error(where + ": '" + value + "' is not one of " + options);
}

template <typename E, size_t N>
std::string enum_name(E value, const char* const (&names)[N]) {
  return names[static_cast<size_t>(value)];
}

template <size_t N>
py::tuple names_in_order(const char* const (&names)[N]) {
  py::list out;
  for (const char* name : names) out.append(name);
  return py::tuple(out);
}

}  // namespace

void bind_controller(py::module_& m) {
  // The defaults and the names are the C++ core's (ControllerConfig{}, feedforward_name, ...):
  // one source of truth for the bindings, the configuration files and the LCM constants.
  const ControllerConfig defaults;
  py::class_<ControllerConfig>(m, "ControllerConfig",
                               "Gains, modes and limits of the DVF controller (eqs. 19, 23).")
      .def(py::init([](double k_p, double k_r, double c_r, double c_p, const std::string& ff,
                       const std::string& law, double v_max, double w_max, double a_max,
                       double alpha_max, double blend_time) {
             ControllerConfig c;
             c.k_p = k_p;
             c.k_r = k_r;
             c.c_r = c_r;
             c.c_p = c_p;
             if (!parse_feedforward(ff, &c.feedforward)) {
               throw py::value_error("ControllerConfig: feedforward: '" + ff +
                                     "' is not one of dc, dft, none");
             }
             if (!parse_law(law, &c.law)) {
               throw py::value_error("ControllerConfig: law: '" + law +
                                     "' is not one of double_geodesic, logarithmic, separate");
             }
             c.v_max = v_max;
             c.w_max = w_max;
             c.a_max = a_max;
             c.alpha_max = alpha_max;
             c.blend_time = blend_time;
             check_config(c, "ControllerConfig");
             return c;
           }),
           py::arg("k_p") = defaults.k_p, py::arg("k_r") = defaults.k_r,
           py::arg("c_r") = defaults.c_r, py::arg("c_p") = defaults.c_p,
           py::arg("feedforward") = std::string(feedforward_name(defaults.feedforward)),
           py::arg("law") = std::string(law_name(defaults.law)), py::arg("v_max") = defaults.v_max,
           py::arg("w_max") = defaults.w_max, py::arg("a_max") = defaults.a_max,
           py::arg("alpha_max") = defaults.alpha_max, py::arg("blend_time") = defaults.blend_time)
      .def_readonly("k_p", &ControllerConfig::k_p, "[1/s]")
      .def_readonly("k_r", &ControllerConfig::k_r, "[-]")
      .def_readonly("c_r", &ControllerConfig::c_r, "[rad/(s N m)]")
      .def_readonly("c_p", &ControllerConfig::c_p, "[m/(s N)]")
      .def_property_readonly(
          "feedforward",
          [](const ControllerConfig& c) { return std::string(feedforward_name(c.feedforward)); })
      .def_property_readonly("feedforward_code",
                             [](const ControllerConfig& c) { return int(c.feedforward); })
      .def_property_readonly("law",
                             [](const ControllerConfig& c) { return std::string(law_name(c.law)); })
      .def_property_readonly("law_code", [](const ControllerConfig& c) { return int(c.law); })
      .def_readonly("v_max", &ControllerConfig::v_max, "[m/s]")
      .def_readonly("w_max", &ControllerConfig::w_max, "[rad/s]")
      .def_readonly("a_max", &ControllerConfig::a_max, "[m/s^2]")
      .def_readonly("alpha_max", &ControllerConfig::alpha_max, "[rad/s^2]")
      .def_readonly("blend_time", &ControllerConfig::blend_time, "[s]")
      .def(
          "problem",
          [](const ControllerConfig& c, double period) -> py::object {
            const char* p = config_problem(c, period);
            return p ? py::object(py::str(p)) : py::object(py::none());
          },
          py::arg("period") = 0.0,
          "What is wrong with it for a control period [s] (None: nothing).");

  m.def(
      "feedback_twist",
      [](const std::string& law, double k_p, double k_r, const py::object& g,
         const py::object& g_d) {
        FeedbackLaw l;
        if (!parse_law(law, &l))
          throw py::value_error("feedback_twist: law: '" + law + "' is not a law");
        return feedback_twist(l, k_p, k_r, cv::pose(g, "feedback_twist: g"),
                              cv::pose(g_d, "feedback_twist: g_d"));
      },
      py::arg("law"), py::arg("k_p"), py::arg("k_r"), py::arg("g"), py::arg("g_d"),
      "Body-frame feedback of Table 2 (k_w = k_p k_r, k_v = k_p).");

  py::class_<ControlTerms>(m, "ControlTerms")
      .def_readonly("V_adm", &ControlTerms::V_adm)
      .def_readonly("V_fb", &ControlTerms::V_fb)
      .def_readonly("V_ff", &ControlTerms::V_ff)
      .def_readonly("log_e", &ControlTerms::log_e)
      .def_readonly("e_p", &ControlTerms::e_p)
      .def_readonly("e_r", &ControlTerms::e_r);
  py::class_<ControllerOutput>(m, "ControllerOutput")
      .def_readonly("terms", &ControllerOutput::terms)
      .def_readonly("V_cmd", &ControllerOutput::V_cmd)
      .def_readonly("status", &ControllerOutput::status);

  const auto law = [](const ControllerConfig& c, const py::object& X_WT, const py::object& X_WD,
                      const py::object& V_WD, const py::object& screws, const py::object& F_T) {
    ControlTerms out;
    dvf_law(c, cv::pose(X_WT, "dvf_law: X_WT"), cv::pose(X_WD, "dvf_law: X_WD"),
            cv::vector<6>(V_WD, "dvf_law: V_WD"), screw_set_from(screws, "dvf_law: screws"),
            cv::vector<6>(F_T, "dvf_law: F_T"), out);
    return out;
  };
  m.def("dvf_law", law, py::arg("config"), py::arg("X_WT"), py::arg("X_WD"), py::arg("V_WD"),
        py::arg("screws"), py::arg("F_T"),
        "Eqs. 19 and 23 without limits; screws (m, 6) spatial, c_i = 1.");
  m.def(
      "dvf_law",
      [law](const ControllerConfig& c, const py::object& g, const py::object& g_d,
            const py::object& V_d, const py::object& screws, const py::object& F_b) {
        warn_renamed("dvf_law", "(g, g_d, V_d, F_b)", "(X_WT, X_WD, V_WD, F_T)");
        return law(c, g, g_d, V_d, screws, F_b);
      },
      py::arg("config"), py::arg("g"), py::arg("g_d"), py::arg("V_d"), py::arg("screws"),
      py::arg("F_b"), "Deprecated keywords.");

  const auto update = [](Controller& c, const py::object& X_WT, const py::object& X_WD,
                         const py::object& V_WD, const py::object& screws, const py::object& F_T,
                         double dt) {
    ControllerOutput out;
    c.update(cv::pose(X_WT, "Controller.update: X_WT"), cv::pose(X_WD, "Controller.update: X_WD"),
             cv::vector<6>(V_WD, "Controller.update: V_WD"),
             screw_set_from(screws, "Controller.update: screws"),
             cv::vector<6>(F_T, "Controller.update: F_T"), dt, out);
    return out;
  };
  py::class_<Controller>(m, "Controller", "The law with limits and bumpless transfer.")
      .def(py::init<const ControllerConfig&, double>(), py::arg("config"), py::arg("period") = 0.0,
           "With the control period [s] the gains must satisfy k_p max(k_r, 1) period < 2.")
      .def("configure", &Controller::configure, py::arg("config"),
           "Run-time change of gains and modes; blends over blend_time. False if refused.")
      .def("update", update, py::arg("X_WT"), py::arg("X_WD"), py::arg("V_WD"), py::arg("screws"),
           py::arg("F_T"), py::arg("dt"),
           "One control cycle of eq. 19 within the limits (tool pose, reference and its "
           "spatial velocity, allowable screws (m, 6), tool-frame wrench, period [s]).")
      .def(
          "update",
          [update](Controller& c, const py::object& g, const py::object& g_d, const py::object& V_d,
                   const py::object& screws, const py::object& F_b, double dt) {
            warn_renamed("Controller.update", "(g, g_d, V_d, F_b)", "(X_WT, X_WD, V_WD, F_T)");
            return update(c, g, g_d, V_d, screws, F_b, dt);
          },
          py::arg("g"), py::arg("g_d"), py::arg("V_d"), py::arg("screws"), py::arg("F_b"),
          py::arg("dt"), "Deprecated keywords.")
      .def(
          "stop",
          [](Controller& c, double dt) {
            ControllerOutput out;
            c.stop(dt, out);
            return out;
          },
          py::arg("dt"), "HOLD: the stop ramp from the last command.")
      .def_property_readonly("last_command", &Controller::last_command)
      .def(
          "reset",
          [](Controller& c, const py::object& V) {
            c.reset(cv::vector<6>(V, "Controller.reset: V"));
          },
          py::arg("V") = Vec6(Vec6::Zero()), "The last command becomes V (at rest by default).")
      .def_property_readonly("config", &Controller::config);

  py::class_<Proxy>(m, "Proxy", "Admittance proxy, g_{k+1} = g_k exp(V^b dt) (eq. 28).")
      .def(py::init([](const py::object& g0) { return new Proxy(cv::pose(g0, "Proxy: g0")); }),
           py::arg("g0") = Mat4(Mat4::Identity()))
      .def_property_readonly("pose", [](const Proxy& p) { return p.pose().matrix(); })
      .def(
          "step",
          [](Proxy& p, const py::object& V, double dt) {
            return p.step(cv::vector<6>(V, "Proxy.step: V_b"), dt);
          },
          py::arg("V_b"), py::arg("dt"),
          "One step; returns its status (a refused step leaves the pose as it was).")
      .def(
          "run",
          [](Proxy& p, const py::object& V, double dt, long steps) {
            return p.run(cv::vector<6>(V, "Proxy.run: V_b"), dt, steps);
          },
          py::arg("V_b"), py::arg("dt"), py::arg("steps"), "steps x step(V_b, dt); their flags.");

  const WrenchProfileConfig kHand{};
  Defaults hand;
  py::class_<WrenchProfileConfig>(m, "WrenchProfile", "A scripted manual wrench.")
      .def(py::init([](const std::string& kind, const std::string& intensity,
                       const py::object& axis, double frequency, double force, double moment,
                       double noise_cutoff, uint64_t seed) {
             WrenchProfileConfig c;
             c.kind = parse_enum<WrenchKind>(kind, kWrenchKindNames, "WrenchProfile: kind");
             c.intensity =
                 parse_enum<Intensity>(intensity, kIntensityNames, "WrenchProfile: intensity");
             c.axis = cv::vector<3>(axis, "WrenchProfile: axis");
             c.frequency = frequency;
             c.force = force;
             c.moment = moment;
             c.noise_cutoff = noise_cutoff;
             c.seed = seed;
             check_profile(c, "WrenchProfile");
             return c;
           }),
           hand.arg("kind", enum_name(kHand.kind, kWrenchKindNames)),
           hand.arg("intensity", enum_name(kHand.intensity, kIntensityNames)),
           hand.arg("axis", kHand.axis), hand.arg("frequency", kHand.frequency),
           hand.arg("force", kHand.force), hand.arg("moment", kHand.moment),
           hand.arg("noise_cutoff", kHand.noise_cutoff), hand.arg("seed", kHand.seed))
      .def_property_readonly_static("DEFAULTS", hand.getter(),
                                    "The constructor's defaults by name (WrenchProfileConfig's).")
      .def_property_readonly_static(
          "KINDS", [](const py::object&) { return names_in_order(kWrenchKindNames); },
          "The kinds of hand, in the core's order.")
      .def_property_readonly_static(
          "INTENSITIES", [](const py::object&) { return names_in_order(kIntensityNames); },
          "low, medium, high: x 0.5, 1, 2 of the amplitudes.")
      .def_property_readonly(
          "kind", [](const WrenchProfileConfig& c) { return enum_name(c.kind, kWrenchKindNames); })
      .def_property_readonly(
          "intensity",
          [](const WrenchProfileConfig& c) { return enum_name(c.intensity, kIntensityNames); })
      .def(
          "samples",
          [](const WrenchProfileConfig& c, double duration, double rate, const py::object& g_d) {
            const std::vector<Vec6> F =
                sample_profile(c, duration, rate, cv::pose(g_d, "WrenchProfile.samples: g_d"));
            std::vector<double> flat(F.size() * 6);
            for (size_t k = 0; k < F.size(); ++k)
              std::copy(F[k].data(), F[k].data() + 6, &flat[6 * k]);
            return cv::table(flat, static_cast<long>(F.size()), {6});
          },
          py::arg("duration"), py::arg("rate"), py::arg("g_d") = Mat4(Mat4::Identity()),
          "(n, 6) samples (m, f) at the tip in world axes, with a fixed reference frame g_d.");

  Defaults arm;
  py::class_<OperatorArm>(m, "OperatorArm",
                          "The operator's arm on a device's stylus: a spring [N/m] back to where "
                          "it started, which keeps a scripted hand in the device's reach.")
      .def(py::init([](const py::object& start, double stiffness) {
             return new OperatorArm(cv::vector<3>(start, "OperatorArm: start"), stiffness);
           }),
           py::arg("start"), arm.arg("stiffness", OperatorArm::kDefaultStiffness))
      .def_property_readonly_static("DEFAULTS", arm.getter(), "The constructor's defaults.")
      .def(
          "world_wrench",
          [](const OperatorArm& a, const py::object& F, const py::object& X_WS) {
            return a.world_wrench(cv::vector<6>(F, "OperatorArm.world_wrench: F_W_script"),
                                  cv::pose(X_WS, "OperatorArm.world_wrench: X_WS"));
          },
          py::arg("F_W_script"), py::arg("X_WS"),
          "(m, f) at the tip, world axes: the script's less the spring at the stylus pose.")
      .def(
          "stylus_wrench",
          [](const OperatorArm& a, const py::object& F, const py::object& X_WS) {
            return a.stylus_wrench(cv::vector<6>(F, "OperatorArm.stylus_wrench: F_W_script"),
                                   cv::pose(X_WS, "OperatorArm.stylus_wrench: X_WS"));
          },
          py::arg("F_W_script"), py::arg("X_WS"),
          "The same in the stylus frame (the device's F_b).")
      .def_property_readonly("stiffness", &OperatorArm::stiffness)
      .def_property_readonly("start", &OperatorArm::start);

  m.def(
      "body_wrench",
      [](const py::object& g, const py::object& F) {
        return body_wrench(cv::pose(g, "body_wrench: g"), cv::vector<6>(F, "body_wrench: F"));
      },
      py::arg("g"), py::arg("F_world_at_tip"), "(R^T m, R^T f).");

  m.def(
      "simulate",
      [](const py::object& environment, double duration, double haptic_rate, double control_rate,
         double transport_delay, const py::object& g0, const ControllerConfig& controller,
         const WrenchProfileConfig& wrench, const py::object& screws, const py::object& device,
         const py::object& device_q0, double quantization, double noise, uint64_t seed,
         const py::object& device_to_proxy, double force_scale, double environment_rate,
         const std::string& estimator, const py::object& arm, const py::object& arm_q0,
         const ArmServoConfig& servo, const py::object& servo_model) {
        SimConfig config;
        CycleConfig& cycle = config.cycle;
        if (!parse_estimator_mode(estimator, &cycle.estimator.mode)) {
          throw py::value_error("simulate: estimator: '" + estimator +
                                "' is not one of sg, observer");
        }
        config.environment_rate = environment_rate;
        if (environment_rate != 0.0 && py::isinstance<Surface>(environment)) {
          config.environment = environment.cast<const Surface*>();
        }
        config.duration = duration;
        cycle.haptic_rate = haptic_rate;
        cycle.control_rate = control_rate;
        cycle.transport_delay = transport_delay;
        config.g0 = cv::pose(g0, "simulate: g0");
        cycle.controller = controller;
        if (!device.is_none()) {
          const PyDevice& d = device.cast<const PyDevice&>();
          config.device = &d.model;
          const cv::Array q0 = cv::as_array(device_q0, "simulate: device_q0");
          config.device_q0 = Eigen::Map<const VecX>(q0.data(), q0.size());
          cycle.estimator.sample_rate = haptic_rate;
          config.virtual_device.rate = haptic_rate;
          config.virtual_device.quantization = quantization;
          config.virtual_device.noise = noise;
          config.virtual_device.seed = seed;
          cycle.device_to_proxy = cv::rotation(device_to_proxy, "simulate: device_to_proxy");
          cycle.force_scale = force_scale;
        }
        if (!arm.is_none()) {
          const PyArm& a = arm.cast<const PyArm&>();
          config.arm = &a.arm;
          config.arm_q0 = py_joints(arm_q0, a.arm.dof(), "simulate: arm_q0");
          config.arm_servo = servo;
          cycle.joints.dt = 1.0 / haptic_rate;
          if (servo_model.is_none()) {  // the forecast knows the servo
            cycle.servo.bandwidth = servo.bandwidth;
            cycle.servo.delay = servo.delay;
            cycle.servo.filter_cutoff = servo.filter_cutoff;
          } else {
            cycle.servo = servo_model.cast<ServoModelConfig>();
          }
        }
        const SimLog log = simulate(source_factory(environment, screws), config, wrench);
        raise_kept_python_error();
        const int n = log.n;
        py::dict out;
        out["t"] = cv::table(log.t, n, {});
        out["X_WT"] = cv::table(log.X_WT, n, {4, 4});
        out["X_WD"] = cv::table(log.X_WD, n, {4, 4});
        out["log_e"] = cv::table(log.log_e, n, {6});
        out["e_p"] = cv::table(log.e_p, n, {});
        out["e_r"] = cv::table(log.e_r, n, {});
        out["F_T"] = cv::table(log.F_T, n, {6});
        out["F_hand_T"] = cv::table(log.F_hand_T, n, {6});
        out["V_adm"] = cv::table(log.V_adm, n, {6});
        out["V_fb"] = cv::table(log.V_fb, n, {6});
        out["V_ff"] = cv::table(log.V_ff, n, {6});
        out["V_cmd"] = cv::table(log.V_cmd, n, {6});
        out["V_WD"] = cv::table(log.V_WD, n, {6});
        py::array_t<uint32_t> status(n);
        std::copy(log.status.begin(), log.status.end(), status.mutable_data());
        out["status"] = status;
        if (log.arm_dof > 0) {
          out["q_arm"] = cv::table(log.q_arm, n, {log.arm_dof});
          out["qd_cmd"] = cv::table(log.qd_cmd, n, {log.arm_dof});
          py::array_t<uint32_t> reflex(n);
          std::copy(log.reflex.begin(), log.reflex.end(), reflex.mutable_data());
          out["reflex"] = reflex;
        }
        return py::module_::import("dvf_rt.renamed")
            .attr("RenamedKeys")(out, py::dict("g"_a = "X_WT", "g_d"_a = "X_WD", "V_d"_a = "V_WD"),
                                 "simulate");
      },
      py::arg("environment"), py::arg("duration") = SimConfig{}.duration,
      py::arg("haptic_rate") = CycleConfig{}.haptic_rate,
      py::arg("control_rate") = CycleConfig{}.control_rate,
      py::arg("transport_delay") = CycleConfig{}.transport_delay,
      py::arg("g0") = Mat4(Mat4::Identity()),
      py::arg_v("controller", ControllerConfig(), "ControllerConfig()"),
      py::arg_v("wrench", WrenchProfileConfig(), "WrenchProfile()"), py::arg("screws") = py::none(),
      py::arg("device") = py::none(), py::arg("device_q0") = py::none(),
      py::arg("quantization") = VirtualDeviceConfig{}.quantization,
      py::arg("noise") = VirtualDeviceConfig{}.noise, py::arg("seed") = VirtualDeviceConfig{}.seed,
      py::arg("device_to_proxy") = CycleConfig{}.device_to_proxy,
      py::arg("force_scale") = CycleConfig{}.force_scale,
      py::arg("environment_rate") = SimConfig{}.environment_rate,
      py::arg("estimator") = std::string(estimator_mode_name(EstimatorConfig{}.mode)),
      py::arg("arm") = py::none(), py::arg("arm_q0") = py::none(),
      py::arg_v("servo", ArmServoConfig(), "ArmServo()"), py::arg("servo_model") = py::none(),
      "Closed-loop run on a Surface, a Curve or a fixed 4x4 pose (with `screws`); returns a "
      "dict of arrays, one row per haptic step. With `device` (a DeviceModel) the hand pushes "
      "a virtual device started at `device_q0`, and the controller sees the estimated wrench "
      "(F_T; the hand's true one is F_hand_T), mapped by the rotation `device_to_proxy` (identity: "
      "parallel axes, as in the paper) and `force_scale`. With `environment_rate` [Hz] > 0 the "
      "controller sees a closed-form surface only as states sampled at that rate and "
      "extrapolated between them, as the daemon does. With `arm` (an ArmModel) started at `arm_q0` "
      "the fixture acts on the arm's measured tool (g0 unused) and a simulated arm under "
      "`servo` executes its joint commands in lockstep; q_arm, qd_cmd and reflex are added. "
      "dft sees the servo through `servo_model` (a ServoModel; None: `servo`'s own figures, "
      "ServoModel(): a perfect servo).");
}

}  // namespace dvf_rt
