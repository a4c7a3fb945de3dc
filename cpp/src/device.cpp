#include "dvf_rt/device.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dvf_rt {
namespace {

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::RigidBodyInertia to_kdl(const urdf::InertialSharedPtr& in) {
  if (!in) return KDL::RigidBodyInertia::Zero();
  const KDL::RotationalInertia I(in->ixx, in->iyy, in->izz, in->ixy, in->ixz, in->iyz);
  // URDF gives the inertia about the centre of mass in the inertial frame; move it to the link.
  return to_kdl(in->origin) * KDL::RigidBodyInertia(in->mass, KDL::Vector::Zero(), I);
}

}  // namespace

DeviceModel DeviceModel::from_urdf_file(const std::string& path, const std::string& base,
                                        const std::string& tip) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the URDF file");
  std::stringstream text;
  text << in.rdbuf();
  return from_urdf_string(text.str(), base, tip, path);
}

DeviceModel DeviceModel::from_urdf_string(const std::string& xml, const std::string& base,
                                          const std::string& tip, const std::string& where) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument(where + ": " + what);
  };
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf) fail("not a valid URDF (urdfdom could not parse it)");
  if (!urdf->getLink(base)) fail("no link named '" + base + "' (the chain's base)");
  urdf::LinkConstSharedPtr link = urdf->getLink(tip);
  if (!link) fail("no link named '" + tip + "' (the chain's tip)");

  std::vector<KDL::Segment> segments;
  DeviceModel model;
  std::vector<double> lo, hi, damp, fric, vel;
  std::vector<std::string> names;
  while (link->name != base) {
    const urdf::JointConstSharedPtr joint = link->parent_joint;
    if (!joint) fail("link '" + tip + "' is not below '" + base + "'");
    const KDL::Frame F = to_kdl(joint->parent_to_joint_origin_transform);
    const KDL::Vector axis(joint->axis.x, joint->axis.y, joint->axis.z);
    KDL::Joint kj(joint->name, KDL::Joint::None);
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        kj = KDL::Joint(joint->name, F.p, F.M * axis, KDL::Joint::RotAxis);
        break;
      case urdf::Joint::PRISMATIC:
        kj = KDL::Joint(joint->name, F.p, F.M * axis, KDL::Joint::TransAxis);
        break;
      case urdf::Joint::FIXED:
        break;
      default:
        fail("joint '" + joint->name + "' is neither revolute, prismatic nor fixed");
    }
    if (kj.getType() != KDL::Joint::None) {
      const bool bounded = joint->type != urdf::Joint::CONTINUOUS && joint->limits;
      const double inf = std::numeric_limits<double>::infinity();
      lo.push_back(bounded ? joint->limits->lower : -inf);
      hi.push_back(bounded ? joint->limits->upper : inf);
      damp.push_back(joint->dynamics ? joint->dynamics->damping : 0.0);
      fric.push_back(joint->dynamics ? joint->dynamics->friction : 0.0);
      vel.push_back(joint->limits && joint->limits->velocity > 0.0 ? joint->limits->velocity : inf);
      names.push_back(joint->name);
    }
    segments.emplace_back(link->name, kj, F, to_kdl(link->inertial));
    link = link->getParent();
    if (!link) fail("link '" + tip + "' is not below '" + base + "'");
  }
  for (auto it = segments.rbegin(); it != segments.rend(); ++it) model.chain_.addSegment(*it);
  const int n = static_cast<int>(names.size());
  if (n == 0) fail("the chain from '" + base + "' to '" + tip + "' has no moving joint");
  model.names_.assign(names.rbegin(), names.rend());
  const auto reversed = [n](const std::vector<double>& v) {
    VecX out(n);
    for (int i = 0; i < n; ++i) out(i) = v[n - 1 - i];
    return out;
  };
  model.lower_ = reversed(lo);
  model.upper_ = reversed(hi);
  model.damping_ = reversed(damp);
  model.friction_ = reversed(fric);
  model.velocity_ = reversed(vel);
  return model;
}

void DeviceModel::friction_torque(const VecX& qd, VecX* tau) const {
  constexpr double v_s = 0.01;  // [rad/s] smoothing of the Coulomb term
  for (int i = 0; i < dof(); ++i) {
    (*tau)(i) = damping_(i) * qd(i) + friction_(i) * std::tanh(qd(i) / v_s);
  }
}

bool DeviceModel::within_limits(const double* q, double margin) const {
  for (int i = 0; i < dof(); ++i) {
    if (q[i] < lower_(i) - margin || q[i] > upper_(i) + margin) return false;
  }
  return true;
}

