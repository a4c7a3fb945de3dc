// Where the controller's reference comes from: a surface (eq. 15), a curve (eq. 14) or a fixed
// pose, behind one interface that the per-cycle step calls.
#pragma once

#include "dvf_rt/reference/curve_search.hpp"
#include "dvf_rt/reference/reference.hpp"
#include "dvf_rt/reference/surface_tracker.hpp"

namespace dvf_rt {

// Where the reference comes from. reference() is allocation-free and never throws; its result
// lives in the source until the next call (the cycle reads it without a copy).
class ReferenceSource {
 public:
  virtual ~ReferenceSource() = default;
  virtual const Reference& reference(const SE3& g, double t) noexcept = 0;
};

// Non-holonomic: a surface with free roll (eq. 15); screws S1..S3 of the sphere experiment.
class SurfaceSource final : public ReferenceSource {
 public:
  explicit SurfaceSource(const Surface& surface) : tracker_(surface) {}
  const Reference& reference(const SE3& g, double t) noexcept override;

 private:
  SurfaceTracker tracker_;
};

// Holonomic: a curve (eq. 14); the allowable screw is the tangent screw V_t (eq. 13), scaled
// to unit speed of the reference point (unit_screw_at).
class CurveSource final : public ReferenceSource {
 public:
  explicit CurveSource(const Curve& curve, const CurveSearchOptions& options = {})
      : search_(curve, options) {}
  const Reference& reference(const SE3& g, double t) noexcept override;

 private:
  CurveSearch search_;
  Reference out_;
};

// A fixed configuration with given allowable screws (possibly none).
class FixedSource final : public ReferenceSource {
 public:
  explicit FixedSource(const SE3& g_d, const ScrewSet& screws = {})
      : out_{g_d, Vec6::Zero(), screws} {}
  const Reference& reference(const SE3& g, double t) noexcept override;

 private:
  const Reference out_;
};

}  // namespace dvf_rt
