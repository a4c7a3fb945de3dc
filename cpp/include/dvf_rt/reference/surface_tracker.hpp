// The reference on a deforming surface with free roll about the tool axis (paper eq. 15 with
// the full-turn closed form of MATH.md) and its velocity V_d (eq. 12).
#pragma once

#include <cstdint>

#include "dvf_rt/common/status.hpp"
#include "dvf_rt/math/compliance.hpp"
#include "dvf_rt/reference/surface.hpp"

namespace dvf_rt {

struct SurfaceReference {
  SE3 g_d;
  Vec6 V_d = Vec6::Zero();  // eq. 12: the reference's motion from the deformation alone
  ScrewSet screws;          // S1 = (0, r_x), S2 = (0, r_y), S3 = (r_z, p_d x r_z), c_i = 1
  uint32_t status = kOk;
};

// The reference on a surface (eq. 15 with MATH.md's full-turn closed form): the foot point of
// the tool tip, the normal as z axis and, among all rolls about it, the rotation nearest the
// tool's own: R_d = S R with S the smallest rotation taking the tool axis R e_z to the normal
// (twist-swing decomposition). When the axis already is the normal, R_d = R. The surface must
// outlive the tracker.
class SurfaceTracker {
 public:
  explicit SurfaceTracker(const Surface& surface);
  // A non-finite pose or time holds the last reference, flagged kBadInput. The result lives
  // in the tracker until the next call.
  const SurfaceReference& update(const SE3& g, double t) noexcept;

 private:
  // g_d at time t for a fixed tool pose; warm-starts from and updates `foot`. With v_foot,
  // also the surface's closed-form foot velocity (*has_velocity: whether it has one).
  SE3 reference_at(const SE3& g, double t, Vec3* foot, uint32_t* status, Vec3* v_foot = nullptr,
                   bool* has_velocity = nullptr) const;

  const Surface& surface_;
  bool has_foot_ = false;
  Vec3 foot_ = Vec3::Zero();
  SurfaceReference last_;
};

// The smallest rotation taking unit vector a to unit vector b. For b = -a the axis is
// `perpendicular` (a unit vector normal to a) and *ambiguous is set.
Mat3 swing_rotation(const Vec3& a, const Vec3& b, const Vec3& perpendicular, bool* ambiguous);

}  // namespace dvf_rt