DeviceData::DeviceData(const DeviceModel& model)
    : fk(model.chain()),
      jac(model.chain()),
      dyn(model.chain(),
          KDL::Vector(model.gravity().x(), model.gravity().y(), model.gravity().z())),
      id_no_gravity(model.chain(), KDL::Vector::Zero()),
      fd(model.chain(), KDL::Vector(model.gravity().x(), model.gravity().y(), model.gravity().z())),
      q(model.dof()),
      qd(model.dof()),
      qdd(model.dof()),
      tau(model.dof()),
      tmp(model.dof()),
      J(model.dof()),
      M(model.dof()),
      f_ext(model.chain().getNrOfSegments(), KDL::Wrench::Zero()) {}

SE3 device_fk(const DeviceModel&, DeviceData& d, const VecX& q) {
  d.q.data = q;
  d.fk.JntToCart(d.q, d.frame);
  SE3 g;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) g.R(i, j) = d.frame.M(i, j);
    g.p(i) = d.frame.p(i);
  }
  return g;
}

SE3 device_jacobian(const DeviceModel& model, DeviceData& d, const VecX& q, Mat6X* J) {
  const SE3 g = device_fk(model, d, q);
  d.jac.JntToJac(d.q, d.J);
  // KDL: (v of the tip point; omega), base axes. Spatial, rotation first: (omega; v + p x omega).
  const Mat6X& K = d.J.data;
  J->topRows<3>() = K.bottomRows<3>();
  J->bottomRows<3>() = K.topRows<3>();
  J->bottomRows<3>().noalias() += hat(g.p) * K.bottomRows<3>();
  return g;
}

void device_mass_matrix(const DeviceModel&, DeviceData& d, const VecX& q, Eigen::MatrixXd* M) {
  d.q.data = q;
  d.dyn.JntToMass(d.q, d.M);
  *M = d.M.data;
}

void device_coriolis(const DeviceModel&, DeviceData& d, const VecX& q, const VecX& qd, VecX* c) {
  d.q.data = q;
  d.qd.data = qd;
  d.dyn.JntToCoriolis(d.q, d.qd, d.tau);
  *c = d.tau.data;
}

void device_gravity(const DeviceModel&, DeviceData& d, const VecX& q, VecX* g) {
  d.q.data = q;
  d.dyn.JntToGravity(d.q, d.tau);
  *g = d.tau.data;
}

// ---- Estimator ----------------------------------------------------------------------------

void check_estimator_config(const EstimatorConfig& c, const std::string& where) {
  const auto require = [&](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(where + ": " + what);
  };
  require(std::isfinite(c.sample_rate) && c.sample_rate > 0.0, "sample_rate must be > 0 [Hz]");
  require(c.downsample >= 1, "downsample must be >= 1");
  require(c.order >= 2, "order must be >= 2 (qdd needs a quadratic at least)");
  require(c.window % 2 == 1 && c.window >= c.order + 2,
          "window must be odd and at least order + 2 samples");
  require(std::isfinite(c.damping) && c.damping >= 0.0, "damping must be >= 0");
  require(std::isfinite(c.length_scale) && c.length_scale > 0.0, "length_scale must be > 0 [m]");
  require(std::isfinite(c.singular_threshold) && c.singular_threshold > 0.0,
          "singular_threshold must be > 0");
  require(std::isfinite(c.max_gap) && c.max_gap > 0.0, "max_gap must be > 0 [s]");
  require(std::isfinite(c.decay_time) && c.decay_time > 0.0, "decay_time must be > 0 [s]");
}

WrenchEstimator::WrenchEstimator(const DeviceModel& model, const EstimatorConfig& config)
    : model_(model),
      config_(config),
      data_(model),
      q_f_(model.dof()),
      qd_f_(model.dof()),
      qdd_f_(model.dof()),
      tau_(model.dof()),
      tau_f_(model.dof()),
      J_(6, model.dof()) {
  check_estimator_config(config, "WrenchEstimator");
  if (model.dof() != 6) {
    throw std::invalid_argument("WrenchEstimator: the device has " + std::to_string(model.dof()) +
                                " joints; the wrench estimate needs 6 (J^T F = tau is square)");
  }
  // Savitzky-Golay rows: with A_kj = tau_k^j at tau_k = (k - h) dt, the least-squares
  // polynomial's value and derivatives at the centre are the rows of (A^T A)^-1 A^T.
  const int N = config.window;
  const int h = (N - 1) / 2;
  const double dt = config.downsample / config.sample_rate;
  Eigen::MatrixXd A(N, config.order + 1);
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j <= config.order; ++j) A(k, j) = std::pow((k - h) * dt, j);
  }
  const Eigen::MatrixXd P = A.completeOrthogonalDecomposition().pseudoInverse();
  c0_ = P.row(0).transpose();
  c1_ = P.row(1).transpose();
  c2_ = 2.0 * P.row(2).transpose();
  ring_.setZero(N, 6);
}

double WrenchEstimator::delay() const {
  return 0.5 * (config_.window - 1) * config_.downsample / config_.sample_rate;
}

