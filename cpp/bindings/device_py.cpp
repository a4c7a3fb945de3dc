// Python bindings of device.hpp: device model, wrench estimator, virtual device.
#include "device_py.hpp"

#include <pybind11/stl.h>

#include <memory>

#include "bindings.hpp"
#include "convert.hpp"
#include "defaults.hpp"
#include "dvf_rt/device/estimator.hpp"
#include "dvf_rt/device/virtual_device.hpp"
#include "dvf_rt/device/wrench_map.hpp"
#include "dvf_rt/sim/device_run.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

namespace {

// One finite value per joint (n of them); ValueError naming `where` otherwise.
VecX joints(int n, const py::handle& obj, const std::string& where) {
  const cv::Array a = cv::as_array(obj, where);
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(where + ": expected shape (" + std::to_string(n) + ",), got " +
                          cv::shape_str(a));
  }
  VecX q = Eigen::Map<const VecX>(a.data(), n);
  check_finite(q, where);
  return q;
}

VecX joints(const PyDevice& d, const py::handle& obj, const std::string& where) {
  return joints(d.model.dof(), obj, where);
}

}  // namespace

void bind_device(py::module_& m) {
  py::class_<PyDevice>(m, "DeviceModel",
                       "A device chain from a URDF, kinematics and dynamics by Orocos KDL.")
      .def(py::init([](const std::string& path, const std::string& base, const std::string& tip) {
             return new PyDevice(DeviceModel::from_urdf_file(path, base, tip));
           }),
           py::arg("urdf_path"), py::arg("base") = "base", py::arg("tip") = "stylus")
      .def_property_readonly("dof", [](const PyDevice& d) { return d.model.dof(); })
      .def_property_readonly("joint_names", [](const PyDevice& d) { return d.model.joint_names(); })
      .def_property_readonly("lower", [](const PyDevice& d) { return d.model.lower(); })
      .def_property_readonly("upper", [](const PyDevice& d) { return d.model.upper(); })
      .def_property_readonly("damping", [](const PyDevice& d) { return d.model.damping(); })
      .def_property_readonly("friction", [](const PyDevice& d) { return d.model.friction(); })
      .def_property_readonly("velocity_limit",
                             [](const PyDevice& d) { return d.model.velocity_limit(); })
      .def(
          "fk",
          [](PyDevice& d, const py::object& q) {
            return device_fk(d.model, *d.data, joints(d, q, "fk: q")).matrix();
          },
          py::arg("q"), "4x4 stylus pose in the base frame.")
      .def(
          "jacobian",
          [](PyDevice& d, const py::object& q) {
            Mat6X J(6, d.model.dof());
            device_jacobian(d.model, *d.data, joints(d, q, "jacobian: q"), &J);
            return J;
          },
          py::arg("q"), "6 x n spatial Jacobian, rotation first: V^s = J qd.")
      .def(
          "mass_matrix",
          [](PyDevice& d, const py::object& q) {
            Eigen::MatrixXd M;
            device_mass_matrix(d.model, *d.data, joints(d, q, "mass_matrix: q"), &M);
            return M;
          },
          py::arg("q"))
      .def(
          "coriolis",
          [](PyDevice& d, const py::object& q, const py::object& qd) {
            VecX c;
            device_coriolis(d.model, *d.data, joints(d, q, "coriolis: q"),
                            joints(d, qd, "coriolis: qd"), &c);
            return c;
          },
          py::arg("q"), py::arg("qd"), "The vector C(q, qd) qd.")
      .def(
          "momentum",
          [](PyDevice& d, const py::object& q, const py::object& qd) {
            VecX p(d.model.dof()), c(d.model.dof());
            device_momentum(d.model, *d.data, joints(d, q, "momentum: q"),
                            joints(d, qd, "momentum: qd"), &p, &c);
            return py::make_tuple(p, c);
          },
          py::arg("q"), py::arg("qd"),
          "(M(q) qd, C(q, qd)^T qd) by one recursive pass over the chain (exact).")
      .def(
          "gravity",
          [](PyDevice& d, const py::object& q) {
            VecX g;
            device_gravity(d.model, *d.data, joints(d, q, "gravity: q"), &g);
            return g;
          },
          py::arg("q"), "G(q) of M qdd + C qd + G = tau.")
      .def(
          "friction_torque",
          [](const PyDevice& d, const py::object& qd) {
            VecX tau(d.model.dof());
            d.model.friction_torque(joints(d, qd, "friction_torque: qd"), &tau);
            return tau;
          },
          py::arg("qd"), "b qd + f_c tanh(qd / 0.01).");

  py::class_<WrenchEstimate>(m, "WrenchEstimate")
      .def_readonly("t", &WrenchEstimate::t)
      .def_readonly("F_B", &WrenchEstimate::F_B)
      .def_readonly("F_S", &WrenchEstimate::F_S)
      .def_property_readonly("X_BS", [](const WrenchEstimate& e) { return e.X_BS.matrix(); })
      .def_readonly("status", &WrenchEstimate::status);

  const EstimatorConfig kEstimator{};
  Defaults estimator;
  py::class_<WrenchEstimator>(m, "WrenchEstimator", "The manual wrench from joints, eq. 29.")
      .def(py::init([](const PyDevice& d, double sample_rate, int downsample, int window, int order,
                       double length_scale, double damping, double singular_threshold,
                       bool compensate_friction, double max_gap, double decay_time,
                       double max_speed_factor, const std::string& mode, double observer_gain,
                       int velocity_window, int friction_window, double encoder_step) {
             EstimatorConfig c;
             if (!parse_estimator_mode(mode, &c.mode)) {
               throw py::value_error("WrenchEstimator: mode: '" + mode +
                                     "' is not one of sg, observer");
             }
             c.observer_gain = observer_gain;
             c.velocity_window = velocity_window;
             c.friction_window = friction_window;
             c.encoder_step = encoder_step;
             c.sample_rate = sample_rate;
             c.downsample = downsample;
             c.window = window;
             c.order = order;
             c.length_scale = length_scale;
             c.damping = damping;
             c.singular_threshold = singular_threshold;
             c.compensate_friction = compensate_friction;
             c.max_gap = max_gap;
             c.decay_time = decay_time;
             c.max_speed_factor = max_speed_factor;
             return new WrenchEstimator(d.model, c);
           }),
           py::arg("model"), estimator.arg("sample_rate", kEstimator.sample_rate),
           estimator.arg("downsample", kEstimator.downsample),
           estimator.arg("window", kEstimator.window), estimator.arg("order", kEstimator.order),
           estimator.arg("length_scale", kEstimator.length_scale),
           estimator.arg("damping", kEstimator.damping),
           estimator.arg("singular_threshold", kEstimator.singular_threshold),
           estimator.arg("compensate_friction", kEstimator.compensate_friction),
           estimator.arg("max_gap", kEstimator.max_gap),
           estimator.arg("decay_time", kEstimator.decay_time),
           estimator.arg("max_speed_factor", kEstimator.max_speed_factor),
           estimator.arg("mode", std::string(estimator_mode_name(kEstimator.mode))),
           estimator.arg("observer_gain", kEstimator.observer_gain),
           estimator.arg("velocity_window", kEstimator.velocity_window),
           estimator.arg("friction_window", kEstimator.friction_window),
           estimator.arg("encoder_step", kEstimator.encoder_step), py::keep_alive<1, 2>())
      .def_property_readonly_static("DEFAULTS", estimator.getter(),
                                    "The constructor's defaults by name (EstimatorConfig's).")
      .def_property_readonly("mode",
                             [](const WrenchEstimator& e) {
                               return std::string(estimator_mode_name(e.config().mode));
                             })
      .def(
          "push",
          [](WrenchEstimator& e, double t, const py::object& q) {
            // Non-finite values are the estimator's to reject (and count), not the binding's.
            const cv::Array a = cv::as_array(q, "WrenchEstimator.push: q");
            if (a.ndim() != 1 || a.shape(0) != 6) {
              throw py::value_error("WrenchEstimator.push: q: expected shape (6,), got " +
                                    cv::shape_str(a));
            }
            return e.push(t, a.data());
          },
          py::arg("t"), py::arg("q"), "One joint sample; returns its status flags.")
      .def("estimate", &WrenchEstimator::estimate, py::arg("t"))
      .def_property_readonly("delay", &WrenchEstimator::delay)
      .def_property_readonly("counters", [](const WrenchEstimator& e) {
        const EstimatorCounters& c = e.counters();
        py::dict d;
        d["accepted"] = c.accepted;
        d["non_finite"] = c.non_finite;
        d["backwards"] = c.backwards;
        d["out_of_limits"] = c.out_of_limits;
        d["jumps"] = c.jumps;
        d["gaps"] = c.gaps;
        return d;
      });

  m.def(
      "map_wrench_to_proxy",
      [](const py::object& F, const py::object& g_s, const py::object& g_p, const py::object& R,
         double scale) {
        return map_wrench_to_proxy(cv::vector<6>(F, "map_wrench_to_proxy: F_S"),
                                   cv::pose(g_s, "map_wrench_to_proxy: X_BS"),
                                   cv::pose(g_p, "map_wrench_to_proxy: X_WT"),
                                   cv::rotation(R, "map_wrench_to_proxy: R_WB"), scale);
      },
      py::arg("F_S"), py::arg("X_BS"), py::arg("X_WT"), py::arg("R_WB") = Mat3(Mat3::Identity()),
      py::arg("scale") = 1.0,
      "Stylus-frame wrench F_S (stylus pose X_BS in the device base B) to the proxy's tool "
      "frame T (pose X_WT); R_WB turns the base into the proxy's world (identity: parallel "
      "axes, as in the paper).");

  const VirtualDeviceConfig kUnit{};
  Defaults unit;
  py::class_<VirtualDevice>(m, "VirtualDevice",
                            "Forward dynamics of the device (KDL ChainFdSolver_RNE).")
      .def(py::init([](const PyDevice& d, const py::object& q0, double rate, int substeps,
                       double quantization, double noise, uint64_t seed,
                       const std::string& compensation, const PyDevice* nominal,
                       double compensation_scale, double stribeck, double stribeck_velocity,
                       double ripple, double ripple_period) {
             VirtualDeviceConfig c;
             c.rate = rate;
             c.substeps = substeps;
             c.quantization = quantization;
             c.noise = noise;
             c.seed = seed;
             if (!parse_compensation(compensation, &c.compensation)) {
               throw py::value_error("VirtualDevice: compensation '" + compensation +
                                     "' is not one of own, nominal, none");
             }
             c.compensation_scale = compensation_scale;
             c.stribeck = stribeck;
             c.stribeck_velocity = stribeck_velocity;
             c.ripple = ripple;
             c.ripple_period = ripple_period;
             return new VirtualDevice(d.model, joints(d, q0, "VirtualDevice: q0"), c,
                                      nominal != nullptr ? &nominal->model : nullptr);
           }),
           py::arg("model"), py::arg("q0"), unit.arg("rate", kUnit.rate),
           unit.arg("substeps", kUnit.substeps), unit.arg("quantization", kUnit.quantization),
           unit.arg("noise", kUnit.noise), unit.arg("seed", kUnit.seed),
           unit.arg("compensation", std::string(compensation_name(kUnit.compensation))),
           py::arg("nominal") = py::none(),
           unit.arg("compensation_scale", kUnit.compensation_scale),
           unit.arg("stribeck", kUnit.stribeck),
           unit.arg("stribeck_velocity", kUnit.stribeck_velocity), unit.arg("ripple", kUnit.ripple),
           unit.arg("ripple_period", kUnit.ripple_period), py::keep_alive<1, 2>(),
           py::keep_alive<1, 10>(),
           "The unit `model`; its gravity compensated by its own model (own), by `nominal`'s "
           "times compensation_scale (nominal: a driver with the shipped URDF), or not at all "
           "(none); Stribeck and a position ripple added to its friction (relative to its "
           "Coulomb level; the estimator's model has neither).")
      .def_property_readonly_static(
          "DEFAULTS", unit.getter(),
          "The constructor's defaults by name (VirtualDeviceConfig's), for a peer's options.")
      .def_property_readonly("q", &VirtualDevice::q)
      .def_property_readonly("qd", &VirtualDevice::qd)
      .def_property_readonly("time", &VirtualDevice::time)
      .def("measured", &VirtualDevice::measured)
      .def("stylus_pose", [](VirtualDevice& v) { return v.stylus_pose().matrix(); })
      .def(
          "step",
          [](VirtualDevice& v, const py::object& F) {
            v.step(cv::vector<6>(F, "VirtualDevice.step: F_b"));
          },
          py::arg("F_b"), "One sample period under the stylus-frame wrench F_b = (m, f).")
      .def(
          "step",
          [](VirtualDevice& v, const py::object& F, const py::object& tau_m) {
            const VecX tau =
                joints(static_cast<int>(v.q().size()), tau_m, "VirtualDevice.step: tau_m");
            v.step(cv::vector<6>(F, "VirtualDevice.step: F_b"), tau);
          },
          py::arg("F_b"), py::arg("tau_m"),
          "The same with the motors applying tau_m [N m] (one per joint) instead of the "
          "gravity compensation.")
      .def(
          "run",
          [](VirtualDevice& v, const WrenchProfileConfig& profile, double duration) {
            const DeviceRun run = run_device(v, profile, duration);
            py::dict out;
            out["t"] = cv::table(run.t, run.n, {});
            out["q"] = cv::table(run.q, run.n, {run.dof});
            out["q_meas"] = cv::table(run.q_meas, run.n, {run.dof});
            out["F_S"] = cv::table(run.F_S, run.n, {6});
            out["F_B"] = cv::table(run.F_B, run.n, {6});
            out["X_BS"] = cv::table(run.X_BS, run.n, {4, 4});
            return out;
          },
          py::arg("profile"), py::arg("duration"),
          "Run at the device's rate under a scripted hand (world axes at the stylus); per "
          "sample: t, true and measured joints, the applied wrench (stylus frame F_S, about the "
          "base origin F_B), the stylus pose X_BS.");
}

}  // namespace dvf_rt
