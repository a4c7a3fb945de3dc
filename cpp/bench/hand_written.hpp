// Hand-written baselines: the sphere reference and the DVF step for one case (the beating
// sphere, logarithmic law, dft, speed and acceleration limits) written out directly, with no
// virtual calls, screw sets or 6x6 matrices: what a tight implementation costs. The suite
// checks that they give our outputs (to 5e-12) before it times them.
#pragma once

#include <algorithm>
#include <cmath>

#include "dvf_rt/control/controller.hpp"
#include "dvf_rt/math/se3.hpp"

namespace dvf_rt::bench {

struct HandSphere {
  Vec3 c;
  double r0, dr, w;
};

// Foot point, minimal swing of the tool axis onto the normal, analytic V_d = (0, r'(t) n).
inline void hand_sphere_reference(const HandSphere& s, const SE3& g, double t, SE3* g_d,
                                  Vec6* V_d) {
  const Vec3 n = (g.p - s.c).normalized();
  const Vec3 a = g.R.col(2);
  const Vec3 k = a.cross(n);
  const double c1 = 1.0 + a.dot(n);
  const double inv = 1.0 / std::sqrt(c1 * c1 + k.squaredNorm());
  const double w = c1 * inv;
  const Vec3 v = k * inv;
  Mat3 swing = 2.0 * v * v.transpose() + hat(Vec3(2.0 * w * v));
  swing.diagonal().array() += w * w - v.squaredNorm();
  const double st = std::sin(s.w * t), ct = std::cos(s.w * t);
  g_d->R = swing * g.R;
  g_d->p = s.c + (s.r0 + s.dr * st) * n;
  *V_d << 0.0, 0.0, 0.0, s.dr * s.w * ct * n;
}

inline double scale_to(const Vec3& x, double limit) {
  const double n = x.norm();
  return limit > 0.0 && n > limit ? limit / n : 1.0;
}

// One control step: forecast pose (one fixed-point step from the command in effect),
// reference, eqs. 19-23, limits. V_prev is the last command.
inline Vec6 hand_step(const HandSphere& s, const ControllerConfig& c, double T, double t,
                      const SE3& g, const Vec6& F, const Vec6& V_active, Vec6* V_prev) {
  const double horizon = 0.5 * T;
  // The limited command at the forecast pose ga.
  auto law = [&](const SE3& ga) {
    SE3 gd;
    Vec6 Vd;
    hand_sphere_reference(s, ga, t + horizon, &gd, &Vd);
    const Mat3 Rt = ga.R.transpose();
    // Body screws (0, R^T x_d), (0, R^T y_d), (R^T z_d, R^T ((p_d - p) x z_d)); C^b F.
    const Vec3 x = Rt * gd.R.col(0), y = Rt * gd.R.col(1), z = Rt * gd.R.col(2);
    const Vec3 m = Rt * (gd.p - ga.p).cross(gd.R.col(2));
    const Vec3 f = F.tail<3>();
    const double roll = z.dot(F.head<3>()) + m.dot(f);
    const Vec6 e = se3_log(gd.inverse() * ga);
    Vec6 V;
    V << c.c_r * roll * z - c.k_p * c.k_r * e.head<3>(),
        c.c_p * (x.dot(f) * x + y.dot(f) * y + roll * m) - c.k_p * e.tail<3>() + Rt * Vd.tail<3>();
    V *= std::min(scale_to(V.head<3>(), c.w_max), scale_to(V.tail<3>(), c.v_max));
    const Vec6 dV = V - *V_prev;
    const double s_acc =
        std::min(scale_to(dV.head<3>(), c.alpha_max * T), scale_to(dV.tail<3>(), c.a_max * T));
    if (s_acc < 1.0) V = *V_prev + s_acc * dV;
    return V;
  };
  const Vec6 guess = law(g * se3_exp(horizon * V_active));
  const Vec6 V = law(g * se3_exp(horizon * guess));
  *V_prev = V;
  return V;
}

}  // namespace dvf_rt::bench
