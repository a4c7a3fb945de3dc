// dvf-rt-bench: the core's costs, each beside a baseline timed in the same process (see
// timing.hpp). Groups: se3, dynamics, estimator, reference, step, cycle, simulator, auth,
// and arm when an arm is given (its chain, the maker's limits, a pose to move about).
//   dvf-rt-bench DEVICE_URDF [--reps R] [--calls N] [--only GROUP]
//                [--arm URDF BASE TIP ACCELERATION JERK Q0]   (the last three: comma lists)
// Rows whose baseline lives elsewhere (Pinocchio, numpy) print ours alone; dvf-rt bench joins
// them with those baselines.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <kdl/chainiksolvervel_pinv_nso.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "arm_trajectory.hpp"
#include "device/device_data.hpp"
#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_rt/arm/twist_to_joints.hpp"
#include "dvf_rt/common/channels.hpp"
#include "dvf_rt/control/proxy.hpp"
#include "dvf_rt/control/step.hpp"
#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/daemon/message_auth.hpp"
#include "dvf_rt/device/estimator.hpp"
#include "dvf_rt/reference/curve_search.hpp"
#include "dvf_rt/reference/source.hpp"
#include "dvf_rt/reference/surface_tracker.hpp"
#include "dvf_rt/sim/simulator.hpp"
#include "hand_written.hpp"
#include "timing.hpp"

using namespace dvf_rt;
using namespace dvf_rt::bench;

