// The haptic device: URDF -> KDL chain, the surgeon's wrench from its joints (paper eq. 29),
// and a virtual device for experiments without hardware.
//
//   J^T(q) F^s = M(q) qdd + C(q, qd) qd (+ joint friction),   F^b = Ad*_g F^s          (eq. 29)
//
// with gravity removed (the device compensates it) and the standard M qdd + C qd + G = tau,
// tau = J^T F convention (MATH.md). J is the spatial Jacobian with rotation first, so
// V^s = J qd and F^s = (m, f) is the wrench about the base origin in base axes.
//
// Pinocchio's split: a const DeviceModel, and a DeviceData workspace that holds the KDL
// solvers and buffers, allocated once; the estimator and the virtual device own one each.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dvf_rt/se3.hpp"
#include "dvf_rt/status.hpp"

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

  int dof() const { return static_cast<int>(chain_.getNrOfJoints()); }
  const KDL::Chain& chain() const { return chain_; }
  const std::vector<std::string>& joint_names() const { return names_; }
  const VecX& lower() const { return lower_; }  // [rad] joint limits
  const VecX& upper() const { return upper_; }
  const VecX& damping() const { return damping_; }          // [N m s/rad] viscous
  const VecX& friction() const { return friction_; }        // [N m] Coulomb
  const VecX& velocity_limit() const { return velocity_; }  // [rad/s] inf where none
  const Vec3& gravity() const { return gravity_; }          // [m/s^2] in base axes

  // Joint friction tau_f = b qd + f_c tanh(qd / v_s), v_s = 0.01 rad/s.
  void friction_torque(const VecX& qd, VecX* tau) const;
  bool within_limits(const double* q, double margin = 0.0) const;

 private:
  KDL::Chain chain_;
  std::vector<std::string> names_;
  VecX lower_, upper_, damping_, friction_, velocity_;
  Vec3 gravity_ = Vec3(0.0, 0.0, -9.81);
};

// Workspace for one user of a model: KDL solvers and buffers, allocated once.
struct DeviceData {
  explicit DeviceData(const DeviceModel& model);
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainDynParam dyn;  // with gravity
  KDL::ChainIdSolver_RNE id_no_gravity;
  KDL::ChainFdSolver_RNE fd;  // with gravity
  KDL::JntArray q, qd, qdd, tau, tmp;
  KDL::Jacobian J;
  KDL::JntSpaceInertiaMatrix M;
  KDL::Wrenches f_ext;
  KDL::Frame frame;
};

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

// ---- Estimator (eq. 29) --------------------------------------------------------------------

struct EstimatorConfig {
  double sample_rate = 1000.0;  // [Hz] joint samples pushed (the Omni's servo loop)
  int downsample = 5;           // [-] keep every n-th sample (the paper: 200 Hz)
  // Savitzky-Golay filter on the down-sampled joints: a polynomial of `order` fitted by least
  // squares to the last `window` samples (odd) gives q, qd and qdd at the window's centre.
  // Linear phase: every frequency is delayed by exactly (window - 1) / 2 samples of
  // downsample / sample_rate (100 ms for the defaults); its response is flat well past the
  // hand's few hertz, and it differentiates a polynomial of `order` exactly.
  int window = 41;
  int order = 4;
  // The least squares run on the dimensionless J' = diag(I, I / L) J (rad and m mixed
  // otherwise): in its singular values a normal pose of the Omni is ~0.2-0.3, one within
  // 0.1 rad of the wrist or elbow singularity < 0.15.
  double length_scale = 0.1;         // [m] L
  double damping = 0.05;             // [-] largest damping lambda
  double singular_threshold = 0.05;  // [-] sigma_min of J' below which lambda > 0 (flagged)
  bool compensate_friction = true;   // add the model's joint friction to eq. 29
  double max_gap = 0.02;             // [s] samples further apart than this are a gap
  double decay_time = 0.02;          // [s] time constant of the estimate's decay in a gap
};

// Throws std::invalid_argument "<where>: ..." for a bad configuration.
void check_estimator_config(const EstimatorConfig& config, const std::string& where);

struct WrenchEstimate {
  double t = 0.0;           // [s] time the estimate refers to: last sample - delay()
  Vec6 F_s = Vec6::Zero();  // [N m, N] manual wrench about the base origin, base axes
  Vec6 F_b = Vec6::Zero();  // [N m, N] the same in the stylus frame, Ad*_g F^s
  SE3 g;                    // stylus pose (filtered joints)
  uint32_t status = kOk;    // kSingular, kGap, kStale, kRejectedSample (this sample)
};

