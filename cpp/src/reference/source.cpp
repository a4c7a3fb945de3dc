#include "dvf_rt/reference/source.hpp"

namespace dvf_rt {

Reference SurfaceSource::reference(const SE3& g, double t) noexcept {
  const SurfaceReference& r = tracker_.update(g, t);
  return {r.g_d, r.V_d, r.screws, r.status};
}

Reference CurveSource::reference(const SE3& g, double t) noexcept {
  const CurveReference r = search_.update(g, t);
  Reference out{r.g_d, r.V_d, {}, r.status};
  if (r.V_t.norm() > 0.0) out.screws.push(unit_screw_at(r.V_t, r.g_d), 1.0);
  return out;
}

Reference FixedSource::reference(const SE3&, double) noexcept {
  return {g_d_, Vec6::Zero(), screws_, kOk};
}

}  // namespace dvf_rt