namespace {

double sink = 0.0;  // keeps every result alive

// The tool's pose at cycle k (1 kHz): circling at 2 cm with a slow wobble.
SE3 tool_pose(int k) {
  const double t = 1e-3 * k;
  Vec6 X;
  X << 0.2 * std::sin(t), 0.1, 0.3 * t, 0.025 * std::cos(2 * t), 0.025 * std::sin(2 * t), 0.004;
  return se3_exp(X);
}

// The joint stream of the cycle rows (and of the numpy oracle in dvf_rt.bench): a smooth
// motion about a well-conditioned pose of the Omni.
void joint_sample(int k, double* q) {
  const double q_mid[6] = {0.0, 0.7, -1.0, 0.0, 0.5, 0.0};
  const double t = 1e-3 * k;
  for (int i = 0; i < 6; ++i) {
    q[i] = q_mid[i] + 0.05 * std::sin(2 * M_PI * 0.7 * t + i) + 0.01 * std::sin(2 * M_PI * 3 * t);
  }
}

// 1024 twists with angles spread over (0, 2.5) rad: both branches of every coefficient.
std::vector<Vec6> twists() {
  std::vector<Vec6> out;
  for (int i = 0; i < 1024; ++i) {
    Vec6 X;
    const double a = 2.5 * (i + 0.5) / 1024;
    X << a * std::cos(0.7 * i), a * std::sin(0.7 * i) * std::cos(0.3 * i),
        a * std::sin(0.7 * i) * std::sin(0.3 * i), 0.1 * std::sin(i), 0.2 * std::cos(i), 0.05;
    out.push_back(X);
  }
  return out;
}

void group_se3(const Options& o) {
  const std::vector<Vec6> X = twists();
  std::vector<SE3> g;
  for (const Vec6& x : X) g.push_back(se3_exp(x));
  alone("se3", "exp", o, [&](int i) { sink += se3_exp(X[i & 1023]).p.x(); });
  alone("se3", "log", o, [&](int i) { sink += se3_log(g[i & 1023])(0); });
  alone("se3", "adjoint", o, [&](int i) { sink += adjoint(g[i & 1023]).sum(); });
}

void group_dynamics(const Options& o, const DeviceModel& model) {
  DeviceDataPtr ours = make_device_data(model), kdl = make_device_data(model);
  VecX q(6), qd(6), out(6);
  Eigen::MatrixXd M(6, 6);
  Mat6X J(6, 6);
  const auto set = [&](int i) {
    joint_sample(i, q.data());
    for (int j = 0; j < 6; ++j) qd(j) = std::cos(0.01 * i + j);
  };
  const auto kdl_set = [&](int i) {
    set(i);
    kdl->q.data = q;
    kdl->qd.data = qd;
  };
  compare(
      "dynamics", "mass matrix M(q)", "KDL ChainDynParam::JntToMass", o,
      [&](int i) { set(i), device_mass_matrix(model, *ours, q, &M), sink += M(0, 0); },
      [&](int i) { kdl_set(i), kdl->dyn.JntToMass(kdl->q, kdl->M), sink += kdl->M(0, 0); });
  compare(
      "dynamics", "Coriolis C(q, qd) qd", "KDL ChainDynParam::JntToCoriolis", o,
      [&](int i) { set(i), device_coriolis(model, *ours, q, qd, &out), sink += out(0); },
      [&](int i) {
        kdl_set(i), kdl->dyn.JntToCoriolis(kdl->q, kdl->qd, kdl->tau), sink += kdl->tau(0);
      });
  compare(
      "dynamics", "gravity G(q)", "KDL ChainDynParam::JntToGravity", o,
      [&](int i) { set(i), device_gravity(model, *ours, q, &out), sink += out(0); },
      [&](int i) { kdl_set(i), kdl->dyn.JntToGravity(kdl->q, kdl->tau), sink += kdl->tau(0); });
  // The observer's p = M qd and C^T qd: one recursive pass, against how it found them before
  // (M(q) qd, and C^T qd = (M(q + h qd) - M(q - h qd)) qd / 2h - C qd by Mdot = C + C^T).
  VecX p(6);
  compare(
      "dynamics", "momentum M qd and C(q, qd)^T qd (one recursive pass)",
      "the same by differencing M: JntToMass 3x and JntToCoriolis", o,
      [&](int i) { set(i), device_momentum(model, *ours, q, qd, &p, &out), sink += p(0) + out(0); },
      [&](int i) {
        constexpr double h = 1e-3;
        kdl_set(i);
        kdl->dyn.JntToMass(kdl->q, kdl->M);
        p.noalias() = kdl->M.data * qd;
        kdl->q.data = q + h * qd;
        kdl->dyn.JntToMass(kdl->q, kdl->M);
        out.noalias() = kdl->M.data * qd;
        kdl->q.data = q - h * qd;
        kdl->dyn.JntToMass(kdl->q, kdl->M);
        out.noalias() -= kdl->M.data * qd;
        kdl->q.data = q;
        kdl->dyn.JntToCoriolis(kdl->q, kdl->qd, kdl->tau);
        out = out / (2.0 * h) - kdl->tau.data;
        sink += p(0) + out(0);
      });
  compare(
      "dynamics", "spatial Jacobian and pose", "KDL JntToJac + JntToCart", o,
      [&](int i) { set(i), sink += device_jacobian(model, *ours, q, &J).p.x() + J(0, 0); },
      [&](int i) {
        kdl_set(i), kdl->jac.JntToJac(kdl->q, kdl->J), kdl->fk.JntToCart(kdl->q, kdl->frame);
        sink += kdl->J(0, 0) + kdl->frame.p.x();
      });
}

void group_estimator(const Options& o, const DeviceModel& model) {
  // One solving sample (downsample 1: every push solves): the Savitzky-Golay filter, inverse
  // dynamics, friction and the damped least squares, against the KDL calls it makes.
  EstimatorConfig cfg;
  cfg.downsample = 1;
  WrenchEstimator est(model, cfg);
  double q[6];
  long k = 0;
  for (; k < 200; ++k) joint_sample(k, q), est.push(1e-3 * (k + 1), q);
  DeviceDataPtr kdl = make_device_data(model);
  compare(
      "estimator", "solving sample (filter, inverse dynamics, damped least squares)",
      "the KDL calls it makes: RNE without gravity, FK, Jacobian", o,
      [&](int) {
        joint_sample(k, q);
        est.push(1e-3 * (k + 1), q);
        sink += est.estimate(1e-3 * (k + 1)).F_S(3);
        ++k;
      },
      [&](int i) {
        joint_sample(i, kdl->q.data.data());
        for (int j = 0; j < 6; ++j) kdl->qd(j) = kdl->qdd(j) = std::cos(0.01 * i + j);
        for (auto& w : kdl->f_ext) w = KDL::Wrench::Zero();
        kdl->id_no_gravity.CartToJnt(kdl->q, kdl->qd, kdl->qdd, kdl->f_ext, kdl->tau);
        kdl->fk.JntToCart(kdl->q, kdl->frame);
        kdl->jac.JntToJac(kdl->q, kdl->J);
        sink += kdl->tau(0) + kdl->frame.p.x() + kdl->J(0, 0);
      });
  // The observer: every 1 kHz sample solves (filter, momentum pass, friction window, eq. 29's
  // damped least squares), against the sg solving sample above.
  EstimatorConfig obs_cfg;
  obs_cfg.mode = EstimatorMode::kObserver;
  WrenchEstimator obs(model, obs_cfg);
  long n = 0;
  for (; n < 200; ++n) joint_sample(n, q), obs.push(1e-3 * (n + 1), q);
  compare(
      "estimator", "observer sample (filter, momentum, friction window, damped least squares)",
      "the sg solving sample", o,
      [&](int) {
        joint_sample(n, q);
        obs.push(1e-3 * (n + 1), q);
        sink += obs.estimate(1e-3 * (n + 1)).F_S(3);
        ++n;
      },
      [&](int) {
        joint_sample(k, q);
        est.push(1e-3 * (k + 1), q);
        sink += est.estimate(1e-3 * (k + 1)).F_S(3);
        ++k;
      });
  // The default configuration: 4 of 5 samples only enter the ring.
  WrenchEstimator light(model, EstimatorConfig{});
  long m = 0;
  compare(
      "estimator", "sample kept in the ring (4 of 5 at downsample 5)", "the solving sample", o,
      [&](int) {
        if (m % 5 == 0) ++m;  // step over the solving samples
        joint_sample(m, q);
        light.push(1e-3 * (m + 1), q);
        ++m;
      },
      [&](int) {
        joint_sample(k, q);
        est.push(1e-3 * (k + 1), q);
        sink += est.estimate(1e-3 * (k + 1)).F_S(3);
        ++k;
      });
}

// The same ellipsoid through the generic path: value() only, finite-difference derivatives.
class ValueOnlyEllipsoid final : public Surface {
 public:
  explicit ValueOnlyEllipsoid(const Ellipsoid& e) : e_(e) {}
  double value(const Vec3& x, double t) const override { return e_.value(x, t); }
  double time_scale() const override { return e_.time_scale(); }
  Vec3 initial_guess(const Vec3& p, double t) const override { return e_.initial_guess(p, t); }

