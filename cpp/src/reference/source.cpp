#include "dvf_rt/reference/source.hpp"

namespace dvf_rt {

const Reference& SurfaceSource::reference(const SE3& g, double t) noexcept {
  return tracker_.update(g, t);
}

const Reference& CurveSource::reference(const SE3& g, double t) noexcept {
  const CurveReference r = search_.update(g, t);
  out_.g_d = r.g_d;
  out_.V_d = r.V_d;
  out_.status = r.status;
  out_.screws.size = 0;
  if (r.V_t.norm() > 0.0) out_.screws.push(unit_screw_at(r.V_t, r.g_d), 1.0);
  return out_;
}

const Reference& FixedSource::reference(const SE3&, double) noexcept { return out_; }

}  // namespace dvf_rt
