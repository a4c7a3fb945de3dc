// Python bindings of reference.hpp (paper eqs. 12-15). Curves and surfaces may be defined in
// Python by subclassing Curve / Surface (for tests and experiments; the daemon uses C++ ones).
#include <pybind11/stl.h>

#include <cmath>
#include <vector>

#include "bindings.hpp"
#include "convert.hpp"
#include "deprecated.hpp"
#include "dvf_rt/reference/curve_search.hpp"
#include "dvf_rt/reference/measured_environment.hpp"
#include "dvf_rt/reference/surface_tracker.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SE3 nan_pose() {
  SE3 g;
  g.p.setConstant(kNaN);
  return g;
}

class PyCurve : public Curve {
 public:
  using Curve::Curve;
  SE3 pose(double lambda, double t) const override {
    return call_python_override("Curve.pose", nan_pose(), [&] {
      const py::function f = py::get_override(static_cast<const Curve*>(this), "pose");
      if (!f) throw py::type_error("Curve subclass must define pose(lam, t)");
      return cv::pose(f(lambda, t), "Curve.pose: returned value");
    });
  }
  Vec6 tangent(double lambda, double t) const override {
    return call_python_override("Curve.tangent", Vec6(Vec6::Constant(kNaN)), [&] {
      const py::function f = py::get_override(static_cast<const Curve*>(this), "tangent");
      if (!f) return Curve::tangent(lambda, t);
      return cv::vector<6>(f(lambda, t), "Curve.tangent: returned value");
    });
  }
  Vec6 velocity(double lambda, double t) const override {
    return call_python_override("Curve.velocity", Vec6(Vec6::Constant(kNaN)), [&] {
      const py::function f = py::get_override(static_cast<const Curve*>(this), "velocity");
      if (!f) return Curve::velocity(lambda, t);
      return cv::vector<6>(f(lambda, t), "Curve.velocity: returned value");
    });
  }
};

class PySurface : public Surface {
 public:
  double value(const Vec3& x, double t) const override {
    return call_python_override("Surface.value", kNaN, [&] {
      const py::function f = py::get_override(static_cast<const Surface*>(this), "value");
      if (!f) throw py::type_error("Surface subclass must define value(x, t)");
      return f(x, t).cast<double>();
    });
  }
  Vec3 gradient(const Vec3& x, double t) const override {
    return call_python_override("Surface.gradient", Vec3(Vec3::Constant(kNaN)), [&] {
      const py::function f = py::get_override(static_cast<const Surface*>(this), "gradient");
      if (!f) return Surface::gradient(x, t);
      return cv::vector<3>(f(x, t), "Surface.gradient: returned value");
    });
  }
  Mat3 hessian(const Vec3& x, double t) const override {
    return call_python_override("Surface.hessian", Mat3(Mat3::Constant(kNaN)), [&] {
      const py::function f = py::get_override(static_cast<const Surface*>(this), "hessian");
      if (!f) return Surface::hessian(x, t);
      return cv::matrix<3, 3>(f(x, t), "Surface.hessian: returned value");
    });
  }
};

py::dict state_dict(const EnvironmentState& st) {
  const int n = st.num_params;
  py::dict d;
  d["kind"] = std::string(environment_kind_name(st.kind));
  d["t_env"] = st.t_env;
  d["params"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(st.params, n));
  d["dparams"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(st.dparams, n));
  d["ddparams"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(st.ddparams, n));
  return d;
}

EnvironmentState state_from(const std::string& kind, double t_env, const py::object& p,
                            const py::object& dp, const py::object& ddp, const char* where) {
  EnvironmentState st;
  bool known = false;
  for (const EnvironmentKind k : kEnvironmentKinds) {
    if (kind == environment_kind_name(k)) {
      st.kind = k;
      known = true;
    }
  }
  if (!known) {
    throw py::value_error(std::string(where) + ": kind: '" + kind +
                          "' is not one of sphere, plane, ellipsoid, circle");
  }
  st.t_env = t_env;
  const int n = environment_param_count(st.kind);
  st.num_params = n;
  const auto fill = [&](const py::object& obj, double* out, const char* name) {
    if (obj.is_none()) return;
    const cv::Array a = cv::as_array(obj, std::string(where) + ": " + name);
    if (a.ndim() != 1 || a.shape(0) != n) {
      throw py::value_error(std::string(where) + ": " + name + ": a " + kind + " takes " +
                            std::to_string(n) + " values, got shape " + cv::shape_str(a));
    }
    std::copy(a.data(), a.data() + n, out);
  };
  fill(p, st.params, "params");
  fill(dp, st.dparams, "dparams");
  fill(ddp, st.ddparams, "ddparams");
  if (const char* problem = environment_state_problem(st)) {
    throw py::value_error(std::string(where) + ": " + problem);
  }
  return st;
}

