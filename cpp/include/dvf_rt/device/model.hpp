// The haptic device's model: a URDF read into an Orocos KDL chain, with its kinematics and
// dynamics (M qdd + C qd + G = tau; MATH.md). Pinocchio's split: a const DeviceModel, and a
// DeviceData workspace (KDL solvers and buffers, allocated once) for each user of a model.
// KDL's headers stay in the implementation: including this header does not pull them in.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "dvf_rt/math/se3.hpp"

namespace KDL {
class Chain;
}

namespace dvf_rt {

using VecX = Eigen::VectorXd;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

class DeviceModel {
 public:
  // Parses a URDF (file or XML text) with urdfdom and builds the chain from `base` to `tip`.
  // Throws std::invalid_argument naming the file and the problem (unreadable, no such link,
  // a joint that is not revolute, prismatic or fixed, ...).
  static DeviceModel from_urdf_file(const std::string& path, const std::string& base,
                                    const std::string& tip);
  static DeviceModel from_urdf_string(const std::string& xml, const std::string& base,
                                      const std::string& tip, const std::string& where);

  int dof() const { return dof_; }
  const KDL::Chain& chain() const { return *chain_; }
  const std::vector<std::string>& joint_names() const { return names_; }
  const VecX& lower() const { return lower_; }  // [rad] joint limits
  const VecX& upper() const { return upper_; }
  const VecX& damping() const { return damping_; }          // [N m s/rad] viscous
  const VecX& friction() const { return friction_; }        // [N m] Coulomb
  const VecX& velocity_limit() const { return velocity_; }  // [rad/s] inf where none
  const Vec3& gravity() const { return gravity_; }          // [m/s^2] in base axes

  // Joint friction tau_f = b qd + f_c tanh(qd / v_s), v_s = kCoulombSmoothing.
  static constexpr double kCoulombSmoothing = 0.01;  // [rad/s]
  void friction_torque(const VecX& qd, VecX* tau) const;
  bool within_limits(const double* q, double margin = 0.0) const;

 private:
  std::shared_ptr<const KDL::Chain> chain_;
  int dof_ = 0;
  std::vector<std::string> names_;
  VecX lower_, upper_, damping_, friction_, velocity_;
  Vec3 gravity_ = Vec3(0.0, 0.0, -9.81);
};

// Workspace for one user of a model: KDL solvers and buffers (src/device/device_data.hpp).
struct DeviceData;
struct DeviceDataDeleter {
  void operator()(DeviceData* data) const;
};
using DeviceDataPtr = std::unique_ptr<DeviceData, DeviceDataDeleter>;
DeviceDataPtr make_device_data(const DeviceModel& model);

// Kinematics and dynamics, computed by KDL into `data` (allocation-free).
SE3 device_fk(const DeviceModel& model, DeviceData& data, const VecX& q);
// Spatial Jacobian, rotation first: V^s = gdot g^-1 = J qd, 6 x n; returns the stylus pose it
// needed on the way (the forward kinematics at q).
SE3 device_jacobian(const DeviceModel& model, DeviceData& data, const VecX& q, Mat6X* J);
void device_mass_matrix(const DeviceModel& model, DeviceData& data, const VecX& q,
                        Eigen::MatrixXd* M);
// C(q, qd) qd.
void device_coriolis(const DeviceModel& model, DeviceData& data, const VecX& q, const VecX& qd,
                     VecX* c);
void device_gravity(const DeviceModel& model, DeviceData& data, const VecX& q, VecX* g);
// The generalized momentum p = M(q) qd and C(q, qd)^T qd in one recursive pass, O(n), exact.
// With S_i joint i's screw and V_i the twist of the link after it (both spatial, rotation
// first) and H_i = sum of I_k V_k over the links k moved by joint i (their spatial momenta):
//   p_i = S_i . H_i,   (C^T qd)_i = dT/dq_i = H_i . [V_i, S_i]
// (T = qd^T M qd / 2, and dT/dq = Mdot qd - C qd = C^T qd by Lagrange's equations and
// Mdot = C + C^T; derived in docs/estimator.md). Allocation-free.
// Given J (6 x n) and X_BS, also the spatial Jacobian (its columns are the screws S_i) and the
// stylus pose the pass went through, as device_jacobian gives them.
void device_momentum(const DeviceModel& model, DeviceData& data, const VecX& q, const VecX& qd,
                     VecX* p, VecX* ct_qd, Mat6X* J = nullptr, SE3* X_BS = nullptr);
}  // namespace dvf_rt
