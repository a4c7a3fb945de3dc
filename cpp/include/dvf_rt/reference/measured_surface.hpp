// A surface known only as measured state (environment_state.hpp): the daemon's view of the
// deforming environment. Every evaluation at time t uses the state extrapolated to t, so the
// reference, its velocity V_d (eq. 12) and the DFT forecast all follow the same model. The
// real-time side owns its copy; set_state() replaces it (no allocation, no lock).
#pragma once

#include "dvf_rt/reference/surface.hpp"

namespace dvf_rt {

class MeasuredSurface final : public Surface {
 public:
  // Throws std::invalid_argument for an invalid initial state.
  explicit MeasuredSurface(const EnvironmentState& initial);
  // Replaces the state (the kind may change: the daemon learns the constraint from messages);
  // an invalid one is refused (false, the old one kept).
  bool set_state(const EnvironmentState& state) noexcept;
  const EnvironmentState& state() const { return state_; }

  double value(const Vec3& x, double t) const override;
  Vec3 gradient(const Vec3& x, double t) const override;
  Mat3 hessian(const Vec3& x, double t) const override;
  uint32_t closest_point(const Vec3& p, double t, const Vec3& guess, const Vec3& fallback_normal,
                         Vec3* foot, Vec3* normal) const override;
  Vec3 initial_guess(const Vec3& p, double t) const override;
  // The step of V_d's time derivative is 1e-3 of it: 0.1 ms, where the quadratic model's
  // 5-point derivative is exact.
  double time_scale() const override { return 0.1; }
  bool state(double t, EnvironmentState* out) const override;
  // Sphere and plane in closed form; the ellipsoid through time_derivative().
  bool foot_velocity(const Vec3& p, const Vec3& foot, const Vec3& normal, double t, Vec3* v_foot,
                     Vec3* n_dot) const override;
  // The ellipsoid with a fixed centre and fixed axes; false otherwise (numerical V_d).
  bool time_derivative(const Vec3& x, double t, double* f_t, Vec3* grad_t) const override;

  // The shapes at t; extrapolated radii and semi-axes are kept >= 1e-6 m.
  SphereShape sphere(double t) const;
  PlaneShape plane(double t) const;
  EllipsoidShape ellipsoid(double t) const;

 private:
  EnvironmentState state_;
};

}  // namespace dvf_rt