// The result of a C++ call that may have called Python overrides, or the override's error.
template <typename T>
T checked(T value) {
  raise_kept_python_error();
  return value;
}

}  // namespace

void bind_reference(py::module_& m) {
  py::enum_<StatusFlag>(m, "Status", py::arithmetic(), "Run-time status flags (bit set).")
      .value("OK", kOk)
      .value("NOT_CONVERGED", kNotConverged)
      .value("AT_BOUNDARY", kAtBoundary)
      .value("NON_UNIQUE", kNonUnique)
      .value("DEGENERATE_NORMAL", kDegenerateNormal)
      .value("ILL_CONDITIONED_NORMAL", kIllConditionedNormal)
      .value("ROLL_AMBIGUOUS", kRollAmbiguous)
      .value("BAD_INPUT", kBadInput)
      .value("SPEED_LIMITED", kSpeedLimited)
      .value("ACCEL_LIMITED", kAccelLimited)
      .value("BLENDING", kBlending)
      .value("BAD_WRENCH", kBadWrench)
      .value("SINGULAR", kSingular)
      .value("REJECTED_SAMPLE", kRejectedSample)
      .value("GAP", kGap)
      .value("STALE", kStale)
      .value("UNSAFE_COMMAND", kUnsafeCommand)
      .value("BAD_TIMING", kBadTiming)
      .value("PROXY_HELD", kProxyHeld)
      .value("HOLD", kHold)
      .value("JOINT_LIMITED", kJointLimited)
      .value("ARM_SINGULAR", kArmSingular)
      .value("LIMITS_INFEASIBLE", kLimitsInfeasible)
      .value("TWIST_BENT", kTwistBent)
      .value("ARM_STALE", kArmStale)
      .value("WORKSPACE", kWorkspace);
  m.def("status_names", &status_names, py::arg("bits"), "Names of the flags set in bits.");

  py::class_<Curve, PyCurve>(m, "Curve",
                             "A time-varying curve g_r(lam, t) in SE(3); subclass and define "
                             "pose(lam, t) (tangent and velocity default to finite differences).")
      .def(py::init<double, double, bool>(), py::arg("lambda_min"), py::arg("lambda_max"),
           py::arg("periodic"))
      .def(
          "pose", [](const Curve& c, double l, double t) { return c.pose(l, t).matrix(); },
          py::arg("lam"), py::arg("t"))
      .def(
          "tangent", [](const Curve& c, double l, double t) { return checked(c.tangent(l, t)); },
          py::arg("lam"), py::arg("t"), "V_t = (dg_r/dlam) g_r^-1, eq. 13.")
      .def(
          "velocity", [](const Curve& c, double l, double t) { return checked(c.velocity(l, t)); },
          py::arg("lam"), py::arg("t"), "V_d = (dg_r/dt) g_r^-1, eq. 12.")
      .def("wrap", &Curve::wrap, py::arg("lam"), "lam wrapped (periodic) or clamped into range.")
      .def_property_readonly("lambda_min", &Curve::lambda_min)
      .def_property_readonly("lambda_max", &Curve::lambda_max)
      .def_property_readonly("periodic", &Curve::periodic);

  py::class_<CircleCurve, Curve>(m, "CircleCurve",
                                 "Circle of radius r0 + dr sin(w t); frame x radial, z normal.")
      .def(py::init([](const py::object& center, const py::object& normal, double r0, double dr,
                       double w) {
             return new CircleCurve(cv::vector<3>(center, "CircleCurve: center"),
                                    cv::vector<3>(normal, "CircleCurve: normal"), r0, dr, w);
           }),
           py::arg("center"), py::arg("normal"), py::arg("r0"), py::arg("dr") = 0.0,
           py::arg("w") = 0.0);

  py::class_<PolylineCurve, Curve>(m, "PolylineCurve",
                                   "Piecewise geodesic through waypoints (n, 4, 4), translated "
                                   "as a whole by amplitude sin(w t).")
      .def(py::init([](const py::object& waypoints, bool closed, const py::object& amplitude,
                       double w) {
             const cv::Array a = cv::as_array(waypoints, "PolylineCurve: waypoints");
             if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4) {
               throw py::value_error("PolylineCurve: waypoints: expected shape (n, 4, 4), got " +
                                     cv::shape_str(a));
             }
             std::vector<SE3> poses;
             for (py::ssize_t k = 0; k < a.shape(0); ++k) {
               poses.push_back(cv::pose(py::array(a[py::int_(k)]),
                                        "PolylineCurve: waypoints[" + std::to_string(k) + "]"));
             }
             return new PolylineCurve(poses.data(), static_cast<int>(poses.size()), closed,
                                      cv::vector<3>(amplitude, "PolylineCurve: amplitude"), w);
           }),
           py::arg("waypoints"), py::arg("closed") = false,
           py::arg("amplitude") = Vec3(Vec3::Zero()), py::arg("w") = 0.0);

  py::class_<CurveReference> curve_reference(m, "CurveReference");
  curve_reference
      .def_property_readonly(
          "X_WD", [](const CurveReference& r) { return r.g_d.matrix(); },
          "the reference pose on the curve")
      .def_readonly("V_t", &CurveReference::V_t)
      .def_readonly("V_WD", &CurveReference::V_d, "[rad/s, m/s] its velocity, spatial (eq. 12)")
      .def_readonly("lam", &CurveReference::lambda)
      .def_readonly("distance", &CurveReference::distance)
      .def_readonly("status", &CurveReference::status)
      .def_readonly("evaluations", &CurveReference::evaluations);
  def_renamed(curve_reference, "g_d", "X_WD");
  def_renamed(curve_reference, "V_d", "V_WD");

  py::class_<CurveSearch>(m, "CurveSearch", "Nearest reference on a curve, eq. 14.")
      .def(py::init([](const Curve& curve, int grid, int max_evaluations, double tolerance) {
             return new CurveSearch(curve, CurveSearchOptions{grid, max_evaluations, tolerance});
           }),
           py::arg("curve"), py::arg("grid") = 256, py::arg("max_evaluations") = 64,
           py::arg("tolerance") = 1e-12, py::keep_alive<1, 2>())
      .def(
          "initialize",
          [](CurveSearch& s, const py::object& g, double t) {
            return checked(s.initialize(cv::pose(g, "CurveSearch.initialize: g"), t));
          },
          py::arg("g"), py::arg("t"), "Global traversal over lambda.")
      .def(
          "update",
          [](CurveSearch& s, const py::object& g, double t) {
            return checked(s.update(cv::pose(g, "CurveSearch.update: g"), t));
          },
          py::arg("g"), py::arg("t"), "Local search warm-started from the last lambda.")
      .def_property_readonly("initialized", &CurveSearch::initialized);

  py::class_<Surface, PySurface>(m, "Surface",
                                 "Implicit surface f(x, t) = 0 (f > 0 outside); subclass and "
                                 "define value(x, t), optionally gradient and hessian.")
      .def(py::init<>())
      .def(
          "value",
          [](const Surface& s, const py::object& x, double t) {
            return s.value(cv::vector<3>(x, "Surface.value: x"), t);
          },
          py::arg("x"), py::arg("t"))
      .def(
          "gradient",
          [](const Surface& s, const py::object& x, double t) {
            return s.gradient(cv::vector<3>(x, "Surface.gradient: x"), t);
          },
          py::arg("x"), py::arg("t"))
      .def(
          "hessian",
          [](const Surface& s, const py::object& x, double t) {
            return s.hessian(cv::vector<3>(x, "Surface.hessian: x"), t);
          },
          py::arg("x"), py::arg("t"))
      .def(
          "closest_point",
          [](const Surface& s, const py::object& p, double t, const py::object& guess,
             const py::object& fallback_normal) {
            const Vec3 pp = cv::vector<3>(p, "Surface.closest_point: p");
            const Vec3 g0 = guess.is_none() ? s.initial_guess(pp, t)
                                            : cv::vector<3>(guess, "Surface.closest_point: guess");
            Vec3 foot, normal;
            const uint32_t status = s.closest_point(
                pp, t, g0, cv::vector<3>(fallback_normal, "Surface.closest_point: fallback_normal"),
                &foot, &normal);
            raise_kept_python_error();
            return py::make_tuple(foot, normal, status);
          },
          py::arg("p"), py::arg("t"), py::arg("guess") = py::none(),
          py::arg("fallback_normal") = Vec3(Vec3::UnitZ()),
          "(foot, unit normal, status) of the point of the surface nearest p.")
      .def(
          "state",
          [](const Surface& s, double t) -> py::object {
            EnvironmentState st;
            if (!s.state(t, &st)) return py::none();
            return state_dict(st);
          },
          py::arg("t"),
          "The surface at t as measured state (kind, t_env, params, dparams, ddparams: "
          "environment_t's layout), exact derivatives; None for a surface without one.");

  py::class_<Sphere, Surface>(m, "Sphere", "Sphere of radius r0 + dr sin(w t), fixed centre.")
      .def(py::init([](const py::object& center, double r0, double dr, double w) {
             return new Sphere(cv::vector<3>(center, "Sphere: center"), r0, dr, w);
           }),
           py::arg("center"), py::arg("r0"), py::arg("dr") = 0.0, py::arg("w") = 0.0)
      .def("radius", &Sphere::radius, py::arg("t"));

  py::class_<MovingPlane, Surface>(m, "MovingPlane",
                                   "Plane through point + amplitude sin(w t) n, unit normal n.")
      .def(py::init(
               [](const py::object& point, const py::object& normal, double amplitude, double w) {
                 return new MovingPlane(cv::vector<3>(point, "MovingPlane: point"),
                                        cv::vector<3>(normal, "MovingPlane: normal"), amplitude, w);
               }),
           py::arg("point"), py::arg("normal"), py::arg("amplitude") = 0.0, py::arg("w") = 0.0);

  py::class_<Ellipsoid, Surface>(m, "Ellipsoid",
                                 "Ellipsoid with principal axes R and semi-axes a0 + da sin(w t).")
      .def(py::init([](const py::object& center, const py::object& R, const py::object& a0,
                       const py::object& da, double w) {
             return new Ellipsoid(
                 cv::vector<3>(center, "Ellipsoid: center"), cv::rotation(R, "Ellipsoid: R"),
                 cv::vector<3>(a0, "Ellipsoid: a0"), cv::vector<3>(da, "Ellipsoid: da"), w);
           }),
           py::arg("center"), py::arg("R"), py::arg("a0"), py::arg("da") = Vec3(Vec3::Zero()),
           py::arg("w") = 0.0);

  m.def(
      "environment_kinds",
      [] {
        py::dict d;
        for (const EnvironmentKind k : kEnvironmentKinds) {
          d[environment_kind_name(k)] = py::make_tuple(int(k), environment_param_count(k));
        }
        return d;
      },
      "{name: (environment_t kind code, number of parameters)}.");

  m.def(
      "extrapolate",
      [](const std::string& kind, double t_env, const py::object& params, const py::object& dparams,
         const py::object& ddparams, double t) {
        const EnvironmentState st =
            state_from(kind, t_env, params, dparams, ddparams, "extrapolate");
        if (!std::isfinite(t)) {
          throw py::value_error("extrapolate: t = " + std::to_string(t) +
                                ": expected a finite time [s]");
        }
        Eigen::VectorXd out(st.num_params);
        extrapolate(st, t, out.data());
        return out;
      },
      py::arg("kind"), py::arg("t_env"), py::arg("params"), py::arg("dparams"), py::arg("ddparams"),
      py::arg("t"),
      "One environment state's parameters at t, by its second-order polynomial: p + dp h + ddp "
      "h^2 / 2, h = t - t_env (environment_t's layout per kind; a bad state is a ValueError). "
      "The daemon adds a third-order term from the state before (MeasuredEnvironment).");

  py::class_<MeasuredSurface, Surface>(
      m, "MeasuredSurface",
      "A surface known only as measured state, extrapolated to any t by its derivatives: "
      "p(t) = p + dp (t - t_env) + ddp (t - t_env)^2 / 2.")
      .def(py::init([](const std::string& kind, double t_env, const py::object& params,
                       const py::object& dparams, const py::object& ddparams) {
             return new MeasuredSurface(
                 state_from(kind, t_env, params, dparams, ddparams, "MeasuredSurface"));
           }),
           py::arg("kind"), py::arg("t_env"), py::arg("params"), py::arg("dparams") = py::none(),
           py::arg("ddparams") = py::none())
      .def(
          "set_state",
          [](MeasuredSurface& m, const std::string& kind, double t_env, const py::object& params,
             const py::object& dparams, const py::object& ddparams) {
            return m.set_state(
                state_from(kind, t_env, params, dparams, ddparams, "MeasuredSurface.set_state"));
          },
          py::arg("kind"), py::arg("t_env"), py::arg("params"), py::arg("dparams") = py::none(),
          py::arg("ddparams") = py::none(), "Replaces the state (the kind may change).");

  py::class_<MeasuredEnvironment>(
      m, "MeasuredEnvironment",
      "The environment as the daemon knows it: the surface or circle the latest state "
      "describes (the kind may change), as a reference source for RtCycle. Each state's third "
      "derivative is the change of ddparams since the previous state of its kind over their "
      "time apart (at most JERK_SPAN [s]; else none; the same state set again keeps its own).")
      .def_readonly_static("JERK_SPAN", &MeasuredEnvironment::kJerkSpan)
      .def(py::init<>())
      .def(
          "set_state",
          [](MeasuredEnvironment& e, const std::string& kind, double t_env,
             const py::object& params, const py::object& dparams, const py::object& ddparams) {
            return e.set_state(state_from(kind, t_env, params, dparams, ddparams,
                                          "MeasuredEnvironment.set_state"));
          },
          py::arg("kind"), py::arg("t_env"), py::arg("params"), py::arg("dparams") = py::none(),
          py::arg("ddparams") = py::none())
      .def(
          "reference",
          [](MeasuredEnvironment& e, const py::object& g, double t) {
            const Reference& r = e.reference(cv::pose(g, "MeasuredEnvironment.reference: g"), t);
            return py::make_tuple(r.g_d.matrix(), r.V_d, r.status);
          },
          py::arg("g"), py::arg("t"),
          "(g_d, V_d, status): the reference for the tool pose g at t (warm-started).")
      .def(
          "freeze",
          [](MeasuredEnvironment& e, double until, double standoff) {
            if (!std::isfinite(until)) {
              throw py::value_error("MeasuredEnvironment.freeze: until = " + std::to_string(until) +
                                    ": expected a finite time [s]");
            }
            if (!std::isfinite(standoff)) {
              throw py::value_error("MeasuredEnvironment.freeze: standoff = " +
                                    std::to_string(standoff) + ": expected a finite length [m]");
            }
            e.freeze(until, standoff);
          },
          py::arg("until"), py::arg("standoff") = 0.0,
          "The constraint stops where the newest state puts it at `until` [s], with zero "
          "rates, until the next state (the daemon's freeze on a stale environment), offset by "
          "`standoff` [m] along its normal (its retract).")
      .def(
          "params",
          [](const MeasuredEnvironment& e, double t) {
            if (!std::isfinite(t)) {
              throw py::value_error("MeasuredEnvironment.params: t = " + std::to_string(t) +
                                    ": expected a finite time [s]");
            }
            Eigen::VectorXd out(e.state().num_params);
            extrapolate(e.state(), t, out.data());
            return out;
          },
          py::arg("t"),
          "The newest state's parameters at t, by its third-order polynomial, as the daemon "
          "extrapolates them (environment_t's layout per kind; a freeze does not change them).")
      .def_property_readonly("frozen", &MeasuredEnvironment::frozen)
      .def_property_readonly("kind", [](const MeasuredEnvironment& e) {
        return std::string(environment_kind_name(e.kind()));
      });

  py::class_<Reference> reference(m, "Reference", "X_WD, V_WD (eq. 12), allowable screws, status.");
  reference
      .def_property_readonly(
          "X_WD", [](const Reference& r) { return r.g_d.matrix(); }, "the reference pose g_d")
      .def_readonly("V_WD", &Reference::V_d, "[rad/s, m/s] its velocity, spatial (eq. 12)")
      .def_property_readonly("screws",
                             [](const Reference& r) {
                               return Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>(
                                   r.screws.S.leftCols(r.screws.size).transpose());
                             })
      .def_readonly("status", &Reference::status);
  def_renamed(reference, "g_d", "X_WD");
  def_renamed(reference, "V_d", "V_WD");

  py::class_<SurfaceTracker>(m, "SurfaceTracker",
                             "Reference on a surface, eq. 15: foot point, normal as z, nearest "
                             "roll.")
      .def(py::init<const Surface&>(), py::arg("surface"), py::keep_alive<1, 2>())
      .def(
          "update",
          [](SurfaceTracker& s, const py::object& g, double t) {
            return checked(s.update(cv::pose(g, "SurfaceTracker.update: g"), t));
          },
          py::arg("g"), py::arg("t"));
}

}  // namespace dvf_rt
