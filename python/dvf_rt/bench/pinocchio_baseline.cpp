// The Pinocchio baseline of dvf-rt bench: the same rows as dvf-rt-bench's se3 and dynamics
// groups (same inputs, same timing: cpp/bench/timing.hpp), computed by Pinocchio on the same
// URDF. dvf-rt bench compiles it against an installed `pin` wheel and runs it beside ours.
//   pinocchio-baseline DEVICE_URDF REPS CALLS
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"
#include "pinocchio/parsers/urdf.hpp"
#include "pinocchio/spatial.hpp"
#include "timing.hpp"

using namespace dvf_rt::bench;

namespace {
double sink = 0.0;

// As dvf-rt-bench: 1024 twists (angular first there; Pinocchio's Motion is linear first).
std::vector<pinocchio::Motion> twists() {
  std::vector<pinocchio::Motion> out;
  for (int i = 0; i < 1024; ++i) {
    const double a = 2.5 * (i + 0.5) / 1024;
    const Eigen::Vector3d w(a * std::cos(0.7 * i), a * std::sin(0.7 * i) * std::cos(0.3 * i),
                            a * std::sin(0.7 * i) * std::sin(0.3 * i));
    const Eigen::Vector3d v(0.1 * std::sin(i), 0.2 * std::cos(i), 0.05);
    out.emplace_back(v, w);
  }
  return out;
}

void joint_sample(int k, double* q) {
  const double q_mid[6] = {0.0, 0.7, -1.0, 0.0, 0.5, 0.0};
  const double t = 1e-3 * k;
  for (int i = 0; i < 6; ++i) {
    q[i] = q_mid[i] + 0.05 * std::sin(2 * M_PI * 0.7 * t + i) + 0.01 * std::sin(2 * M_PI * 3 * t);
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: pinocchio-baseline DEVICE_URDF REPS CALLS\n");
    return 2;
  }
  Options o;
  o.reps = std::atoi(argv[2]);
  o.calls = std::atoi(argv[3]);
  const std::vector<pinocchio::Motion> X = twists();
  std::vector<pinocchio::SE3> g;
  for (const auto& x : X) g.push_back(pinocchio::exp6(x));
  alone("se3", "exp", o, [&](int i) { sink += pinocchio::exp6(X[i & 1023]).translation().x(); });
  alone("se3", "log", o, [&](int i) { sink += pinocchio::log6(g[i & 1023]).angular().x(); });
  alone("se3", "adjoint", o, [&](int i) { sink += g[i & 1023].toActionMatrix().sum(); });

  pinocchio::Model model;
  pinocchio::urdf::buildModel(argv[1], model);
  pinocchio::Data data(model);
  const auto tip = model.getFrameId("stylus");
  Eigen::VectorXd q(6), qd(6), zero = Eigen::VectorXd::Zero(6);
  Eigen::MatrixXd J(6, 6);
  const auto set = [&](int i) {
    joint_sample(i, q.data());
    for (int j = 0; j < 6; ++j) qd(j) = std::cos(0.01 * i + j);
  };
  alone("dynamics", "mass matrix M(q)", o, [&](int i) {
    set(i);
    sink += pinocchio::crba(model, data, q)(0, 0);
  });
  pinocchio::Model no_gravity = model;
  no_gravity.gravity.setZero();
  pinocchio::Data data_ng(no_gravity);
  alone("dynamics", "Coriolis C(q, qd) qd", o, [&](int i) {
    set(i);
    sink += pinocchio::rnea(no_gravity, data_ng, q, qd, zero)(0);
  });
  alone("dynamics", "gravity G(q)", o, [&](int i) {
    set(i);
    sink += pinocchio::computeGeneralizedGravity(model, data, q)(0);
  });
  alone("dynamics", "spatial Jacobian and pose", o, [&](int i) {
    set(i);
    pinocchio::computeFrameJacobian(model, data, q, tip, pinocchio::WORLD, J);
    sink += J(0, 0) + data.oMf[tip].translation().x();
  });
  return sink == 12345.678 ? 1 : 0;
}
