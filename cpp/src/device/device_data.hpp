// The KDL side of a DeviceData workspace: solvers and buffers, allocated once.
#pragma once

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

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
};

}  // namespace dvf_rt
