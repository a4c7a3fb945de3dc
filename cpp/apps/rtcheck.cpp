// dvf-rt-rtcheck: counts heap allocations inside the real-time code paths, the daemon's whole
// tick among them.
//
// Every way onto the heap is counted: operator new (std::vector, std::string), and malloc,
// calloc and realloc (Eigen's dynamic matrices, KDL, C code), by interposing the allocator's
// entry points in this executable. The core it links is built with EIGEN_RUNTIME_NO_MALLOC,
// and while counting Eigen's own allocation guard is armed too (its assertion is counted, not
// fatal). Each path runs a warm-up cycle, then many cycles while counting; one JSON object per
// path: {"path": ..., "allocations": n, "eigen_guard": m}. tests/test_realtime.py requires
// zero for every real-time path, at least one for each self-check, and a failure of the same
// check on dvf-rt-rtcheck-faulty (a core with one hidden temporary in the estimator).
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "dvf_lcm/command_t.hpp"
#include "dvf_lcm/controller_config_t.hpp"
#include "dvf_lcm/environment_t.hpp"
#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_lcm/status_t.hpp"
#include "dvf_rt/arm/arm_model.hpp"
#include "dvf_rt/arm/twist_to_joints.hpp"
#include "dvf_rt/cycle/rt_cycle.hpp"
#include "dvf_rt/daemon/daemon_core.hpp"
#include "dvf_rt/daemon/fake_bus.hpp"
#include "dvf_rt/reference/measured_environment.hpp"

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);
}

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_eigen_guard{0};
std::atomic<bool> g_counting{false};

