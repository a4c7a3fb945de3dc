#include "source_py.hpp"

#include "convert.hpp"
#include "dvf_rt/reference/measured_environment.hpp"

namespace dvf_rt {

namespace py = pybind11;
namespace cv = py_convert;

ScrewSet screw_set_from(const py::object& S, const std::string& where) {
  if (S.is_none()) return {};
  const cv::Array a = cv::as_array(S, where);
  if (a.ndim() != 2 || a.shape(1) != 6) {
    throw py::value_error(where + ": expected shape (m, 6), got " + cv::shape_str(a));
  }
  if (a.shape(0) == 0) return {};
  const Eigen::MatrixXd rows =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>>(a.data(),
                                                                                  a.shape(0), 6);
  return make_screw_set(rows, Eigen::VectorXd::Ones(rows.rows()), true, where);
}

// A reference source factory from a Surface, a Curve or a fixed 4x4 pose (with its screws).
namespace {
// A reference source owned by Python (a MeasuredEnvironment): the cycle only borrows it.
class Borrowed final : public ReferenceSource {
 public:
  explicit Borrowed(ReferenceSource& source) : source_(source) {}
  const Reference& reference(const SE3& g, double t) noexcept override {
    return source_.reference(g, t);
  }

 private:
  ReferenceSource& source_;
};
}  // namespace

SourceFactory source_factory(const py::object& env, const py::object& screws) {
  if (py::isinstance<MeasuredEnvironment>(env)) {
    MeasuredEnvironment* e = env.cast<MeasuredEnvironment*>();
    return [e] { return std::make_unique<Borrowed>(*e); };
  }
  if (py::isinstance<Surface>(env)) {
    const Surface* s = env.cast<const Surface*>();
    return [s] { return std::make_unique<SurfaceSource>(*s); };
  }
  if (py::isinstance<Curve>(env)) {
    const Curve* c = env.cast<const Curve*>();
    return [c] { return std::make_unique<CurveSource>(*c); };
  }
  const SE3 g_d = cv::pose(env, "environment (a Surface, a Curve or a 4x4 pose)");
  const ScrewSet set = screw_set_from(screws, "screws");
  return [g_d, set] { return std::make_unique<FixedSource>(g_d, set); };
}

}  // namespace dvf_rt