uint32_t WrenchEstimator::push(double t, const double* q) {
  const int n = model_.dof();
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(q[i])) {
      ++counters_.non_finite;
      return kRejectedSample;
    }
  }
  if (!std::isfinite(t) || (started_ && t <= t_last_)) {
    ++counters_.backwards;
    return kRejectedSample;
  }
  if (!model_.within_limits(q)) {
    ++counters_.out_of_limits;
    return kRejectedSample;
  }
  uint32_t flags = kOk;
  if (started_ && t - t_last_ > config_.max_gap) {
    ++counters_.gaps;
    started_ = false;
    flags |= kGap;
  }
  t_last_ = t;
  ++counters_.accepted;
  if (!started_) {
    started_ = true;
    count_ = 0;
    filled_ = 0;
    head_ = 0;
  } else if (++count_ % config_.downsample != 0) {
    return flags;
  }
  ring_.row(head_) = Eigen::Map<const Eigen::Matrix<double, 1, 6>>(q);
  head_ = (head_ + 1) % config_.window;
  filled_ = std::min(filled_ + 1, config_.window);
  status_ = flags;
  if (filled_ < config_.window) return flags | kStale;
  update_estimate();
  return last_.status;
}

void WrenchEstimator::update_estimate() {
  q_f_.setZero();
  qd_f_.setZero();
  qdd_f_.setZero();
  for (int k = 0; k < config_.window; ++k) {  // oldest sample first
    const auto row = ring_.row((head_ + k) % config_.window);
    q_f_ += c0_(k) * row.transpose();
    qd_f_ += c1_(k) * row.transpose();
    qdd_f_ += c2_(k) * row.transpose();
  }
  // eq. 29 right-hand side: M qdd + C qd (inverse dynamics without gravity) + joint friction.
  data_.q.data = q_f_;
  data_.qd.data = qd_f_;
  data_.qdd.data = qdd_f_;
  for (auto& w : data_.f_ext) w = KDL::Wrench::Zero();
  data_.id_no_gravity.CartToJnt(data_.q, data_.qd, data_.qdd, data_.f_ext, data_.tau);
  tau_ = data_.tau.data;
  if (config_.compensate_friction) {
    model_.friction_torque(qd_f_, &tau_f_);
    tau_ += tau_f_;
  }
  const SE3 g = device_jacobian(model_, data_, q_f_, &J_);
  // J^T F = tau by damped least squares on J' = D J, D = diag(I, I / L), F' = D^-1 F:
  // J' = U S V^T gives F' = U S/(S^2 + l^2) V^T tau, with l^2 = l_max^2 (1 - (s_min / eps)^2)
  // below the threshold eps (Nakamura and Hanafusa), and F = D F'.
  Mat6 J6 = J_;
  J6.bottomRows<3>() /= config_.length_scale;
  const Eigen::JacobiSVD<Mat6> svd(J6, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec6 s = svd.singularValues();
  const double eps = config_.singular_threshold;
  const double s_min = s(5);
  double lambda2 = 0.0;
  uint32_t status = status_;
  if (s_min < eps) {
    lambda2 = config_.damping * config_.damping * (1.0 - (s_min / eps) * (s_min / eps));
    status |= kSingular;
  }
  Vec6 scaled = svd.matrixV().transpose() * Eigen::Map<const Vec6>(tau_.data());
  for (int i = 0; i < 6; ++i) scaled(i) *= s(i) / (s(i) * s(i) + lambda2);
  last_.t = t_last_ - delay();
  last_.F_s = svd.matrixU() * scaled;
  last_.F_s.tail<3>() /= config_.length_scale;
  last_.F_b = dual_adjoint(g) * last_.F_s;  // F^b = Ad*_g F^s, eq. 29
  last_.g = g;
  last_.status = status;
}

WrenchEstimate WrenchEstimator::estimate(double t) const {
  WrenchEstimate out = last_;
  if (!started_ || filled_ < config_.window) {
    out.F_s.setZero();
    out.F_b.setZero();
    out.status |= kStale;
    return out;
  }
  const double late = t - t_last_ - config_.max_gap;
  if (late > 0.0) {
    const double k = std::exp(-late / config_.decay_time);
    out.F_s *= k;
    out.F_b *= k;
    out.status |= kStale;
  }
  return out;
}

Vec6 map_wrench_to_proxy(const Vec6& F_b_stylus, const SE3& g_stylus, const SE3& g_proxy,
                         const Mat3& R_map, double scale) {
  const Mat3 R = g_proxy.R.transpose() * R_map * g_stylus.R;
  Vec6 F;
  F << R * F_b_stylus.head<3>(), R * F_b_stylus.tail<3>();
  return scale * F;
}

// ---- Virtual device -------------------------------------------------------------------------

VirtualDevice::VirtualDevice(const DeviceModel& model, const VecX& q0,
                             const VirtualDeviceConfig& config)
    : model_(model),
      config_(config),
      data_(model),
      q_(q0),
      qd_(VecX::Zero(model.dof())),
      rng_(config.seed) {
  const int n = model.dof();
  if (q0.size() != n || !q0.allFinite()) {
    throw std::invalid_argument("VirtualDevice: q0 must hold " + std::to_string(n) +
                                " finite joint angles");
  }
  if (!(config.rate > 0.0 && config.substeps >= 1 && config.quantization >= 0.0 &&
        config.noise >= 0.0 && config.limit_frequency >= 0.0)) {
    throw std::invalid_argument(
        "VirtualDevice: rate > 0, substeps >= 1 and non-negative quantization, noise and "
        "limit_frequency expected");
  }
  data_.q.data = q0;
  data_.dyn.JntToMass(data_.q, data_.M);
  const VecX inertia = data_.M.data.diagonal();
  const double w = config.limit_frequency;
  k_limit_ = inertia * w * w;
  b_limit_ = inertia * 2.0 * w;
  for (VecX* v : {&tau_f_, &k1q_, &k1v_, &k2q_, &k2v_, &k3q_, &k3v_, &k4q_, &k4v_, &qa_, &va_}) {
    v->setZero(n);
  }
}

void VirtualDevice::acceleration(const VecX& q, const VecX& qd, const Vec6& F_b, VecX* qdd) {
  const int n = model_.dof();
  data_.q.data = q;
  data_.qd.data = qd;
  // Motor torques: the device's gravity compensation G(q); minus friction; soft limits.
  data_.dyn.JntToGravity(data_.q, data_.tmp);
  model_.friction_torque(qd, &tau_f_);
  for (int i = 0; i < n; ++i) {
    double limit = 0.0;
    const double over = q(i) > model_.upper()(i)   ? q(i) - model_.upper()(i)
                        : q(i) < model_.lower()(i) ? q(i) - model_.lower()(i)
                                                   : 0.0;
    if (over != 0.0) limit = -k_limit_(i) * over - b_limit_(i) * qd(i);
    data_.tau(i) = data_.tmp(i) - tau_f_(i) + limit;
  }
  for (auto& w : data_.f_ext) w = KDL::Wrench::Zero();
  data_.f_ext.back() =
      KDL::Wrench(KDL::Vector(F_b(3), F_b(4), F_b(5)), KDL::Vector(F_b(0), F_b(1), F_b(2)));
  data_.fd.CartToJnt(data_.q, data_.qd, data_.tau, data_.f_ext, data_.qdd);
  *qdd = data_.qdd.data;
}

void VirtualDevice::step(const Vec6& F_b) {
  // RK4 on (q, qd); the hand's wrench is held over the sample period.
  const double h = 1.0 / (config_.rate * config_.substeps);
  const VecX& v_max = model_.velocity_limit();
  // Positions advance with rates clamped to the velocity limits, so |dq| <= v_max h per step.
  const auto clamp = [&](const VecX& v, VecX* out) { *out = v.cwiseMax(-v_max).cwiseMin(v_max); };
  for (int s = 0; s < config_.substeps; ++s) {
    clamp(qd_, &k1q_);
    acceleration(q_, qd_, F_b, &k1v_);
    qa_ = q_ + 0.5 * h * k1q_;
    va_ = qd_ + 0.5 * h * k1v_;
    clamp(va_, &k2q_);
    acceleration(qa_, va_, F_b, &k2v_);
    qa_ = q_ + 0.5 * h * k2q_;
    va_ = qd_ + 0.5 * h * k2v_;
    clamp(va_, &k3q_);
    acceleration(qa_, va_, F_b, &k3v_);
    qa_ = q_ + h * k3q_;
    va_ = qd_ + h * k3v_;
    clamp(va_, &k4q_);
    acceleration(qa_, va_, F_b, &k4v_);
    q_ += h / 6.0 * (k1q_ + 2.0 * k2q_ + 2.0 * k3q_ + k4q_);
    qd_ += h / 6.0 * (k1v_ + 2.0 * k2v_ + 2.0 * k3v_ + k4v_);
    clamp(qd_, &qd_);
  }
  t_ += 1.0 / config_.rate;
}

VecX VirtualDevice::measured() {
  VecX out = q_;
  for (int i = 0; i < out.size(); ++i) {
    if (config_.quantization > 0.0) {
      out(i) = config_.quantization * std::round(out(i) / config_.quantization);
    }
    if (config_.noise > 0.0) out(i) += config_.noise * normal_(rng_);
  }
  return out;
}

SE3 VirtualDevice::stylus_pose() { return device_fk(model_, data_, q_); }

}  // namespace dvf_rt
