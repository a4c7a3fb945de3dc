#include "dvf_rt/device/model.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "device_data.hpp"

namespace dvf_rt {
namespace {

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

SE3 to_se3(const KDL::Frame& F) {
  SE3 g;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) g.R(i, j) = F.M(i, j);
    g.p(i) = F.p(i);
  }
  return g;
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
    KDL::Vector axis(joint->axis.x, joint->axis.y, joint->axis.z);
    const bool moving = joint->type == urdf::Joint::REVOLUTE ||
                        joint->type == urdf::Joint::CONTINUOUS ||
                        joint->type == urdf::Joint::PRISMATIC;
    if (moving && !(axis.Norm() > 1e-9)) {
      fail("joint '" + joint->name + "' has a zero axis; expected a unit vector");
    }
    if (moving && std::abs(axis.Norm() - 1.0) > 1e-12) axis.Normalize();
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
  auto chain = std::make_shared<KDL::Chain>();
  for (auto it = segments.rbegin(); it != segments.rend(); ++it) chain->addSegment(*it);
  model.chain_ = chain;
  model.dof_ = static_cast<int>(chain->getNrOfJoints());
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
  // Every joint must move some inertia, or M(q) is singular and the dynamics are undefined.
  KDL::ChainDynParam dyn(*chain, KDL::Vector::Zero());
  KDL::JntArray q_mid(n);
  for (int i = 0; i < n; ++i) {
    const double lo_i = model.lower_(i), hi_i = model.upper_(i);
    q_mid(i) = std::isfinite(lo_i) && std::isfinite(hi_i) ? 0.5 * (lo_i + hi_i) : 0.0;
  }
  KDL::JntSpaceInertiaMatrix M(n);
  dyn.JntToMass(q_mid, M);
  const Eigen::LLT<Eigen::MatrixXd> llt(M.data);
  if (!M.data.allFinite() || llt.info() != Eigen::Success ||
      llt.matrixL().toDenseMatrix().diagonal().minCoeff() < 1e-12) {
    fail(
        "the mass matrix is not positive definite at the middle of the joint ranges: a joint "
        "moves no mass or inertia; expected an <inertial> with mass and inertia on the links "
        "after every joint");
  }
  return model;
}

void DeviceModel::friction_torque(const VecX& qd, VecX* tau) const {
  constexpr double v_s = kCoulombSmoothing;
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
      f_ext(model.chain().getNrOfSegments(), KDL::Wrench::Zero()),
      h(model.chain().getNrOfSegments()),
      S(model.dof()),
      V(model.dof()) {
  int j = 0;
  for (const KDL::Segment& segment : model.chain().segments) {
    segment_joint.push_back(segment.getJoint().getType() == KDL::Joint::None ? -1 : j++);
  }
}

void DeviceDataDeleter::operator()(DeviceData* data) const { delete data; }

DeviceDataPtr make_device_data(const DeviceModel& model) {
  return DeviceDataPtr(new DeviceData(model));
}

SE3 device_fk(const DeviceModel&, DeviceData& d, const VecX& q) {
  d.q.data = q;
  d.fk.JntToCart(d.q, d.frame);
  return to_se3(d.frame);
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

void device_momentum(const DeviceModel& model, DeviceData& d, const VecX& q, const VecX& qd,
                     VecX* p, VecX* ct_qd, Mat6X* J, SE3* X_BS) {
  const KDL::Chain& chain = model.chain();
  const int segments = static_cast<int>(chain.getNrOfSegments());
  KDL::Frame X_WL = KDL::Frame::Identity();  // the current link's frame in the world
  KDL::Twist V = KDL::Twist::Zero();         // its spatial twist
  for (int s = 0; s < segments; ++s) {
    const KDL::Segment& segment = chain.getSegment(s);
    const KDL::Joint& joint = segment.getJoint();
    const int j = d.segment_joint[s];
    if (j >= 0) {  // the screw in world axes about the world origin: (omega, o x omega)
      const KDL::Vector axis = X_WL.M * joint.JointAxis();
      d.S[j] = joint.getType() == KDL::Joint::TransAxis
                   ? KDL::Twist(axis, KDL::Vector::Zero())
                   : KDL::Twist((X_WL * joint.JointOrigin()) * axis, axis);
      V += d.S[j] * qd(j);
      d.V[j] = V;
    }
    X_WL = X_WL * segment.pose(j >= 0 ? q(j) : 0.0);
    d.h[s] = (X_WL * segment.getInertia()) * V;
  }
  KDL::Wrench H = KDL::Wrench::Zero();  // the momentum of the links below segment s
  for (int s = segments - 1; s >= 0; --s) {
    H += d.h[s];
    const int j = d.segment_joint[s];
    if (j < 0) continue;
    (*p)(j) = KDL::dot(d.S[j], H);
    (*ct_qd)(j) = KDL::dot(d.V[j] * d.S[j], H);  // KDL's Twist * Twist is ad_V S
  }
  if (J != nullptr) {
    for (int j = 0; j < model.dof(); ++j) {
      for (int k = 0; k < 3; ++k) {
        (*J)(k, j) = d.S[j].rot(k);
        (*J)(k + 3, j) = d.S[j].vel(k);
      }
    }
  }
  if (X_BS != nullptr) *X_BS = to_se3(X_WL);
}

void device_gravity(const DeviceModel&, DeviceData& d, const VecX& q, VecX* g) {
  d.q.data = q;
  d.dyn.JntToGravity(d.q, d.tau);
  *g = d.tau.data;
}

}  // namespace dvf_rt