 private:
  const Ellipsoid& e_;
};

void group_reference(const Options& o) {
  const Vec3 c(0.0, 0.0, 0.0);
  const Sphere sphere(c, 0.015, 0.005, 40.0);
  const HandSphere hand{c, 0.015, 0.005, 40.0};
  SurfaceTracker tracker(sphere);
  double worst = 0.0;  // our reference against the hand-written one, over the poses timed
  for (int i = 0; i < o.calls; ++i) {
    const Reference& r = tracker.update(tool_pose(i), 1e-3 * i);
    SE3 gd;
    Vec6 Vd;
    hand_sphere_reference(hand, tool_pose(i), 1e-3 * i, &gd, &Vd);
    worst = std::max({worst, (r.g_d.R - gd.R).cwiseAbs().maxCoeff(),
                      (r.g_d.p - gd.p).cwiseAbs().maxCoeff(), (r.V_d - Vd).cwiseAbs().maxCoeff()});
  }
  std::vector<SE3> poses;
  for (int i = 0; i < 1024; ++i) poses.push_back(tool_pose(i));
  char extra[64];
  std::snprintf(extra, sizeof extra, ", \"max_difference\": %.3g", worst);
  compare(
      "reference", "sphere (SurfaceTracker::update)",
      "hand-written: foot point, minimal swing, analytic V_d", o,
      [&](int i) { sink += tracker.update(poses[i & 1023], 1e-3 * i).V_d(3); },
      [&](int i) {
        SE3 gd;
        Vec6 Vd;
        hand_sphere_reference(hand, poses[i & 1023], 1e-3 * i, &gd, &Vd);
        sink += Vd(3) + gd.p.x();
      },
      extra);

  const Ellipsoid ellipsoid(c, Mat3::Identity(), Vec3(0.02, 0.015, 0.012),
                            Vec3(0.003, 0.002, 0.001), 5.0);
  const ValueOnlyEllipsoid generic(ellipsoid);
  SurfaceTracker fast(ellipsoid), slow(generic);
  compare(
      "reference", "ellipsoid (Newton, analytic derivatives)",
      "the same ellipsoid given by value only (finite differences)", o,
      [&](int i) { sink += fast.update(poses[i & 1023], 1e-3 * i).V_d(3); },
      [&](int i) { sink += slow.update(poses[i & 1023], 1e-3 * i).V_d(3); });

  const CircleCurve circle(Vec3::Zero(), Vec3(0.1, 0.2, 1.0), 0.02, 0.005, 5.0);
  CurveSearch search(circle);
  search.initialize(poses[0], 0.0);
  compare(
      "reference", "circle curve (local search)", "global traversal of the curve", o,
      [&](int i) { sink += search.update(poses[i & 1023], 1e-3 * i).distance; },
      [&](int i) {
        CurveSearch fresh(circle);
        sink += fresh.initialize(poses[i & 1023], 1e-3 * i).distance;
      },
      "", o.calls / 10);
}

void group_step(const Options& o) {
  // Limits tight enough to bind: the 40 rad/s sphere moves its surface at up to 0.2 m/s.
  ControllerConfig cfg;
  cfg.k_p = 20.0;
  cfg.feedforward = FeedForward::kDFT;
  cfg.v_max = 0.1;
  cfg.w_max = 2.0;
  cfg.a_max = 5.0;
  cfg.alpha_max = 50.0;
  const double T = 0.005;
  const Sphere sphere(Vec3::Zero(), 0.015, 0.005, 40.0);
  const HandSphere hand{Vec3::Zero(), 0.015, 0.005, 40.0};
  SurfaceSource source(sphere);
  DvfStep step(source, cfg, {T, 0.0});
  Vec6 F;
  F << 0.002, -0.001, 0.003, 0.3, -0.2, 0.1;
  // Agreement and how often the limits bind, on one closed loop of 2000 steps.
  Proxy proxy(tool_pose(0));
  Vec6 V = Vec6::Zero(), V_hand_prev = Vec6::Zero();
  double worst = 0.0;
  int limited = 0;
  std::vector<SE3> poses;
  std::vector<Vec6> active;
  for (int k = 0; k < 2000; ++k) {
    const SE3 g = proxy.pose();
    poses.push_back(g);
    active.push_back(V);
    const StepOutput out = step.update(T * k, g, F, V);
    const Vec6 V_hand = hand_step(hand, cfg, T, T * k, g, F, V, &V_hand_prev);
    worst = std::max(worst, (out.law.V_cmd - V_hand).cwiseAbs().maxCoeff());
    limited += (out.law.status & (kSpeedLimited | kAccelLimited)) != 0;
    V = out.law.V_cmd;
    proxy.step(V, T);
  }
  char extra[96];
  std::snprintf(extra, sizeof extra, ", \"max_difference\": %.3g, \"limited_fraction\": %.3f",
                worst, limited / 2000.0);
  DvfStep timed(source, cfg, {T, 0.0});
  Vec6 V_prev = Vec6::Zero();
  compare(
      "step", "DVF step (DvfStep::update: sphere, dft, limits binding)",
      "hand-written step with the same outputs", o,
      [&](int i) {
        const int k = i % 2000;
        sink += timed.update(T * k, poses[k], F, active[k]).law.V_cmd(3);
      },
      [&](int i) {
        const int k = i % 2000;
        sink += hand_step(hand, cfg, T, T * k, poses[k], F, active[k], &V_prev)(3);
      },
      extra);
  // The same two in their own closed loops, as a controller runs them: each call the loop's
  // next step, its pose the proxy moved by its last command, none of it recorded in advance.
  // The proxy's step, which both loops share, is timed alone (its median over repetitions) so
  // that the report can take it out of both.
  DvfStep looped(source, cfg, {T, 0.0});
  Proxy ours_proxy(tool_pose(0)), hand_proxy(tool_pose(0)), lone_proxy(tool_pose(0));
  Vec6 V_ours = Vec6::Zero(), V_hand = Vec6::Zero(), V_hand_last = Vec6::Zero();
  long k_ours = 0, k_hand = 0;
  Vec6 V_lone;
  V_lone << 0.1, -0.2, 0.05, 0.01, 0.02, -0.01;
  const auto lone = [&](int) {
    lone_proxy.step(V_lone, T);
    sink += lone_proxy.pose().p.x();
  };
  std::vector<double> proxy_ns;
  for (int rep = 0; rep < o.reps; ++rep) proxy_ns.push_back(batch_ns(lone, o.calls));
  std::snprintf(extra, sizeof extra, ", \"proxy_ns\": %.2f", spread(proxy_ns).median);
  compare(
      "step", "DVF step in its closed loop (the step, then the proxy moved by its command)",
      "hand-written step in a closed loop of its own", o,
      [&](int) {
        V_ours = looped.update(T * k_ours++, ours_proxy.pose(), F, V_ours).law.V_cmd;
        ours_proxy.step(V_ours, T);
        sink += V_ours(3);
      },
      [&](int) {
        V_hand = hand_step(hand, cfg, T, T * k_hand++, hand_proxy.pose(), F, V_hand, &V_hand_last);
        hand_proxy.step(V_hand, T);
        sink += V_hand(3);
      },
      extra);
}

void group_cycle(const Options& o, const DeviceModel& model) {
  // The daemon's tick: 1 kHz joint samples, the law at 200 Hz (every 5th tick, with the
  // estimator's solving sample), dft, default limits, k_p 20, the 40 rad/s sphere. The numpy
  // oracle of the same cycle (dvf_rt.oracle.cycle) is its baseline, timed by dvf-rt bench.
  const Sphere sphere(Vec3::Zero(), 0.015, 0.005, 40.0);
  SurfaceSource source(sphere);
  CycleConfig cfg;
  cfg.controller.k_p = 20.0;
  SE3 g0;
  g0.p = Vec3(0.005, 0.0, 0.0163);  // beside the sphere's pole, tilted off its normal
  g0.R = rotation_from_rpy(Vec3(0.05, 0.34, 0.0));
  RtCycle cycle(source, cfg, g0, &model);
  double q[6];
  long k = 0;
  const auto tick = [&] {
    joint_sample(k, q);
    CycleInput in;
    in.q = q;
    in.t_q = 1e-3 * k;
    ++k;
    sink += cycle.update(in).V_cmd_T(3);
  };
  while (k < 400) tick();  // the estimator's window filled, the loop settled
  std::vector<double> full;
  for (int rep = 0; rep < o.reps; ++rep) {
    std::vector<double> one;
    for (int i = 0; i < o.calls / 5; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      tick();  // k % 5 == 0: estimator solve, reference, DVF law, proxy
      one.push_back(
          std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count());
      for (int j = 0; j < 4; ++j) tick();
    }
    double sum = 0.0;
    for (double x : one) sum += x;
    full.push_back(sum / one.size());
  }
  print_row("cycle", "control tick (estimator solve, reference, DVF law, proxy)", "", o,
            o.calls / 5, spread(full), nullptr, nullptr);
  alone(
      "cycle", "one 5 ms control period (5 ticks)", o,
      [&](int) {
        for (int j = 0; j < 5; ++j) tick();
      },
      o.calls / 5);
}

void group_simulator(const Options& o) {
  // A 10 s run at 1 kHz on the beating sphere, against the bare proxy loop of the same length.
  const Sphere sphere(Vec3::Zero(), 0.015, 0.005, 5.0);
  Options few = o;
  few.reps = std::max(3, o.reps / 4);
  compare(
      "simulator", "simulate: 10 s at 1 kHz, sphere, dft, sinusoid hand",
      "bare proxy loop of 10 000 steps", few,
      [&](int) {
        SimConfig config;
        config.g0.p = Vec3(0.0, 0.0, 0.017);
        const SimLog log = simulate([&] { return std::make_unique<SurfaceSource>(sphere); }, config,
                                    WrenchProfileConfig{});
        sink += log.e_p.back();
      },
      [&](int) {
        Proxy proxy(SE3{});
        Vec6 V;
        V << 0.1, 0.0, 0.0, 0.01, 0.0, 0.0;
        for (int k = 0; k < 10000; ++k) proxy.step(V, 1e-3);
        sink += proxy.pose().p.x();
      },
      "", 1);
}

// The authenticated bus (daemon/message_auth.hpp): a 1 kHz joint sample signed by the device
// and checked by the daemon, each against the LCM decode of the same message.
void group_auth(const Options& o) {
  Key key{};
  for (int i = 0; i < kKeyBytes; ++i) key[static_cast<size_t>(i)] = static_cast<uint8_t>(i);
  std::array<Key, kRoles> keys{};
  std::array<bool, kRoles> has{};
  keys[static_cast<int>(Role::kDevice)] = key;
  has[static_cast<int>(Role::kDevice)] = true;
  dvf_lcm::joint_state_t j{};
  j.num_joints = 6;
  j.position.assign(6, 0.5);
  j.velocity.assign(6, 0.0);
  std::vector<uint8_t> bytes(static_cast<size_t>(j.getEncodedSize()));
  j.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const std::string channel = kJointStateChannel.channel;
  const int size = static_cast<int>(bytes.size());
  const auto decode = [&](int) {
    dvf_lcm::joint_state_t m;
    m.decode(bytes.data(), 0, size);
    sink += m.position[0];
  };
  Signer signer(Role::kDevice, key);
  std::vector<uint8_t> out;
  compare(
      "auth", "sign a joint_state_t (HMAC-SHA256 trailer)", "LCM decode of it", o,
      [&](int i) {
        signer.sign(channel, bytes.data(), size, i, &out);
        sink += out.back();
      },
      decode);
  // Signed in advance with advancing counters, so that each check passes as in a live stream.
  const int n = o.calls + o.calls / 10 + 2;
  std::vector<std::vector<uint8_t>> signed_bytes(static_cast<size_t>(n));
  for (auto& m : signed_bytes) signer.sign(channel, bytes.data(), size, 0, &m);
  StreamAuthenticator check(Role::kDevice, keys, has, 1e9);
  int next = 0;
  compare(
      "auth", "verify a signed joint_state_t (tag, role, replay)", "LCM decode of it", o,
      [&](int) {
        const auto& m = signed_bytes[static_cast<size_t>(next++ % n)];
        sink += check.check(channel, m.data(), static_cast<int>(m.size()), 0).ok;
      },
      decode);
}

// The arm's tick (arm/): the tool's pose and body Jacobian, and the joint command, at the states
// of a smooth joint motion about the arm's start pose (arm_trajectory.hpp, shared with the
// Pinocchio baseline), the twist demanded that of the motion. The joint command's previous
// command is its own (a closed loop, as in RtCycle), from 300 ticks in. Against KDL's own
// solvers on the same chain: JntToJac + JntToCart taken to the tool's body frame, and the
// pseudo-inverse velocity solver with its null-space motion toward mid-range (no bounds).
struct ArmState {
  VecX q, qd_prev, qdd_prev;  // [rad], [rad/s], [rad/s^2]
  Vec6 V;                     // the tool's body twist demanded
};

void group_arm(const Options& o, const ArmModel& arm, const VecX& q0) {
  const int n = arm.dof();
  DeviceDataPtr ours = make_device_data(arm.chain()), kdl = make_device_data(arm.chain());
  const ArmLimits& L = arm.limits();
  constexpr int kWarm = 300, kStates = 1000;
  TwistToJoints solver(arm, TwistToJointsConfig{});
  std::vector<ArmState> states;
  Mat6X J(6, n), J_kdl(6, n);
  VecX q, qd, qdd, qd_prev, qdd_prev;
  arm_motion(0, q0, &q, &qd_prev, &qdd_prev);
  for (int k = 0; k < kWarm + kStates; ++k) {
    arm_motion(k, q0, &q, &qd, &qdd);
    arm_tool_jacobian(arm, *ours, q, &J);
    const Vec6 V = J * qd;
    if (k >= kWarm) states.push_back({q, qd_prev, qdd_prev, V});
    const VecX& out = solver.solve(J, q, qd_prev, qdd_prev, V).qd;
    qdd_prev = (out - qd_prev) / TwistToJointsConfig{}.dt;
    qd_prev = out;
  }
  // KDL's body Jacobian of the tool, rotation first as ours: J_kdl.
  const auto kdl_body = [&](const VecX& q) {
    kdl->q.data = q;
    kdl->jac.JntToJac(kdl->q, kdl->J);
    kdl->fk.JntToCart(kdl->q, kdl->frame);
    kdl->J.changeBase(kdl->frame.M.Inverse());
    J_kdl.topRows<3>() = kdl->J.data.bottomRows<3>();
    J_kdl.bottomRows<3>() = kdl->J.data.topRows<3>();
  };
  double worst = 0.0;
  for (const ArmState& x : states) {
    const SE3 X_WT = arm_tool_jacobian(arm, *ours, x.q, &J);
    kdl_body(x.q);
    worst = std::max({worst, (J - J_kdl).cwiseAbs().maxCoeff(),
                      (X_WT.p - Vec3(kdl->frame.p.data)).cwiseAbs().maxCoeff()});
  }
  char extra[192];
  std::snprintf(extra, sizeof extra, ", \"max_difference\": %.3g", worst);
  compare(
      "arm", "tool pose and body Jacobian (Panda, 7 joints)",
      "KDL JntToJac + JntToCart, changeBase to the tool", o,
      [&](int i) {
        const SE3 X = arm_tool_jacobian(arm, *ours, states[i % kStates].q, &J);
        sink += X.p.x() + J(0, 0);
      },
      [&](int i) {
        kdl_body(states[i % kStates].q);
        sink += kdl->frame.p.x() + J_kdl(0, 0);
      },
      extra);

  // The joint command: Jacobian and solve per tick.
  KDL::JntArray mid(n), weights(n), qd_kdl(n);
  for (int i = 0; i < n; ++i) mid(i) = 0.5 * (L.lower[i] + L.upper[i]), weights(i) = 1.0;
  KDL::ChainIkSolverVel_pinv_nso nso(arm.chain().chain(), mid, weights, 1e-5, 150,
                                     TwistToJointsConfig{}.centering_gain);
  const auto kdl_solve = [&](const ArmState& x) {
    kdl->q.data = x.q;
    kdl->fk.JntToCart(kdl->q, kdl->frame);
    // the body twist to KDL's: base axes, about the tool's origin, translation first
    const KDL::Vector w(x.V[0], x.V[1], x.V[2]), v(x.V[3], x.V[4], x.V[5]);
    nso.CartToJnt(kdl->q, KDL::Twist(kdl->frame.M * v, kdl->frame.M * w), qd_kdl);
  };
  double task = 0.0, scaled = 0.0, kdl_out = 0.0;
  for (const ArmState& x : states) {
    arm_tool_jacobian(arm, *ours, x.q, &J);
    const JointCommand& c = solver.solve(J, x.q, x.qd_prev, x.qdd_prev, x.V);
    kdl_solve(x);
    if (c.scale < 1.0) {
      scaled += 1.0 / kStates;
      continue;
    }
    task = std::max(task, (J * (c.qd - qd_kdl.data)).norm() / x.V.norm());
    const VecX& lo = solver.lower_bound();
    const VecX& hi = solver.upper_bound();
    kdl_out += ((qd_kdl.data - lo).minCoeff() < 0.0 || (hi - qd_kdl.data).minCoeff() < 0.0) /
               static_cast<double>(kStates);
  }
  // the twists demanded, summed (|V|^2) for the Pinocchio baseline's own to be checked against
  double twists = 0.0;
  for (const ArmState& x : states) twists += x.V.squaredNorm();
  std::snprintf(extra, sizeof extra,
                ", \"task_difference\": %.3g, \"scaled_fraction\": %.3f, "
                "\"baseline_out_of_bounds\": %.3f, \"twist_check\": %.17g",
                task, scaled, kdl_out, twists);
  compare(
      "arm", "joint command (body Jacobian, TwistToJoints::solve: four limits, SNS)",
      "KDL ChainIkSolverVel_pinv_nso (SVD, null space toward mid-range, no bounds)", o,
      [&](int i) {
        const ArmState& x = states[i % kStates];
        arm_tool_jacobian(arm, *ours, x.q, &J);
        sink += solver.solve(J, x.q, x.qd_prev, x.qdd_prev, x.V).qd(0);
      },
      [&](int i) {
        kdl_solve(states[i % kStates]);
        sink += qd_kdl(0);
      },
      extra);
}

}  // namespace

