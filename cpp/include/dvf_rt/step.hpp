// One control cycle of the DVF: reference on the constraint, then the controller. The
// simulator and the daemon both run this, so the same inputs and timing give the same outputs.
#pragma once

#include <cstdint>

#include "dvf_rt/controller.hpp"
#include "dvf_rt/reference.hpp"

namespace dvf_rt {

// Where the reference comes from. reference() is allocation-free and never throws.
struct Reference {
  SE3 g_d;
  Vec6 V_d = Vec6::Zero();  // spatial, eq. 12
  ScrewSet screws;          // allowable screws, spatial frame, c_i = 1
  uint32_t status = kOk;
};

class ReferenceSource {
 public:
  virtual ~ReferenceSource() = default;
  virtual Reference reference(const SE3& g, double t) = 0;
};

// Non-holonomic: a surface with free roll (eq. 15); screws S1..S3 of the sphere experiment.
class SurfaceSource final : public ReferenceSource {
 public:
  explicit SurfaceSource(const Surface& surface) : tracker_(surface) {}
  Reference reference(const SE3& g, double t) override;

 private:
  SurfaceTracker tracker_;
};

// Holonomic: a curve (eq. 14); the allowable screw is the tangent screw V_t (eq. 13), scaled
// to unit speed of the reference point (unit_screw_at).
class CurveSource final : public ReferenceSource {
 public:
  explicit CurveSource(const Curve& curve, const CurveSearchOptions& options = {})
      : search_(curve, options) {}
  Reference reference(const SE3& g, double t) override;

 private:
  CurveSearch search_;
};

// A fixed configuration with given allowable screws (possibly none).
class FixedSource final : public ReferenceSource {
 public:
  explicit FixedSource(const SE3& g_d, const ScrewSet& screws = {}) : g_d_(g_d), screws_(screws) {}
  Reference reference(const SE3& g, double t) override;

 private:
  SE3 g_d_;
  ScrewSet screws_;
};

struct StepTiming {
  double control_period = 0.005;  // [s] T: the command is held for T (sample-and-hold)
  double transport_delay = 0.0;   // [s] command to proxy
};

struct StepOutput {
  ControllerOutput control;
  Reference reference;  // at the instant the law was evaluated for
  double t_ref = 0.0;   // [s] that instant: t, or t + delay + T/2 with DFT
};

// One control cycle. With feed-forward `dft` the reference is forecast to the instant the
// command acts on average, t + delay + T/2, and looked up at the proxy pose predicted there
// from the command it is executing, g exp((delay + T/2) V_active): the forecast covers the
// environment's motion and the proxy's own (which removes the drift ~ v^2 T / (2 r k_p) of a
// discrete proxy sliding along a curved surface). `none` and `dc` use the reference at t.
class DvfStep {
 public:
  DvfStep(ReferenceSource& source, const ControllerConfig& config, const StepTiming& timing);
  StepOutput update(double t, const SE3& g, const Vec6& F_b, const Vec6& V_active);
  Controller& controller() { return controller_; }
  const StepTiming& timing() const { return timing_; }

 private:
  ReferenceSource& source_;
  Controller controller_;
  StepTiming timing_;
};

}  // namespace dvf_rt
