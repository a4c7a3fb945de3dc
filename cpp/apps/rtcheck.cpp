// dvf-rt-rtcheck: counts heap allocations inside the real-time code paths.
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
#include <new>
#include <string>
#include <vector>

#include "dvf_rt/cycle/rt_cycle.hpp"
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
  if (argc != 2) {
    std::fprintf(stderr, "usage: dvf-rt-rtcheck DEVICE_URDF\n");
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
    report(name, [&](int k) { V = step.update(5e-3 * k, tool(k), F, V).control.V_cmd; });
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
  {
    // The daemon's cycle: device, measured environment updated every tick but for a quarter
    // of every 2 s (frozen past its 50 ms horizon then), dft, limits, transport delay,
    // run-time reconfiguration and HOLD, bad samples mixed in.
    EnvironmentState state;
    sphere.state(0.0, &state);
    MeasuredEnvironment environment;
    environment.set_horizon(0.05);
    environment.set_state(state);
    CycleConfig config;
    config.transport_delay = 0.003;
    RtCycle cycle(environment, config, tool(0), &model);
    ControllerConfig other = config.controller;
    other.k_p = 20.0;
    double q[6] = {0.0, 0.7, -1.0, 0.0, 0.5, 0.0};
    report(
        "daemon cycle (device, measured sphere, frozen, dft, delay, configure, hold)",
        [&](int k) {
          const double t = 1e-3 * k;
          sphere.state(t, &state);
          if (k % 2000 < 1500) environment.set_state(state);
          if (k % 500 == 0) cycle.configure(k % 1000 == 0 ? config.controller : other);
          cycle.set_hold(k % 3000 > 2500);
          q[1] = 0.7 + 0.05 * std::sin(t);
          q[4] = k % 777 == 0 ? NAN : 0.5;
          CycleInput in;
          in.q = q;
          in.t_q = t;
          cycle.update(in);
        },
        10000);
  }
  return 0;
}
