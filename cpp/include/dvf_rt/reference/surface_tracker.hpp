// The reference on a deforming surface with free roll about the tool axis (paper eq. 15 with
// the full-turn closed form of MATH.md) and its velocity V_d (eq. 12).
#pragma once

#include "dvf_rt/reference/reference.hpp"
#include "dvf_rt/reference/surface.hpp"

namespace dvf_rt {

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
  // Screws S1 = (0, r_x), S2 = (0, r_y), S3 = (r_z, p_d x r_z), c_i = 1; V_d is the
  // reference's motion from the deformation alone (eq. 12).
  const Reference& update(const SE3& g, double t) noexcept;

 private:
  // g_d at time t for a fixed tool pose; warm-starts from and updates `foot`. With V_d, also
  // the closed-form V_d (eq. 12) when the surface has one (*has_velocity: whether it has).
  SE3 reference_at(const SE3& g, double t, Vec3* foot, uint32_t* status, Vec6* V_d = nullptr,
                   bool* has_velocity = nullptr) const;

  const Surface& surface_;
  bool has_foot_ = false;
  Vec3 foot_ = Vec3::Zero();
  Reference last_;
};

// The smallest rotation taking unit vector a to unit vector b. For b = -a the axis is
// `perpendicular` (a unit vector normal to a) and *ambiguous is set.
Mat3 swing_rotation(const Vec3& a, const Vec3& b, const Vec3& perpendicular, bool* ambiguous);
// The spatial angular velocity of swing_rotation(a, b) when b moves at b_dot (a fixed, b != -a).
Vec3 swing_rate(const Vec3& a, const Vec3& b, const Vec3& b_dot);

}  // namespace dvf_rt