void count() {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocations;
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) {
  if (void* p = malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }

// The core of this executable is compiled with eigen_assert routed here (CMakeLists.txt).
void dvf_rtcheck_eigen_assert(bool ok) {
  if (!ok) ++g_eigen_guard;
}

using namespace dvf_rt;

namespace {

void guard_eigen(bool armed) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(!armed);
#else
  (void)armed;
#endif
}

template <typename F>
void report(const char* path, const F& cycle, int cycles = 2000) {
  cycle(0);  // warm-up: first-call set-up is not the loop
  g_allocations = 0;
  g_eigen_guard = 0;
  guard_eigen(true);
  g_counting = true;
  for (int k = 1; k <= cycles; ++k) cycle(k);
  g_counting = false;
  guard_eigen(false);
  std::printf("{\"path\": \"%s\", \"allocations\": %ld, \"eigen_guard\": %ld}\n", path,
              g_allocations.load(), g_eigen_guard.load());
}

// Inside a counted cycle: what is not the real-time thread's (the receive and publish sides).
struct NotCounted {
  NotCounted() {
    g_counting = false;
    guard_eigen(false);
  }
  ~NotCounted() {
    guard_eigen(true);
    g_counting = true;
  }
};

template <typename M>
void send(FakeBus& bus, const std::string& channel, const M& m) {
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bus.publish(channel, bytes.data(), static_cast<int>(bytes.size()));
}

SE3 tool(int k) {
  Vec6 X;
  const double t = 1e-3 * k;
  X << 0.1 * std::sin(t), 0.2, 0.3 * t, 0.004, 0.003 * std::cos(t), 0.017;
  return se3_exp(X);
}

void self_checks() {
  // The counter's own checks: each of these allocates on every cycle and must not report 0.
  double sink = 0.0;
  report("self-check: operator new", [&](int k) {
    std::vector<double> v(8, k);
    sink += v[3];
  });
  report("self-check: Eigen temporary (malloc)", [&](int k) {
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(6, k);
    sink += v(2);
  });
  report("self-check: calloc and realloc", [&](int k) {
    void* p = std::calloc(4, 8);
    p = std::realloc(p, 64);
    sink += p != nullptr ? k : 0;
    std::free(p);
  });
  if (sink < 0.0) std::printf("unreachable\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: dvf-rt-rtcheck DEVICE_URDF [ARM_URDF]\n");
    return 2;
  }
  self_checks();
  const Sphere sphere(Vec3::Zero(), 0.015, 0.005, 5.0);
  const Ellipsoid ellipsoid(Vec3::Zero(), Mat3::Identity(), Vec3(0.02, 0.015, 0.012),
                            Vec3(0.003, 0.002, 0.001), 5.0);
  const CircleCurve circle(Vec3::Zero(), Vec3(0.1, 0.2, 1.0), 0.02, 0.005, 5.0);
  Vec6 F;
  F << 0.0, 0.0, 0.01, 0.05, -0.02, 0.01;

  for (const auto& [name, mode] : {std::pair{"step sphere none", FeedForward::kNone},
                                   std::pair{"step sphere dc", FeedForward::kDC},
                                   std::pair{"step sphere dft", FeedForward::kDFT}}) {
    SurfaceSource source(sphere);
    ControllerConfig config;
    config.feedforward = mode;
    DvfStep step(source, config, {0.005, 0.002});
    Vec6 V = Vec6::Zero();
    report(name, [&](int k) { V = step.update(5e-3 * k, tool(k), F, V).law.V_cmd; });
  }
  {
    SurfaceSource source(ellipsoid);
    DvfStep step(source, ControllerConfig{}, {0.005, 0.0});
    report("step ellipsoid", [&](int k) { step.update(5e-3 * k, tool(k), F, Vec6::Zero()); });
  }
  {
    CurveSource source(circle);
    DvfStep step(source, ControllerConfig{}, {0.005, 0.0});
    report("step circle curve", [&](int k) { step.update(5e-3 * k, tool(k), F, Vec6::Zero()); });
  }
  {
    Proxy proxy(tool(0));
    Vec6 V;
    V << 0.1, -0.2, 0.3, 0.01, 0.0, -0.01;
    report("proxy step", [&](int) { proxy.step(V, 1e-3); });
  }
  const DeviceModel model = DeviceModel::from_urdf_file(argv[1], "base", "stylus");
  for (const auto& [name, mode] :
       {std::pair{"estimator push and estimate", EstimatorMode::kSavitzkyGolay},
        std::pair{"estimator observer push and estimate", EstimatorMode::kObserver}}) {
    EstimatorConfig config;
    config.mode = mode;
    WrenchEstimator estimator(model, config);
    double q[6] = {0.0, 0.7, -1.0, 0.0, 0.5, 0.0};
    report(
        name,
        [&](int k) {
          q[1] = 0.7 + 0.05 * std::sin(1e-3 * k);
          estimator.push(1e-3 * k, q);
          estimator.estimate(1e-3 * k);
        },
        5000);
  }
  if (argc == 3) {
    // The arm's kinematics and the joint-command solve of one tick, the joints swept so that
    // the solve saturates joints and scales (any positive limits: this counts allocations).
    const ArmModel arm(DeviceModel::from_urdf_file(argv[2], "panda_link0", "panda_hand_tcp"),
                       SE3::identity(), VecX::Constant(7, 10.0), VecX::Constant(7, 5000.0));
    DeviceDataPtr data = make_device_data(arm.chain());
    TwistToJoints solver(arm, TwistToJointsConfig{});
    VecX q(7), qd = VecX::Zero(7), qdd = VecX::Zero(7), qd_next(7);
    q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
    Mat6X J(6, 7);
    report("arm tool jacobian and twist to joints", [&](int k) {
      arm_tool_jacobian(arm, *data, q, &J);
      Vec6 V;
      V << 0.5 * std::sin(1e-3 * k), 0.2, -0.3, 0.4 * std::cos(2e-3 * k), 0.3, 0.1;
      qd_next = solver.solve(J, q, qd, qdd, (k % 3 == 0 ? 20.0 : 0.2) * V).qd;
      qdd = (qd_next - qd) / 1e-3;
      qd = qd_next;
      q += qd * 1e-3;
    });
    // The cycle with the arm: the law on the measured tool at 1 kHz, dft through a model of
    // its servo (its delay's ring and its inverse's lookups), the joint command, the arm's
    // state missing every 7th tick (the last one used) and non-finite every 11th, a workspace
    // box 2 mm wide about the tool's start (its scale, at the commands' integral, in play).
    SurfaceSource source(sphere);
    CycleConfig config;
    config.control_rate = 1000.0;
    config.servo.bandwidth = 20.0;
    config.servo.delay = 0.002;
    config.servo.filter_cutoff = 100.0;
    VecX q_arm(7);
    q_arm << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
    const Vec3 p0 = arm_tool_pose(arm, *data, q_arm).p;
    config.workspace.lower = p0 - Vec3::Constant(0.001);
    config.workspace.upper = p0 + Vec3::Constant(0.001);
    RtCycle cycle(source, config, arm, q_arm);
    VecX bad = q_arm;
    bad(2) = std::numeric_limits<double>::quiet_NaN();
    report("cycle with an arm", [&](int k) {
      CycleInput in;
      in.F_T = F;
      in.q_arm = k % 11 == 5 ? bad.data() : k % 7 == 3 ? nullptr : q_arm.data();
      q_arm += cycle.update(in).qd_arm * 1e-3;
    });
  }
  {
    // The daemon's whole tick (DaemonCore on a fake bus in simulated time): the input arbiter's
    // drain, the safety machine, the cycle and the record, through arming, a frozen reference
    // (the environment stops for a quarter of every 2 s), HOLD (the joints stop for 60 ms of
    // every 3 s, and another daemon is heard), run-time configuration, non-finite samples,
    // device, measured sphere, dft, transport delay. The bus's receive side and the publishing
    // are the other threads' and are not counted.
    DaemonConfig config;
    config.cycle.transport_delay = 0.003;
    config.safety.environment_stale_action = EnvironmentStaleAction::kFreeze;
    FakeBus bus;
    VirtualClock clock;
    DaemonCore daemon(config, model, bus, clock, 7, start_pose(config));
    const ChannelNames& ch = config.channels;
    long armed = 0, hold = 0, frozen = 0;
    report(
        "daemon tick (arbiter, safety, freeze, hold, configure, record; device, dft, delay)",
        [&](int k) {
          const double t = 1e-3 * k;
          {
            NotCounted receive_side;
            clock.set(t);
            if (k % 3000 < 2500 || k % 3000 >= 2560) {
              dvf_lcm::joint_state_t j{};
              j.utime = clock.wall_us();
              j.seq = k;
              j.num_joints = 6;
              j.position = {0.0, 0.7 + 0.05 * std::sin(t), -1.0,
                            0.0, k % 777 == 0 ? NAN : 0.5, 0.0};
              j.velocity.assign(6, 0.0);
              j.valid_mask = 0x3f;
              send(bus, ch.joint_state, j);
            }
            if (k % 2 == 0 && k % 2000 < 1500) {
              EnvironmentState state;
              sphere.state(t, &state);
              dvf_lcm::environment_t e{};
              e.utime = clock.wall_us();
              e.seq = k;
              e.kind = static_cast<int8_t>(state.kind);
              e.num_params = state.num_params;
              e.params.assign(state.params, state.params + state.num_params);
              e.dparams.assign(state.dparams, state.dparams + state.num_params);
              e.ddparams.assign(state.ddparams, state.ddparams + state.num_params);
              send(bus, ch.environment, e);
            }
            if (k % 500 == 0) {
              dvf_lcm::controller_config_t c{};
              c.utime = clock.wall_us();
              c.seq = k;
              c.k_p = k % 1000 == 0 ? 10.0 : 20.0;
              c.k_r = c.c_r = 1.0;
              c.c_p = 0.1;
              c.feedforward = dvf_lcm::controller_config_t::FF_DFT;
              c.law = dvf_lcm::controller_config_t::LAW_LOGARITHMIC;
              send(bus, ch.config, c);
            }
            if (k % 1000 == 10) {
              dvf_lcm::command_t c{};
              c.utime = clock.wall_us();
              c.seq = k;
              c.command = dvf_lcm::command_t::ARM;
              send(bus, ch.command, c);
            }
            if (k == 8000) {
              dvf_lcm::status_t other{};
              other.utime = clock.wall_us();
              other.component = "dvf-rtd";
              other.run_id = 8;
              send(bus, ch.status, other);
            }
            bus.handle(0);
          }
          daemon.tick(k, 1e-5, true, false);
          NotCounted publish_side;
          armed += daemon.safety_state() == SafetyState::kArmed;
          hold += daemon.safety_state() == SafetyState::kHold;
          frozen += std::string(daemon.safety_reason()) == "environment stale: reference frozen";
          daemon.publish_pending();
          bus.clear_published();
        },
        10000);
    std::printf(
        "{\"path\": \"daemon tick: ticks by state\", \"armed\": %ld, \"hold\": %ld, "
        "\"frozen\": %ld}\n",
        armed, hold, frozen);
  }
  return 0;
}
