// The Pinocchio baseline of dvf-rt bench: the same rows as dvf-rt-bench's se3, dynamics and
// arm groups (same inputs, same timing: cpp/bench/timing.hpp and arm_trajectory.hpp), computed
// by Pinocchio on the same URDFs. dvf-rt bench compiles it against an installed `pin` wheel and
// runs it beside ours.
//   pinocchio-baseline DEVICE_URDF REPS CALLS [ARM_URDF TIP Q0 CENTERING_GAIN]
#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "arm_trajectory.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/model.hpp"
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

// dvf-rt-bench's arm group: the tool's pose and body Jacobian (LOCAL: the tool's own axes and
// origin), and an unbounded joint command, the least-squares solve of J qd = V by a 6 x 6
// Cholesky of J J^T with the null-space motion toward mid-range as the SNS's, at the states
// of the same joint motion (arm_trajectory.hpp), the twist demanded that of the motion.
void arm_rows(const Options& o, const char* urdf, const char* tip, const Eigen::VectorXd& q0,
              double centering_gain) {
  pinocchio::Model full;
  pinocchio::urdf::buildModel(urdf, full);
  std::vector<pinocchio::JointIndex> locked;  // the hand's fingers: not in the chain
  for (pinocchio::JointIndex j = 1; j < full.joints.size(); ++j) {
    if (full.names[j].find("finger") != std::string::npos) locked.push_back(j);
  }
  const pinocchio::Model model =
      pinocchio::buildReducedModel(full, locked, pinocchio::neutral(full));
  pinocchio::Data data(model);
  if (model.nq != q0.size()) {
    std::fprintf(stderr, "pinocchio-baseline: Q0 has %d joints, the arm %d\n",
                 static_cast<int>(q0.size()), model.nq);
    std::exit(2);
  }
  const auto tool = model.getFrameId(tip);
  const int n = model.nv;
  constexpr int kStates = 1000, kFirst = 300;  // as dvf-rt-bench: its states from tick 300
  std::vector<Eigen::VectorXd> qs;
  std::vector<Eigen::Matrix<double, 6, 1>> Vs;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, n);
  Eigen::VectorXd q, qd, qdd;
  for (int k = kFirst; k < kFirst + kStates; ++k) {
    arm_motion(k, q0, &q, &qd, &qdd);
    pinocchio::computeFrameJacobian(model, data, q, tool, pinocchio::LOCAL, J);
    qs.push_back(q);
    Vs.push_back(J * qd);
  }
  const Eigen::VectorXd mid = 0.5 * (model.lowerPositionLimit + model.upperPositionLimit);
  alone("arm", "tool pose and body Jacobian (Panda, 7 joints)", o, [&](int i) {
    pinocchio::computeFrameJacobian(model, data, qs[i % kStates], tool, pinocchio::LOCAL, J);
    sink += J(0, 0) + data.oMf[tool].translation().x();
  });
  double twists = 0.0;  // dvf-rt bench checks these twists against dvf-rt-bench's
  for (const auto& V : Vs) twists += V.squaredNorm();
  char extra[64];
  std::snprintf(extra, sizeof extra, ", \"twist_check\": %.17g", twists);
  Eigen::VectorXd out(n), z(n);
  alone(
      "arm", "joint command (body Jacobian, TwistToJoints::solve: four limits, SNS)", o,
      [&](int i) {
        const Eigen::VectorXd& x = qs[i % kStates];
        pinocchio::computeFrameJacobian(model, data, x, tool, pinocchio::LOCAL, J);
        const Eigen::LLT<Eigen::Matrix<double, 6, 6>> JJt(J * J.transpose());
        z = centering_gain * (mid - x);
        const Eigen::Matrix<double, 6, 1> y = JJt.solve(Vs[i % kStates] - J * z);
        out.noalias() = J.transpose() * y;
        out += z;
        sink += out(0);
      },
      0, "frame Jacobian, J^T (J J^T)^-1 by Cholesky, null space toward mid-range, no bounds",
      extra);
}

Eigen::VectorXd numbers(const char* text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::atof(item.c_str()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 8) {
    std::fprintf(stderr,
                 "usage: pinocchio-baseline DEVICE_URDF REPS CALLS [ARM_URDF TIP Q0 "
                 "CENTERING_GAIN]\n");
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
  if (argc == 8) arm_rows(o, argv[4], argv[5], numbers(argv[6]), std::atof(argv[7]));
  return sink == 12345.678 ? 1 : 0;
}
