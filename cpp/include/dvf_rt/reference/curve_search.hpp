// The nearest reference on a curve (paper eq. 14): a global traversal, then a warm local
// search each cycle. update() is allocation-free and never throws; its cost is bounded by the
// iteration caps of its options; problems are status flags (common/status.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/reference/curve.hpp"

namespace dvf_rt {

struct CurveSearchOptions {
  int grid = 256;            // samples of the global traversal
  int max_evaluations = 64;  // cap of one local search (objective + gradient evaluations)
  double tolerance = 1e-12;  // on lambda
};

struct CurveReference {
  SE3 g_d;
  Vec6 V_t = Vec6::Zero();  // eq. 13 at the minimiser
  Vec6 V_d = Vec6::Zero();  // eq. 12 at the minimiser
  double lambda = 0.0;
  double distance = 0.0;  // ||g_d^-1 g||_G
  uint32_t status = kOk;
  int evaluations = 0;
};

// The nearest reference on a curve, eq. 14: a global traversal initialises, then each cycle
// a local search from the last lambda follows the decreasing norm to the nearest local
// minimum along the descent, so the reference never jumps to a far branch while the near
// one is still a minimum. The curve must outlive the search.
class CurveSearch {
 public:
  CurveSearch(const Curve& curve, const CurveSearchOptions& options = {});
  // A non-finite pose or time holds the last reference, flagged kBadInput.
  CurveReference initialize(const SE3& g, double t) noexcept;
  CurveReference update(const SE3& g, double t) noexcept;  // initialize() on the first call
  bool initialized() const { return initialized_; }

 private:
  struct Sample {
    double lambda, phi, dphi;
  };
  Sample evaluate(double lambda, const SE3& g, double t, int* evals) const;
  CurveReference descend(double lambda0, double step, const SE3& g, double t);
  CurveReference finish(double lambda, const SE3& g, double t, uint32_t status, int evals);

  const Curve& curve_;
  CurveSearchOptions options_;
  std::vector<double> grid_phi_;  // the global traversal's samples, sized once at set-up
  bool initialized_ = false;
  CurveReference last_;
};

}  // namespace dvf_rt
