// dvf-rt-rtcheck: counts heap allocations inside the real-time code paths.
// The global operator new is replaced by a counting one; each path runs a warm-up cycle, then
// many cycles while counting. Prints one JSON object per path: {"path": ..., "allocations": n}.
// tests/test_realtime.py requires zero for every path.
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "dvf_rt/control/proxy.hpp"
#include "dvf_rt/control/step.hpp"
#include "dvf_rt/device/estimator.hpp"
#include "dvf_rt/device/virtual_device.hpp"
#include "dvf_rt/device/wrench_map.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace dvf_rt;

namespace {

template <typename F>
void report(const char* path, const F& cycle, int cycles = 2000) {
  cycle(0);  // warm-up: first-call set-up is not the loop
  g_allocations = 0;
  g_counting = true;
  for (int k = 1; k <= cycles; ++k) cycle(k);
  g_counting = false;
  std::printf("{\"path\": \"%s\", \"allocations\": %ld}\n", path, g_allocations.load());
}

SE3 tool(int k) {
  Vec6 X;
  const double t = 1e-3 * k;
  X << 0.1 * std::sin(t), 0.2, 0.3 * t, 0.004, 0.003 * std::cos(t), 0.017;
  return se3_exp(X);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dvf-rt-rtcheck DEVICE_URDF\n");
    return 2;
  }
  // The counter's own check: this path allocates on every cycle and must not report zero.
  double sink = 0.0;
  report("self-check (allocates)", [&](int k) {
    std::vector<double> v(8, k);
    sink += v[3];
  });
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
    config.v_max = 0.05;
    config.a_max = 1.0;
    DvfStep step(source, config, {0.005, 0.002});
    Vec6 V = Vec6::Zero();
    report(name, [&](int k) { V = step.update(5e-3 * k, tool(k), F, V).control.V_cmd; });
  }
  {
    SurfaceSource source(ellipsoid);
    DvfStep step(source, ControllerConfig{}, {0.005, 0.0});
    report("step ellipsoid dc", [&](int k) { step.update(5e-3 * k, tool(k), F, Vec6::Zero()); });
  }
  {
    CurveSource source(circle);
    DvfStep step(source, ControllerConfig{}, {0.005, 0.0});
    report("step circle curve dc", [&](int k) { step.update(5e-3 * k, tool(k), F, Vec6::Zero()); });
  }
  {
    SurfaceSource source(sphere);
    ControllerConfig a, b;
    b.k_p = 30.0;
    b.feedforward = FeedForward::kDFT;
    DvfStep step(source, a, {0.005, 0.0});
    report("controller configure and blend", [&](int k) {
      if (k % 100 == 0) step.configure(k % 200 == 0 ? a : b);
      step.update(5e-3 * k, tool(k), F, Vec6::Zero());
    });
  }
  {
    Proxy proxy(tool(0));
    Vec6 V;
    V << 0.1, -0.2, 0.3, 0.01, 0.0, -0.01;
    report("proxy step", [&](int) { proxy.step(V, 1e-3); });
  }
  {
    const DeviceModel model = DeviceModel::from_urdf_file(argv[1], "base", "stylus");
    WrenchEstimator estimator(model, EstimatorConfig{});
    double q[6] = {0.0, 0.7, -1.0, 0.0, 0.5, 0.0};
    report(
        "estimator push and estimate",
        [&](int k) {
          q[1] = 0.7 + 0.05 * std::sin(1e-3 * k);
          estimator.push(1e-3 * k, q);
          estimator.estimate(1e-3 * k);
        },
        5000);
  }
  return sink < 0.0 ? 1 : 0;
}