// A comma list of numbers, or an empty vector when it is not one.
VecX numbers(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    v.push_back(std::strtod(item.c_str(), &end));
    if (item.empty() || *end != '\0' || !std::isfinite(v.back())) return VecX();
  }
  return Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size()));
}

int main(int argc, char** argv) {
  Options o;
  std::string only, urdf;
  std::vector<std::string> arm_args;
  bool bad = false;
  for (int i = 1; i < argc && !bad; ++i) {
    const std::string a = argv[i];
    if ((a == "--reps" || a == "--calls" || a == "--only") && i + 1 < argc) {
      const char* v = argv[++i];
      if (a == "--only")
        only = v;
      else
        (a == "--reps" ? o.reps : o.calls) = std::atoi(v);
    } else if (a == "--arm" && i + 6 < argc) {
      arm_args.assign(argv + i + 1, argv + i + 7);
      i += 6;
    } else if (urdf.empty() && a[0] != '-') {
      urdf = a;
    } else {
      bad = true;
    }
  }
  VecX accel, jerk, q0;
  if (!arm_args.empty()) {
    accel = numbers(arm_args[3]), jerk = numbers(arm_args[4]), q0 = numbers(arm_args[5]);
    bad = bad || accel.size() == 0 || accel.size() != jerk.size() || q0.size() != accel.size();
  }
  if (bad || urdf.empty() || o.reps < 1 || o.calls < 100 || (only == "arm" && arm_args.empty())) {
    std::fprintf(stderr,
                 "usage: dvf-rt-bench DEVICE_URDF [--reps R(>=1)] [--calls N(>=100)] "
                 "[--only se3|dynamics|estimator|reference|step|cycle|simulator|auth|arm] "
                 "[--arm URDF BASE TIP ACCELERATION JERK Q0] (comma lists, one per joint; "
                 "--only arm needs --arm)\n");
    return 2;
  }
  const DeviceModel model = DeviceModel::from_urdf_file(urdf, "base", "stylus");
  const auto want = [&](const char* g) { return only.empty() || only == g; };
  if (want("se3")) group_se3(o);
  if (want("dynamics")) group_dynamics(o, model);
  if (want("estimator")) group_estimator(o, model);
  if (want("reference")) group_reference(o);
  if (want("step")) group_step(o);
  if (want("cycle")) group_cycle(o, model);
  if (want("simulator")) group_simulator(o);
  if (want("auth")) group_auth(o);
  if (!arm_args.empty() && want("arm")) {
    const ArmModel arm(DeviceModel::from_urdf_file(arm_args[0], arm_args[1], arm_args[2]), SE3{},
                       accel, jerk);
    if (q0.size() != arm.dof()) {
      std::fprintf(stderr, "dvf-rt-bench: --arm Q0 has %d joints, the chain %d\n",
                   static_cast<int>(q0.size()), arm.dof());
      return 2;
    }
    group_arm(o, arm, q0);
  }
  return sink == 12345.678 ? 1 : 0;
}