struct EstimatorCounters {
  long accepted = 0, non_finite = 0, backwards = 0, out_of_limits = 0, gaps = 0;
};

class WrenchEstimator {
 public:
  WrenchEstimator(const DeviceModel& model, const EstimatorConfig& config);  // throws
  // One joint sample (n = dof values) at time t [s]. A non-finite sample, a time that does not
  // advance, or angles outside the joint limits are rejected (counted, flagged, ignored).
  // After a gap longer than max_gap the filter restarts from the new sample.
  uint32_t push(double t, const double* q);
  // The latest estimate as seen at time t: past max_gap since the last accepted sample it
  // decays as exp(-(t - t_last - max_gap) / decay_time) and is flagged kStale; it is zero and
  // kStale too until the filter's window has filled (at the start and after a gap).
  WrenchEstimate estimate(double t) const;
  const EstimatorCounters& counters() const { return counters_; }
  // The filter's delay [s]: an estimate refers to the joints this long before its sample.
  double delay() const;

 private:
  void update_estimate();

  const DeviceModel& model_;
  EstimatorConfig config_;
  DeviceData data_;
  VecX c0_, c1_, c2_;                              // filter rows for q, qd, qdd (oldest first)
  Eigen::Matrix<double, Eigen::Dynamic, 6> ring_;  // the last `window` down-sampled samples
  int head_ = 0, filled_ = 0;                      // next row to write, rows written
  VecX q_f_, qd_f_, qdd_f_, tau_, tau_f_;
  Mat6X J_;
  bool started_ = false;
  double t_last_ = 0.0;
  long count_ = 0;
  uint32_t status_ = kOk;
  WrenchEstimate last_;
  EstimatorCounters counters_;
};

// Maps a stylus-frame wrench to the proxy's body frame: with R_map the rotation from the
// device base to the proxy's world (identity: parallel axes, as in the paper) and `scale` the
// force scale, F^b_proxy = scale (R_p^T R_map R_s m, R_p^T R_map R_s f).
Vec6 map_wrench_to_proxy(const Vec6& F_b_stylus, const SE3& g_stylus, const SE3& g_proxy,
                         const Mat3& R_map, double scale);

// ---- Virtual device -----------------------------------------------------------------------

struct VirtualDeviceConfig {
  double rate = 1000.0;  // [Hz] joint samples out
  int substeps = 2;      // [-] RK4 steps per sample
  // [rad] encoder step, 0: none. An estimate: the Omni's motor encoders read the actuated
  // joints through its capstan drive (~1e-4 rad, 0.013 mm at the tip; its nominal tip
  // resolution is 0.055 mm).
  double quantization = 1e-4;
  double noise = 0.0;  // [rad] standard deviation of the measurement noise
  uint64_t seed = 0;
  // Past a joint limit a critically damped spring-damper of this natural frequency, scaled by
  // the joint's own inertia M_ii(q0) (a light gimbal link gets a light spring: stable RK4).
  double limit_frequency = 200.0;  // [rad/s]
};

// Forward dynamics of the chain (KDL ChainFdSolver_RNE) under the hand's wrench at the stylus,
// with gravity and the device's gravity compensation G(q), the model's joint damping and
// friction, and soft joint limits: M qdd + C qd + G + tau_f = G + J^T F (+ limits). Joint
// rates are held within the URDF's velocity limits, so no input makes the state diverge.
class VirtualDevice {
 public:
  VirtualDevice(const DeviceModel& model, const VecX& q0, const VirtualDeviceConfig& config);
  // Advance one sample period under the wrench F_b (m, f) at the stylus, stylus frame.
  void step(const Vec6& F_b);
  double time() const { return t_; }
  const VecX& q() const { return q_; }
  const VecX& qd() const { return qd_; }
  // The encoder reading of q: quantised, with noise.
  VecX measured();
  SE3 stylus_pose();

 private:
  void acceleration(const VecX& q, const VecX& qd, const Vec6& F_b, VecX* qdd);

  const DeviceModel& model_;
  VirtualDeviceConfig config_;
  DeviceData data_;
  VecX q_, qd_, k_limit_, b_limit_, tau_f_, k1q_, k1v_, k2q_, k2v_, k3q_, k3v_, k4q_, k4v_, qa_,
      va_;
  double t_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace dvf_rt
