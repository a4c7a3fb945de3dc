// The KDL side of a DeviceData workspace: solvers and buffers, allocated once.
#pragma once

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <vector>

#include "dvf_rt/device/model.hpp"

namespace dvf_rt {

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
  // device_momentum's pass: per segment its moving joint (-1: fixed) and the link's spatial
  // momentum; per joint its screw and the twist of the link after it (world axes and origin).
  std::vector<int> segment_joint;
  std::vector<KDL::Wrench> h;
  std::vector<KDL::Twist> S, V;
};

}  // namespace dvf_rt
