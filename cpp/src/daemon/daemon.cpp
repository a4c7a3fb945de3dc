#include "dvf_rt/daemon/daemon.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <readerwriterqueue/readerwriterqueue.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <random>
#include <stdexcept>
#include <thread>

#include "dvf_lcm/command_t.hpp"
#include "dvf_lcm/controller_config_t.hpp"
#include "dvf_lcm/environment_t.hpp"
#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_lcm/status_t.hpp"
#include "dvf_rt/daemon/clock_map.hpp"
#include "dvf_rt/daemon/seq_gate.hpp"
#include "dvf_rt/reference/measured_environment.hpp"
#include "messages.hpp"

namespace dvf_rt {
namespace {

constexpr int kMaxJoints = 16;
constexpr int kMaxTicks = 64;
constexpr size_t kMaxWindow = 10000;
constexpr double kOtherDaemonWindow = 1.0;  // [s] another daemon counts this long after heard
enum Channel : int { kJoint = 0, kEnvironment = 1, kConfig = 2, kCommand = 3, kChannels = 4 };
// Messages of each input waiting for the real-time thread (and, before that, in LCM's queue
// for the receive thread): a second of 1 kHz joints, half a second of 500 Hz environment.
constexpr int kQueued[kChannels] = {1024, 256, 64, 64};

double mono_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return 1e-9 * static_cast<double>(static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec);
}

int64_t wall_us() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

// ---- Fixed-size records exchanged with the real-time thread ------------------------------

struct JointIn {
  int64_t seq;
  double t;  // [s] sample time mapped onto the run clock
  int n;
  int32_t valid_mask;
  double q[kMaxJoints];
};

struct EnvironmentIn {
  int64_t seq;
  bool decoded;            // the parameter arrays fit
  EnvironmentState state;  // t_env mapped onto the run clock
};

struct ConfigIn {
  int64_t seq;
  ControllerConfig config;
};

struct CommandIn {
  int64_t seq;
  int8_t command;
  int64_t run_id;
};

struct ProxyOut {
  int64_t utime = 0, seq = 0, tick = 0;
  double t = 0.0;
  int8_t safety = 0;
  SE3 X_WT, X_WD;
  Vec6 log_e, F_T, V_WD, V_adm, V_fb, V_ff, V_cmd;
  double e_p = 0.0, e_r = 0.0;
  int32_t status = 0;
  int32_t n = 0;
  int64_t joint_seq[kMaxTicks];
  double t_joint[kMaxTicks];
  int64_t env_seq[kMaxTicks];
  double t_env[kMaxTicks];
  int64_t config_seq[kMaxTicks];
  int8_t hold[kMaxTicks];
  float wake[kMaxTicks];
  int8_t slept[kMaxTicks];
};

struct StatusOut {
  int64_t utime = 0, seq = 0, cycles = 0, overruns = 0, transitions = 0, hold_episodes = 0;
  int8_t state = 0, safety = 0;
  const char* reason = "";
  double window = 0.0, wake_p50 = 0.0, wake_p99 = 0.0, wake_max = 0.0;
  double compute_p50 = 0.0, compute_p99 = 0.0, compute_max = 0.0;
  int64_t received[kChannels] = {}, dropped[kChannels] = {}, rejected[kChannels] = {};
  int64_t config_seq = -1;
  bool config_applied = false;
  const char* config_problem = nullptr;
};

template <typename T>
using Queue = moodycamel::ReaderWriterQueue<T>;

void to_quat(const Mat3& R, double* q) {
  const Eigen::Quaterniond e(R);
  q[0] = e.w();
  q[1] = e.x();
  q[2] = e.y();
  q[3] = e.z();
}

template <size_t N>
void copy6(const Vec6& v, double (&out)[N]) {
  for (int i = 0; i < 6; ++i) out[i] = v(i);
}

// p-th quantile of the first n values of `v` (reorders them), no allocation.
double quantile(std::array<double, kMaxWindow>& v, size_t n, double p) {
  if (n == 0) return 0.0;
  const size_t k = std::min(n - 1, static_cast<size_t>(std::floor(p * static_cast<double>(n - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.begin() + static_cast<long>(n));
  return v[k];
}

}  // namespace

struct Daemon::Impl {
  DaemonConfig config;
  const DeviceModel& device;
  lcm::LCM lc;
  int64_t run_id = 0;
  double t0 = 0.0;       // CLOCK_MONOTONIC at the start of the run [s]: the run clock's zero
  int64_t start_ns = 0;  // the same [ns]

  Queue<JointIn> joints{kQueued[kJoint]};
  Queue<EnvironmentIn> environments{kQueued[kEnvironment]};
  Queue<ConfigIn> configs{kQueued[kConfig]};
  Queue<CommandIn> commands{kQueued[kCommand]};
  Queue<ProxyOut> proxy_out{512};
  Queue<StatusOut> status_out{256};
  std::atomic<int64_t> received[kChannels] = {};
  std::atomic<int64_t> dropped[kChannels] = {};
  std::atomic<bool> rt_done{false};
  std::atomic<int64_t> other_run_id{0};
  std::atomic<double> other_heard{-1e300};  // [s] run clock
  std::atomic<bool> io_done{false};
  ClockMap joint_clock, environment_clock;

  // Real-time state (only the real-time thread touches it after start).
  std::unique_ptr<MeasuredEnvironment> environment;
  std::unique_ptr<RtCycle> cycle;
  SafetyMachine safety;
  int64_t rejected[kChannels] = {};
  std::array<double, kMaxWindow> wake{}, compute{};
  size_t window_n = 0, wake_n = 0;  // ticks in the window; of them, wake-ups
  double wake_max = 0.0, compute_max = 0.0;
  int64_t overruns = 0, status_seq = 0, proxy_seq = 0;

  Impl(const DaemonConfig& c, const DeviceModel& d)
      : config(c), device(d), lc(c.lcm_url), safety(c.safety) {}

  double run_time() const { return mono_seconds() - t0; }

  // ---- receive thread: decode, stamp, map clocks, queue -----------------------------------
  // With count_offset >= 0, the message's array length field there must lie in [0, max]
  // before anything is decoded (messages.hpp).
  template <typename M>
  bool decode(const lcm::ReceiveBuffer* rb, Channel ch, M* msg, int count_offset = -1,
              int max = 0) {
    const int size = static_cast<int>(rb->data_size);
    if ((count_offset >= 0 && !length_within(rb->data, size, count_offset, max)) ||
        !lcm_decode(rb->data, size, msg)) {
      ++dropped[ch];
      return false;
    }
    ++received[ch];
    return true;
  }
  template <typename T>
  void queue(Queue<T>& q, Channel ch, const T& item) {
    if (!q.try_enqueue(item)) ++dropped[ch];
  }
  void on_joint(const lcm::ReceiveBuffer* rb, const std::string&) {
    const double t_recv = run_time();
    dvf_lcm::joint_state_t m{};
    if (!decode(rb, kJoint, &m, kJointCountOffset, kMaxJoints)) return;
    JointIn in{};
    in.seq = m.seq;
    in.t = joint_clock.map(1e-6 * static_cast<double>(m.utime), t_recv);
    in.n = std::min<int>(m.num_joints, kMaxJoints);
    in.valid_mask = m.valid_mask;
    if (m.num_joints > kMaxJoints || static_cast<int>(m.position.size()) != m.num_joints) in.n = -1;
    for (int i = 0; i < in.n; ++i) in.q[i] = m.position[i];
    // The rates are not used, but a sample with a non-finite field is not trusted at all.
    for (const double v : m.velocity) {
      if (!std::isfinite(v)) in.n = -1;
    }
    queue(joints, kJoint, in);
  }
  void on_environment(const lcm::ReceiveBuffer* rb, const std::string&) {
    const double t_recv = run_time();
    dvf_lcm::environment_t m{};
    if (!decode(rb, kEnvironment, &m, kEnvCountOffset, EnvironmentState::kMaxParams)) return;
    EnvironmentIn in{};
    in.seq = m.seq;
    in.decoded = environment_state_from(
        m, environment_clock.map(1e-6 * static_cast<double>(m.utime), t_recv), &in.state);
    queue(environments, kEnvironment, in);
  }
  void on_config(const lcm::ReceiveBuffer* rb, const std::string&) {
    dvf_lcm::controller_config_t m{};
    if (!decode(rb, kConfig, &m)) return;
    queue(configs, kConfig, ConfigIn{m.seq, controller_config_from(m)});
  }
  // Another daemon's heartbeat: its run id and when it was heard (the real-time thread reads
  // both; this thread alone writes them).
  void on_status(const lcm::ReceiveBuffer* rb, const std::string&) {
    std::string component;
    int64_t sender = 0;
    const int size = static_cast<int>(rb->data_size);
    if (!status_sender(rb->data, size, &component, &sender)) return;
    if (component != "dvf-rtd" || sender == 0 || sender == run_id) return;
    other_run_id.store(sender, std::memory_order_relaxed);
    other_heard.store(run_time(), std::memory_order_release);
  }
  void on_command(const lcm::ReceiveBuffer* rb, const std::string&) {
    dvf_lcm::command_t m{};
    if (!decode(rb, kCommand, &m)) return;
    queue(commands, kCommand, CommandIn{m.seq, m.command, m.run_id});
  }

  // ---- publish thread: fixed records to LCM messages ---------------------------------------
  void publish(const ProxyOut& o) {
    dvf_lcm::proxy_state_t m{};
    m.utime = o.utime;
    m.seq = o.seq;
    m.run_id = run_id;
    m.tick = o.tick;
    m.t = o.t;
    m.safety = o.safety;
    for (int i = 0; i < 3; ++i) {
      m.p_WT[i] = o.X_WT.p(i);
      m.p_WD[i] = o.X_WD.p(i);
    }
    to_quat(o.X_WT.R, m.quat_WT);
    to_quat(o.X_WD.R, m.quat_WD);
    copy6(o.log_e, m.log_e);
    m.e_p = o.e_p;
    m.e_r = o.e_r;
    copy6(o.F_T, m.F_T);
    copy6(o.V_WD, m.V_WD);
    copy6(o.V_adm, m.V_adm_T);
    copy6(o.V_fb, m.V_fb_T);
    copy6(o.V_ff, m.V_ff_T);
    copy6(o.V_cmd, m.V_cmd_T);
    m.status = o.status;
    m.num_ticks = o.n;
    m.joint_seq.assign(o.joint_seq, o.joint_seq + o.n);
    m.t_joint.assign(o.t_joint, o.t_joint + o.n);
    m.env_seq.assign(o.env_seq, o.env_seq + o.n);
    m.t_env.assign(o.t_env, o.t_env + o.n);
    m.config_seq.assign(o.config_seq, o.config_seq + o.n);
    m.hold.assign(o.hold, o.hold + o.n);
    m.wake.assign(o.wake, o.wake + o.n);
    m.slept.assign(o.slept, o.slept + o.n);
    lc.publish(config.channels.proxy_state, &m);
  }
  void publish(const StatusOut& o) {
    dvf_lcm::status_t m{};
    m.utime = o.utime;
    m.seq = o.seq;
    m.component = "dvf-rtd";
    m.state = o.state;
    m.fault_flags = 0;
    m.cycles = o.cycles;
    m.overruns = o.overruns;
    m.max_latency = o.wake_max;
    m.run_id = run_id;
    m.safety = o.safety;
    m.reason = o.reason;
    m.message =
        std::string(safety_state_name(static_cast<SafetyState>(o.safety))) + ": " + o.reason;
    if (run_time() - other_heard.load() < kOtherDaemonWindow) {
      m.message += "; another dvf-rtd on this bus: run " + std::to_string(other_run_id.load()) +
                   " (the same channels: neither may drive)";
    }
    m.transitions = o.transitions;
    m.hold_episodes = o.hold_episodes;
    m.window = o.window;
    m.wake_p50 = o.wake_p50;
    m.wake_p99 = o.wake_p99;
    m.compute_p50 = o.compute_p50;
    m.compute_p99 = o.compute_p99;
    m.compute_max = o.compute_max;
    if (o.config_seq >= 0) {
      m.config_result = o.config_applied ? "applied seq " + std::to_string(o.config_seq)
                                         : "rejected seq " + std::to_string(o.config_seq) + ": " +
                                               (o.config_problem ? o.config_problem : "invalid");
    }
    const ChannelNames& c = config.channels;
    m.num_channels = kChannels;
    m.channel = {c.joint_state, c.environment, c.config, c.command};
    m.received.assign(o.received, o.received + kChannels);
    m.dropped.assign(o.dropped, o.dropped + kChannels);
    m.rejected.assign(o.rejected, o.rejected + kChannels);
    lc.publish(config.channels.status, &m);
  }
  void publish_loop() {
    ProxyOut p;
    StatusOut s;
    while (true) {
      bool any = false;
      while (proxy_out.try_dequeue(p)) {
        publish(p);
        any = true;
      }
      while (status_out.try_dequeue(s)) {
        publish(s);
        any = true;
      }
      if (!any) {
        if (rt_done.load()) break;
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    }
  }
  void receive_loop() {
    while (!io_done.load()) lc.handleTimeout(20);
  }

  // ---- real-time thread ------------------------------------------------------------------
  int64_t env_seq = -1, config_seq = -1;  // the last used, for the records
  // 50 older messages in a row (50 ms of joints, 100 ms of environment) mean the sender
  // restarted its count: follow it again.
  SeqGate joint_gate{50}, env_gate{50};
  bool has_joint = false, has_env = false;
  double t_joint = 0.0, t_env = 0.0;
  int bad_joint = 0, bad_env = 0;
  int64_t last_config_seq = -1;
  bool last_config_applied = false;
  const char* last_config_problem = nullptr;
  ProxyOut record;

  StatusOut status(bool stopping) {
    StatusOut s;
    s.utime = wall_us();
    s.seq = status_seq++;
    s.cycles = cycle->tick() / cycle->ticks_per_control();
    s.overruns = overruns;
    s.transitions = safety.transitions();
    s.hold_episodes = safety.hold_episodes();
    s.safety = static_cast<int8_t>(safety.state());
    s.state = stopping                               ? dvf_lcm::status_t::STOPPED
              : safety.state() == SafetyState::kHold ? dvf_lcm::status_t::DEGRADED
                                                     : dvf_lcm::status_t::OK;
    s.reason = safety.reason();
    s.window = static_cast<double>(window_n) * cycle->dt();
    s.wake_max = wake_max;
    s.compute_max = compute_max;
    s.wake_p50 = quantile(wake, wake_n, 0.5);
    s.wake_p99 = quantile(wake, wake_n, 0.99);
    s.compute_p50 = quantile(compute, window_n, 0.5);
    s.compute_p99 = quantile(compute, window_n, 0.99);
    for (int c = 0; c < kChannels; ++c) {
      s.received[c] = received[c].load(std::memory_order_relaxed);
      s.dropped[c] = dropped[c].load(std::memory_order_relaxed);
      s.rejected[c] = rejected[c];
    }
    s.config_seq = last_config_seq;
    s.config_applied = last_config_applied;
    s.config_problem = last_config_problem;
    window_n = wake_n = 0;
    wake_max = compute_max = 0.0;
    return s;
  }

  // One tick: drain the queues (newest by seq wins), safety, the cycle, outputs.
  bool tick(long k, double lateness, bool slept, bool stopping) noexcept {
    const double t = k * cycle->dt();
    bool new_joint = false;
    JointIn j, newest{};
    while (joints.try_dequeue(j)) {
      if (!joint_gate.admit(j.seq)) {
        ++rejected[kJoint];  // stale or duplicate
        continue;
      }
      if ((has_joint || new_joint) && j.t <= (new_joint ? newest.t : t_joint)) {
        ++rejected[kJoint];  // newer by seq, but its time goes backwards: stale, ignored
        continue;
      }
      newest = j;
      new_joint = true;
    }
    if (new_joint) {
      bool ok = newest.n == device.dof() &&
                (newest.valid_mask & ((1 << newest.n) - 1)) == ((1 << newest.n) - 1);
      for (int i = 0; ok && i < newest.n; ++i) ok = std::isfinite(newest.q[i]);
      if (ok && std::isfinite(newest.t)) {
        bad_joint = 0;
        has_joint = true;
        t_joint = newest.t;
      } else {
        ++rejected[kJoint];
        ++bad_joint;
        new_joint = false;
      }
    }
    EnvironmentIn e, newest_env{};
    bool new_env = false;
    while (environments.try_dequeue(e)) {
      if (!env_gate.admit(e.seq)) {
        ++rejected[kEnvironment];
        continue;
      }
      newest_env = e;
      new_env = true;
    }
    if (new_env) {
      if (newest_env.decoded && environment->set_state(newest_env.state)) {
        env_seq = newest_env.seq;
        has_env = true;
        t_env = newest_env.state.t_env;
        bad_env = 0;
      } else {
        ++rejected[kEnvironment];
        ++bad_env;
      }
    }
    ConfigIn c, newest_config{};
    bool new_config = false;
    while (configs.try_dequeue(c)) {
      if (new_config) ++rejected[kConfig];  // one of the two is superseded: counted
      if (new_config && c.seq <= newest_config.seq) continue;
      newest_config = c;
      new_config = true;
    }
    if (new_config) {
      last_config_seq = newest_config.seq;
      last_config_applied = cycle->configure(newest_config.config);
      last_config_problem = last_config_applied ? nullptr
                                                : config_problem(newest_config.config,
                                                                 1.0 / config.cycle.control_rate);
      if (last_config_applied) config_seq = newest_config.seq;
      if (!last_config_applied) ++rejected[kConfig];
    }
    SafetyInputs in;
    CommandIn cmd;
    while (commands.try_dequeue(cmd)) {
      if (cmd.run_id != 0 && cmd.run_id != run_id) {
        ++rejected[kCommand];
        continue;
      }
      in.arm |= cmd.command == dvf_lcm::command_t::ARM;
      in.disarm |= cmd.command == dvf_lcm::command_t::DISARM;
      if (cmd.command != dvf_lcm::command_t::ARM && cmd.command != dvf_lcm::command_t::DISARM) {
        ++rejected[kCommand];
      }
    }
    in.now = t;
    in.other_daemon = t - other_heard.load(std::memory_order_acquire) < kOtherDaemonWindow;
    in.has_joint = has_joint;
    in.t_joint = t_joint;
    in.has_environment = has_env;
    in.t_environment = t_env;
    in.bad_in_a_row = std::max(bad_joint, bad_env);
    in.lateness = lateness;
    in.stop = stopping;
    const bool changed = safety.update(in);
    const bool hold = safety.state() != SafetyState::kArmed;
    cycle->set_hold(hold);

    CycleInput input;
    if (new_joint) {
      input.q = newest.q;
      input.t_q = newest.t;
    }
    const CycleOutput& out = cycle->update(input);

    const long ratio = cycle->ticks_per_control();
    const int i = static_cast<int>(k % ratio);
    if (i == 0) {
      record.utime = wall_us();
      record.tick = k;
      record.t = t;
      record.safety = static_cast<int8_t>(safety.state());
      record.X_WT = out.X_WT;
      record.X_WD = out.control.reference.g_d;
      const ControlTerms& terms = out.control.control.terms;
      record.log_e = terms.log_e;
      record.e_p = terms.e_p;
      record.e_r = terms.e_r;
      record.F_T = out.F_T;
      record.V_WD = out.control.reference.V_d;
      record.V_adm = terms.V_adm;
      record.V_fb = terms.V_fb;
      record.V_ff = terms.V_ff;
      record.V_cmd = out.V_cmd_T;
      record.status = static_cast<int32_t>(out.status);
      record.n = static_cast<int32_t>(ratio);
    }
    record.joint_seq[i] = new_joint ? newest.seq : -1;
    record.t_joint[i] = new_joint ? newest.t : 0.0;
    record.env_seq[i] = has_env ? env_seq : -1;
    record.t_env[i] = has_env ? t_env : 0.0;
    record.config_seq[i] = config_seq;
    record.hold[i] = hold ? 1 : 0;
    record.wake[i] = static_cast<float>(lateness);
    record.slept[i] = slept ? 1 : 0;
    if (i == ratio - 1) {
      record.seq = proxy_seq++;
      proxy_out.try_enqueue(record);
    }
    return changed;
  }

  void rt_loop(const std::atomic<bool>& stop) {
    if (config.realtime) {
      sched_param p{};
      p.sched_priority = config.priority;
      const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
      if (err != 0) {
        std::fprintf(stderr,
                     "dvf-rtd: warning: no SCHED_FIFO (%s); running without real-time "
                     "priority\n",
                     std::strerror(err));
      }
    }
    const double dt = cycle->dt();
    const long status_every =
        std::max(1L, std::lround(config.cycle.haptic_rate / config.status_rate));
    const long end_tick =
        config.duration > 0.0 ? std::lround(config.duration * config.cycle.haptic_rate) : -1;
    const int64_t dt_ns = std::llround(dt * 1e9);
    for (long k = 0;; ++k) {
      const int64_t due = start_ns + k * dt_ns;
      const timespec wake_at{static_cast<time_t>(due / 1000000000),
                             static_cast<long>(due % 1000000000)};
      // A tick already due (the last one ended late) is run at once: no wake-up to measure.
      const bool slept = run_time() < k * dt;
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake_at, nullptr) == EINTR) {
      }
      const double woke = run_time();
      const double lateness = std::max(0.0, woke - k * dt);
      if (lateness > dt) ++overruns;
      const bool stopping =
          stop.load(std::memory_order_relaxed) || (end_tick >= 0 && k >= end_tick);
      const bool changed = tick(k, lateness, slept, stopping);
      const double spent = run_time() - woke;
      if (window_n < kMaxWindow) compute[window_n++] = spent;
      if (slept && wake_n < kMaxWindow) wake[wake_n++] = lateness;
      if (slept) wake_max = std::max(wake_max, lateness);
      compute_max = std::max(compute_max, spent);
      if (changed || (k + 1) % status_every == 0 || stopping)
        status_out.try_enqueue(status(stopping));
      if (stopping) break;
    }
  }
};

Daemon::Daemon(const DaemonConfig& config, const DeviceModel& device)
    : impl_(std::make_unique<Impl>(config, device)) {
  Impl& d = *impl_;
  if (!d.lc.good()) {
    throw std::runtime_error("LCM could not start on " + config.lcm_url +
                             "; for udpm a multicast route is needed, e.g. "
                             "'ip route add 224.0.0.0/4 dev lo' (or set lcm.url)");
  }
  std::random_device rd;
  d.run_id = (static_cast<int64_t>(rd()) << 31 ^ static_cast<int64_t>(rd())) & 0x7fffffffffffffff;
  if (d.run_id == 0) d.run_id = 1;
  // Until the first environment_t the cycle holds: its placeholder is never tracked.
  d.environment = std::make_unique<MeasuredEnvironment>();
  d.environment->set_horizon(environment_horizon(config.safety));
  SE3 X_WT0;
  X_WT0.p = config.proxy_position;
  X_WT0.R = rotation_from_rpy(config.proxy_rpy);
  d.cycle = std::make_unique<RtCycle>(*d.environment, config.cycle, X_WT0, &device);
  const ChannelNames& c = config.channels;
  // LCM queues 30 messages per subscription by default and its receive thread drops the rest:
  // 30 ms of joints after a stall of the receive thread. Room for as many as the queues hold.
  d.lc.subscribe(c.joint_state, &Impl::on_joint, &d)->setQueueCapacity(kQueued[kJoint]);
  d.lc.subscribe(c.environment, &Impl::on_environment, &d)->setQueueCapacity(kQueued[kEnvironment]);
  d.lc.subscribe(c.config, &Impl::on_config, &d)->setQueueCapacity(kQueued[kConfig]);
  d.lc.subscribe(c.command, &Impl::on_command, &d)->setQueueCapacity(kQueued[kCommand]);
  d.lc.subscribe(c.status, &Impl::on_status, &d);
}

Daemon::~Daemon() = default;

int64_t Daemon::run_id() const { return impl_->run_id; }

namespace {
// The real-time thread alone on `cpu`, the others on the remaining CPUs (a warning when the
// CPU does not exist; the threads then stay where the scheduler puts them).
void pin(int cpu, std::thread& rt, std::initializer_list<std::thread*> others) {
  const int n = static_cast<int>(std::thread::hardware_concurrency());
  cpu_set_t one, rest;
  CPU_ZERO(&one);
  CPU_ZERO(&rest);
  CPU_SET(cpu, &one);
  for (int c = 0; c < n; ++c)
    if (c != cpu) CPU_SET(c, &rest);
  const int err = pthread_setaffinity_np(rt.native_handle(), sizeof one, &one);
  if (err != 0) {
    std::fprintf(stderr, "dvf-rtd: warning: realtime.cpu = %d not usable (%s; %d CPUs)\n", cpu,
                 std::strerror(err), n);
    return;
  }
  if (CPU_COUNT(&rest) == 0) return;
  for (std::thread* t : others) pthread_setaffinity_np(t->native_handle(), sizeof rest, &rest);
}
}  // namespace

int Daemon::run(const std::atomic<bool>& stop) {
  Impl& d = *impl_;
  if (d.config.realtime && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "dvf-rtd: warning: mlockall failed (%s); memory may page\n",
                 std::strerror(errno));
  }
  // As cyclictest does: ask for no deep idle states while the loop runs (the request holds
  // while the file stays open); a wake-up from deep idle costs tens of microseconds.
  struct DmaLatency {
    int fd = -1;
    ~DmaLatency() {
      if (fd >= 0) close(fd);
    }
  } dma;
  if (d.config.realtime) {
    dma.fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    const int32_t zero = 0;
    if (dma.fd < 0 || write(dma.fd, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
      std::fprintf(stderr, "dvf-rtd: note: /dev/cpu_dma_latency not set (%s); idle states stay\n",
                   std::strerror(errno));
    }
  }
  timespec start;
  clock_gettime(CLOCK_MONOTONIC, &start);
  d.start_ns = static_cast<int64_t>(start.tv_sec) * 1000000000 + start.tv_nsec;
  d.t0 = 1e-9 * static_cast<double>(d.start_ns);
  std::thread receiver([&d] { d.receive_loop(); });
  std::thread publisher([&d] { d.publish_loop(); });
  std::thread rt([&d, &stop] { d.rt_loop(stop); });
  if (d.config.cpu >= 0) pin(d.config.cpu, rt, {&receiver, &publisher});
  rt.join();
  d.rt_done = true;
  publisher.join();
  d.io_done = true;
  receiver.join();
  return kExitOk;
}

}  // namespace dvf_rt
