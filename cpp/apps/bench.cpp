// dvf-rt-bench: cost per call of the reference search, per curve and surface kind.
// A tool moves along a smooth path for N cycles; each cycle's update() is timed with
// steady_clock. Baseline run side by side: the global traversal (CurveSearch::initialize)
// and, for surfaces, the generic Newton projection on the same ellipsoid given by value only.
// Output: one JSON object per line (kind, calls, median/p99/max ns, max evaluations, ratio).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dvf_rt/control/proxy.hpp"
#include "dvf_rt/device/estimator.hpp"
#include "dvf_rt/device/virtual_device.hpp"
#include "dvf_rt/device/wrench_map.hpp"
#include "dvf_rt/reference/curve_search.hpp"
#include "dvf_rt/reference/surface_tracker.hpp"
#include "dvf_rt/sim/simulator.hpp"

using namespace dvf_rt;
using Clock = std::chrono::steady_clock;

namespace {

// The tool's pose at cycle k (1 kHz): circling at 2 cm with a slow wobble.
SE3 tool_pose(int k) {
  const double t = 1e-3 * k;
  Vec6 X;
  X << 0.2 * std::sin(t), 0.1, 0.3 * t, 0.025 * std::cos(2 * t), 0.025 * std::sin(2 * t), 0.004;
  return se3_exp(X);
}

struct Stats {
  double median, p99, max;
};

Stats stats(std::vector<double> ns) {
  std::sort(ns.begin(), ns.end());
  return {ns[ns.size() / 2], ns[ns.size() * 99 / 100], ns.back()};
}

template <typename F>
double time_ns(const F& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
}

double sink = 0.0;  // keeps results alive

void report(const char* kind, const char* method, int calls, const Stats& s, int max_evals,
            double baseline_median) {
  std::printf(
      "{\"kind\": \"%s\", \"method\": \"%s\", \"calls\": %d, \"median_ns\": %.0f, "
      "\"p99_ns\": %.0f, \"max_ns\": %.0f, \"max_evaluations\": %d, \"ratio_to_baseline\": %.4f}\n",
      kind, method, calls, s.median, s.p99, s.max, max_evals, s.median / baseline_median);
}

void bench_curve(const char* kind, const Curve& curve, int n) {
  CurveSearch search(curve);
  search.initialize(tool_pose(0), 0.0);  // the timed loop measures the warm local search only
  std::vector<double> local, global;
  int max_evals = 0;
  for (int k = 0; k < n; ++k) {
    const SE3 g = tool_pose(k);
    const double t = 1e-3 * k;
    CurveReference ref;
    local.push_back(time_ns([&] { ref = search.update(g, t); }));
    max_evals = std::max(max_evals, ref.evaluations);
    sink += ref.distance;
    if (k % 20 == 0) {
      CurveSearch fresh(curve);
      global.push_back(time_ns([&] { sink += fresh.initialize(g, t).distance; }));
    }
  }
  const Stats g = stats(global);
  report(kind, "global traversal (baseline)", static_cast<int>(global.size()), g, 0, g.median);
  report(kind, "local search", n, stats(local), max_evals, g.median);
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

std::vector<double> run_surface(const Surface& surface, int n) {
  SurfaceTracker tracker(surface);
  std::vector<double> ns;
  for (int k = 0; k < n; ++k) {
    const SE3 g = tool_pose(k);
    ns.push_back(time_ns([&] { sink += tracker.update(g, 1e-3 * k).V_d(3); }));
  }
  return ns;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc == 3 ? std::atoi(argv[1]) : 0;
  if (n < 100) {
    std::fprintf(stderr, "usage: dvf-rt-bench CYCLES(>= 100) DEVICE_URDF\n");
    return 2;
  }
  const CircleCurve circle(Vec3::Zero(), Vec3(0.1, 0.2, 1.0), 0.02, 0.005, 5.0);
  bench_curve("circle curve", circle, n);

  SE3 waypoints[8];
  for (int i = 0; i < 8; ++i) {
    const double a = 2.0 * M_PI * i / 8;
    Vec6 X;
    X << 0.0, 0.0, a, 0.02 * std::cos(a), 0.02 * std::sin(a), 0.002 * (i % 2);
    waypoints[i] = se3_exp(X);
  }
  const PolylineCurve polyline(waypoints, 8, true, Vec3(0.0, 0.0, 0.002), 5.0);
  bench_curve("closed polyline", polyline, n);

  const Ellipsoid ellipsoid(Vec3::Zero(), Mat3::Identity(), Vec3(0.02, 0.015, 0.012),
                            Vec3(0.003, 0.002, 0.001), 5.0);
  const ValueOnlyEllipsoid generic(ellipsoid);
  const Stats base = stats(run_surface(generic, n));
  report("implicit surface (value only)", "Newton, finite differences (baseline)", n, base, 0,
         base.median);
  report("ellipsoid", "Newton, analytic derivatives", n, stats(run_surface(ellipsoid, n)), 0,
         base.median);
  const Sphere sphere(Vec3::Zero(), 0.015, 0.005, 5.0);
  report("sphere", "closed form", n, stats(run_surface(sphere, n)), 0, base.median);
  const MovingPlane plane(Vec3::Zero(), Vec3(0.1, 0.2, 1.0), 0.003, 7.0);
  report("moving plane", "closed form", n, stats(run_surface(plane, n)), 0, base.median);

  // One control cycle and one estimator sample, against one proxy step (the floor).
  {
    std::vector<double> proxy_ns, step_ns, est_ns;
    Proxy proxy(tool_pose(0));
    SurfaceSource source(sphere);
    ControllerConfig cfg;
    cfg.feedforward = FeedForward::kDFT;
    DvfStep step(source, cfg, {0.005, 0.0});
    const DeviceModel model = DeviceModel::from_urdf_file(argv[2], "base", "stylus");
    WrenchEstimator estimator(model, EstimatorConfig{});
    double q[6] = {0.0, 0.7, -1.0, 0.0, 0.5, 0.0};
    Vec6 F = Vec6::Zero(), V = Vec6::Zero();
    for (int k = 0; k < n; ++k) {
      proxy_ns.push_back(time_ns([&] { proxy.step(V, 1e-3); }));
      step_ns.push_back(
          time_ns([&] { V = step.update(5e-3 * k, tool_pose(k), F, V).control.V_cmd; }));
      q[1] = 0.7 + 0.05 * std::sin(1e-3 * k);
      est_ns.push_back(time_ns([&] {
        estimator.push(1e-3 * (k + 1), q);
        sink += estimator.estimate(1e-3 * (k + 1)).F_S(3);
      }));
    }
    const Stats floor = stats(proxy_ns);
    report("per cycle", "proxy step (baseline)", n, floor, 0, floor.median);
    report("per cycle", "DVF step: sphere, dft, limits", n, stats(step_ns), 0, floor.median);
    report("per cycle", "estimator: push + estimate", n, stats(est_ns), 0, floor.median);
  }

  // The simulator: a 10 s run at 1 kHz on the beating sphere, against the bare proxy loop of
  // the same length (the floor of any run).
  std::vector<double> sim_ns, proxy_ns;
  for (int rep = 0; rep < 7; ++rep) {
    SimConfig config;
    config.controller.feedforward = FeedForward::kDFT;
    config.g0.p = Vec3(0.0, 0.0, 0.017);
    WrenchProfileConfig hand;
    sim_ns.push_back(time_ns([&] {
      const SimLog log =
          simulate([&] { return std::make_unique<SurfaceSource>(sphere); }, config, hand);
      sink += log.e_p.back();
    }));
    proxy_ns.push_back(time_ns([&] {
      Proxy proxy(config.g0);
      Vec6 V;
      V << 0.1, 0.0, 0.0, 0.01, 0.0, 0.0;
      for (int k = 0; k < 10000; ++k) proxy.step(V, 1e-3);
      sink += proxy.pose().p.x();
    }));
  }
  const Stats proxy_stats = stats(proxy_ns);
  report("simulator, 10 s at 1 kHz", "bare proxy loop (baseline)", 7, proxy_stats, 0,
         proxy_stats.median);
  report("simulator, 10 s at 1 kHz", "sphere, dft, sinusoid hand", 7, stats(sim_ns), 0,
         proxy_stats.median);
  return sink == 12345.678 ? 1 : 0;
}
