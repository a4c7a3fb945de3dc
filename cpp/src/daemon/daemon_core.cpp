#include "dvf_rt/daemon/daemon_core.hpp"

#include <readerwriterqueue/readerwriterqueue.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "dvf_lcm/lcmt_panda_command.hpp"
#include "dvf_lcm/lcmt_panda_status.hpp"
#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_lcm/status_t.hpp"
#include "dvf_rt/daemon/cycle_record.hpp"
#include "dvf_rt/daemon/message_auth.hpp"
#include "dvf_rt/reference/measured_environment.hpp"
#include "record_codec.hpp"

namespace dvf_rt {
namespace {

// One status report, as the real-time thread assembles it.
struct StatusRecord {
  int64_t utime = 0, seq = 0, cycles = 0, overruns = 0, transitions = 0, hold_episodes = 0;
  int8_t state = 0, safety = 0;
  const char* reason = "";
  LoopWindow timing;
  StreamCounts counts[kStreams];
  int64_t config_seq = -1;
  bool config_applied = false;
  const char* config_problem = nullptr;
  bool other_daemon = false;
  int64_t other_run_id = 0;
  int64_t proxy_states_dropped = 0;
  bool arm_singular = false;   // the last cycle's twist met a direction the arm has lost
  bool arm_workspace = false;  // the last cycle's twist was scaled to stop before a face
};

template <typename T>
using Queue = moodycamel::ReaderWriterQueue<T>;

// One tick's joint command to the arm, as the real-time thread hands it to the publisher.
struct ArmCommandRecord {
  int64_t utime = 0;
  int n = 0;
  double qd[kMaxJoints] = {};
};

constexpr const char* kArmReflex = "arm stopped by its driver (reflex or user stop)";
constexpr const char* kArmParted = "arm parted from its command (blocked, or its servo lost)";
constexpr const char* kArmPastLimit = "arm past a joint's position limit (measured)";
constexpr const char* kArmOutside = "arm's tool outside its workspace (measured)";

// The arm of `config.arm` (its workspace checked against `margin`), or none without a URDF.
// Throws std::invalid_argument naming the key.
std::unique_ptr<ArmModel> arm_model(const ArmConfig& a, double margin) {
  if (a.urdf.empty()) return nullptr;
  DeviceModel chain = DeviceModel::from_urdf_file(a.urdf, a.base, a.tool);
  const auto joints = [&](const std::vector<double>& v, const char* key) {
    if (static_cast<int>(v.size()) != chain.dof()) {
      throw std::invalid_argument(std::string(key) + ": has " + std::to_string(v.size()) +
                                  " values; expected one per joint of " + a.urdf + " (" +
                                  std::to_string(chain.dof()) + ")");
    }
    return VecX(Eigen::Map<const VecX>(v.data(), chain.dof()));
  };
  const VecX acceleration = joints(a.acceleration, "arm.acceleration");
  const VecX jerk = joints(a.jerk, "arm.jerk");
  joints(a.q0, "arm.q0");
  const std::vector<double>& w = a.workspace;
  if (!w.empty() && (w.size() != 6 || !(w[0] < w[3] && w[1] < w[4] && w[2] < w[5]))) {
    throw std::invalid_argument(
        "arm.workspace: expected [] or [x_min, y_min, z_min, x_max, y_max, z_max] [m] with each "
        "lower bound below its upper one");
  }
  for (int i = 0; !w.empty() && i < 3; ++i) {
    if (!(w[i + 3] - w[i] > 2.0 * margin)) {
      throw std::invalid_argument("arm.workspace_margin: " + std::to_string(margin) +
                                  " m; expected under half the arm.workspace box's narrowest "
                                  "width");
    }
  }
  SE3 X_ET;
  X_ET.p = a.tool_xyz;
  X_ET.R = rotation_from_rpy(a.tool_rpy);
  return std::make_unique<ArmModel>(std::move(chain), X_ET, acceleration, jerk);
}

std::unique_ptr<RtCycle> make_cycle(ReferenceSource& source, const DaemonConfig& c,
                                    const ArmModel* arm, const SE3& X_WT0,
                                    const DeviceModel& device) {
  if (arm == nullptr) return std::make_unique<RtCycle>(source, c.cycle, X_WT0, &device);
  CycleConfig cycle = c.cycle;
  cycle.joints.dt = 1.0 / cycle.haptic_rate;
  const std::vector<double>& w = c.arm.workspace;
  if (!w.empty()) {
    cycle.workspace.lower = Vec3(w[0], w[1], w[2]);
    cycle.workspace.upper = Vec3(w[3], w[4], w[5]);
  }
  const VecX q0 = Eigen::Map<const VecX>(c.arm.q0.data(), arm->dof());
  return std::make_unique<RtCycle>(source, cycle, *arm, q0, &device);
}

void to_quat(const Mat3& R, double* q) {
  const Eigen::Quaterniond e(R);
  q[0] = e.w();
  q[1] = e.x();
  q[2] = e.y();
  q[3] = e.z();
}

void copy6(const Vec6& v, double* out) {
  for (int i = 0; i < 6; ++i) out[i] = v(i);
}

// The policy table with each stream's authentication: from the keys, or the given hooks.
std::array<StreamPolicy, kStreams> policies(
    const DaemonConfig& c, const AuthHooks& hooks,
    std::array<std::unique_ptr<StreamAuthenticator>, kStreams>* authenticators,
    const RoleKeys* keys) {
  std::array<StreamPolicy, kStreams> t = stream_policies(c);
  for (int i = 0; i < kStreams; ++i) {
    StreamPolicy& p = t[i];
    if (keys == nullptr) {
      p.authenticate = hooks[i];
      continue;
    }
    if (!p.signed_with_keys) continue;
    auto& a = (*authenticators)[i];
    a = std::make_unique<StreamAuthenticator>(p.role, keys->key, keys->has, c.security.window);
    p.authenticate = [a = a.get(), channel = p.channel](const void* data, int size,
                                                        int64_t wall_us) {
      return a->check(channel, data, size, wall_us);
    };
  }
  return t;
}

std::unique_ptr<RoleKeys> role_keys(const DaemonConfig& c) {
  if (c.security.keys.empty()) return nullptr;
  auto keys = std::make_unique<RoleKeys>(read_role_keys(c.security.keys));
  for (int r = 0; r < kRoles; ++r) {
    if (!keys->has[r]) {
      throw std::invalid_argument("security.keys: " + c.security.keys + " has no " +
                                  role_name(static_cast<Role>(r)) +
                                  ".key; expected console.key, device.key, environment.key and "
                                  "daemon.key there (dvf-rt keygen writes them)");
    }
  }
  return keys;
}

}  // namespace

struct DaemonCore::Impl {
  Impl(const DaemonConfig& c, const DeviceModel& d, Bus& b, const Clock& k, int64_t id,
       const SE3& X_WT0, const AuthHooks& hooks)
      : config(c),
        bus(b),
        clock(k),
        run_id(id),
        keys(role_keys(c)),
        signer(keys ? std::make_unique<Signer>(Role::kDaemon,
                                               keys->key[static_cast<int>(Role::kDaemon)])
                    : nullptr),
        arm(arm_model(c.arm, c.cycle.workspace.margin)),
        arbiter(policies(c, hooks, &authenticators, keys.get()), d.dof(), id, arm ? arm->dof() : 0),
        safety(c.safety),
        // Until the first environment_t the cycle holds: its placeholder is never tracked.
        cycle_owned(make_cycle(environment, c, arm.get(), X_WT0, d)),
        cycle(*cycle_owned),
        status_every(std::max(1L, std::lround(c.cycle.haptic_rate / c.status_rate))),
        arm_trail(static_cast<int>(std::clamp(std::lround(c.safety.arm_stale * c.cycle.haptic_rate),
                                              1L, static_cast<long>(RtCycle::kArmTrail)))) {}

  DaemonConfig config;
  Bus& bus;
  const Clock& clock;
  int64_t run_id;
  std::unique_ptr<RoleKeys> keys;  // none: an open bus
  std::unique_ptr<Signer> signer;  // the daemon's outputs, with keys
  std::array<std::unique_ptr<StreamAuthenticator>, kStreams> authenticators;
  std::unique_ptr<ArmModel> arm;  // none: the proxy
  InputArbiter arbiter;
  MeasuredEnvironment environment;
  SafetyMachine safety;
  std::unique_ptr<RtCycle> cycle_owned;
  RtCycle& cycle;
  long status_every;
  // The arm parts from its commands when its state is off each of their integrals over the
  // last arm_stale (the state's age the safety allows; at most RtCycle::kArmTrail ticks).
  int arm_trail;
  LoopStats stats;

  // Real-time side.
  CycleRecord record;
  int64_t env_seq = -1, config_seq = -1;  // in effect, for the record
  int64_t last_config_seq = -1;
  bool last_config_applied = false;
  const char* last_config_problem = nullptr;
  int64_t status_seq = 0, proxy_seq = 0;
  std::atomic<int64_t> proxy_states_dropped{0};
  Queue<CycleRecord> proxy_out{256};
  Queue<StatusRecord> status_out{256};
  Queue<ArmCommandRecord> arm_out{1024};
  std::atomic<int64_t> arm_commands_dropped{0};

  // Publish side.
  CycleRecord outgoing;
  StatusRecord outgoing_status;
  ArmCommandRecord outgoing_arm;
  dvf_lcm::lcmt_panda_command arm_message;
  std::vector<uint8_t> encoded, signed_bytes;

  template <typename M>
  bool publish_message(const std::string& channel, const M& m) {
    encoded.resize(static_cast<size_t>(m.getEncodedSize()));
    m.encode(encoded.data(), 0, static_cast<int>(encoded.size()));
    if (signer == nullptr) {
      return bus.publish(channel, encoded.data(), static_cast<int>(encoded.size()));
    }
    signer->sign(channel, encoded.data(), static_cast<int>(encoded.size()), clock.wall_us(),
                 &signed_bytes);
    return bus.publish(channel, signed_bytes.data(), static_cast<int>(signed_bytes.size()));
  }

  StatusRecord status(bool stopping, const TickInputs& in) noexcept {
    StatusRecord s;
    s.utime = clock.wall_us();
    s.seq = status_seq++;
    s.cycles = cycle.tick() / cycle.ticks_per_control();
    s.overruns = stats.overruns();
    s.transitions = safety.transitions();
    s.hold_episodes = safety.hold_episodes();
    s.safety = static_cast<int8_t>(safety.state());
    s.state = stopping                               ? dvf_lcm::status_t::STOPPED
              : safety.state() == SafetyState::kHold ? dvf_lcm::status_t::DEGRADED
                                                     : dvf_lcm::status_t::OK;
    s.reason = safety.reason();
    s.timing = stats.take(cycle.dt());
    for (int c = 0; c < kStreams; ++c) s.counts[c] = arbiter.counts(static_cast<Stream>(c));
    s.config_seq = last_config_seq;
    s.config_applied = last_config_applied;
    s.config_problem = last_config_problem;
    s.other_daemon = in.other_daemon;
    s.other_run_id = in.other_run_id;
    s.proxy_states_dropped = proxy_states_dropped.load(std::memory_order_relaxed);
    s.arm_singular = (static_cast<uint32_t>(record.status) & kArmSingular) != 0;
    s.arm_workspace = (static_cast<uint32_t>(record.status) & kWorkspace) != 0;
    return s;
  }

  // The cycle's published part, at its first tick.
  void record_cycle(long k, double t, const CycleOutput& out) noexcept {
    CycleRecord& r = record;
    r.utime = clock.wall_us();
    r.tick = k;
    r.t = t;
    r.safety = static_cast<int8_t>(safety.state());
    const Reference& ref = out.step.reference;
    for (int i = 0; i < 3; ++i) {
      r.p_WT[i] = out.X_WT.p(i);
      r.p_WD[i] = ref.g_d.p(i);
    }
    to_quat(out.X_WT.R, r.quat_WT);
    to_quat(ref.g_d.R, r.quat_WD);
    const ControlTerms& terms = out.step.law.terms;
    copy6(terms.log_e, r.log_e);
    r.e_p = terms.e_p;
    r.e_r = terms.e_r;
    copy6(out.F_T, r.F_T);
    copy6(ref.V_d, r.V_WD);
    copy6(terms.V_adm, r.V_adm_T);
    copy6(terms.V_fb, r.V_fb_T);
    copy6(terms.V_ff, r.V_ff_T);
    copy6(out.V_cmd_T, r.V_cmd_T);
    r.status = static_cast<int32_t>(out.status);
    r.num_ticks = static_cast<int32_t>(cycle.ticks_per_control());
  }

  bool tick(long k, double lateness, bool slept, bool stopping) noexcept {
    const double t = static_cast<double>(k) * cycle.dt();
    const long ratio = cycle.ticks_per_control();
    const int i = static_cast<int>(k % ratio);
    if (i == 0) {
      record.arrivals.clear();
      record.wall_offset_ns = clock.wall_offset_ns();  // one offset per cycle, as recorded
      for (int s = 0; s < kRecordedClockStreams; ++s) {
        record.clock_policy[s] = static_cast<int8_t>(arbiter.policy(static_cast<Stream>(s)).clock);
      }
    }
    const TickInputs& in = arbiter.drain(t, i, record.wall_offset_ns, &record.arrivals);
    if (in.environment != nullptr) {
      environment.set_state(in.environment->state);  // checked by the arbiter: taken
      env_seq = in.environment->at.seq;
    }
    if (in.config != nullptr) {
      last_config_seq = in.config->at.seq;
      last_config_applied = cycle.configure(in.config->config);
      last_config_problem =
          last_config_applied ? nullptr
                              : config_problem(in.config->config, 1.0 / config.cycle.control_rate);
      if (last_config_applied) config_seq = in.config->at.seq;
      if (!last_config_applied) arbiter.refused(kConfigStream);
    }
    // With an arm: while not ARMED and at rest, the commands start again where the arm is;
    // while its driver has stopped it (a reflex, its user stop), they stay at rest where it
    // is, so that the first command after its recovery keeps its limits from rest.
    const bool armed = safety.state() == SafetyState::kArmed;
    if (arm && in.arm_state != nullptr && (in.arm_reflex || (!armed && cycle.arm_at_rest()))) {
      cycle.reset_arm(in.arm_state->q);
    }
    SafetyInputs s;
    s.now = t;
    s.with_arm = arm != nullptr;
    s.has_arm = in.has_arm;
    s.t_arm = in.t_arm;
    s.arm_fault = !arm                                                       ? nullptr
                  : in.arm_reflex                                            ? kArmReflex
                  : !cycle.arm_within_limits()                               ? kArmPastLimit
                  : !cycle.config().workspace.contains(cycle.pose().p)       ? kArmOutside
                  : cycle.arm_parting(arm_trail) > config.safety.arm_parting ? kArmParted
                                                                             : nullptr;
    s.has_joint = in.has_joint;
    s.t_joint = in.t_joint;
    s.has_environment = in.has_environment;
    s.t_environment = in.t_environment;
    s.environment_distrusted = in.environment_distrusted;
    s.bad_in_a_row = in.bad_in_a_row;
    // As the record keeps it, so that a replay judges the same lateness alike.
    s.lateness = static_cast<float>(lateness);
    s.other_daemon = in.other_daemon;
    s.has_enable = in.has_enable;
    s.t_enable = in.t_enable;
    s.arm = in.arm;
    s.disarm = in.disarm;
    s.stop = stopping;
    const bool changed = safety.update(s);
    if (safety.freezes(s)) environment.freeze(safety.freeze_time(s), safety.freeze_standoff());
    const bool hold = safety.state() != SafetyState::kArmed;
    cycle.set_hold(hold);

    CycleInput input;
    if (in.joint != nullptr) {
      input.q = in.joint->q;
      input.t_q = in.joint->at.t;
    }
    if (in.arm_state != nullptr) input.q_arm = in.arm_state->q;
    const CycleOutput& out = cycle.update(input);
    if (arm) {  // every tick: the arm's driver expects its command stream at the haptic rate
      ArmCommandRecord a;
      a.utime = clock.wall_us();
      a.n = arm->dof();
      for (int j = 0; j < a.n; ++j) a.qd[j] = out.qd_arm(j);
      if (!arm_out.try_enqueue(a)) ++arm_commands_dropped;
    }
    if (i == 0) record_cycle(k, t, out);
    record.joint_seq[i] = in.joint != nullptr ? in.joint->at.seq : -1;
    record.t_joint[i] = in.joint != nullptr ? in.joint->at.t : 0.0;
    record.env_seq[i] = in.has_environment ? env_seq : -1;
    record.t_env[i] = in.has_environment ? in.t_environment : 0.0;
    record.config_seq[i] = config_seq;
    record.hold[i] = hold ? 1 : 0;
    record.wake[i] = static_cast<float>(lateness);
    record.slept[i] = slept ? 1 : 0;
    if (i == ratio - 1) {
      record.seq = proxy_seq++;
      if (!proxy_out.try_enqueue(record)) ++proxy_states_dropped;
    }
    if (changed || (k + 1) % status_every == 0 || stopping) {
      status_out.try_enqueue(status(stopping, in));
    }
    return changed;
  }

  void publish(const CycleRecord& r) {
    dvf_lcm::proxy_state_t m{};
    to_lcm(r, run_id, &m);
    publish_message(config.channels.proxy_state, m);
  }

  void publish(const ArmCommandRecord& a) {
    dvf_lcm::lcmt_panda_command& m = arm_message;
    m.utime = a.utime;
    m.num_joint_position = 0;
    m.joint_position.clear();
    m.num_joint_velocity = a.n;
    m.joint_velocity.assign(a.qd, a.qd + a.n);
    m.num_joint_torque = 0;
    m.joint_torque.clear();
    m.control_mode_expected = dvf_lcm::lcmt_panda_status::CONTROL_MODE_VELOCITY;
    publish_message(config.channels.arm_command, m);
  }

  void publish(const StatusRecord& o) {
    dvf_lcm::status_t m{};
    m.utime = o.utime;
    m.seq = o.seq;
    m.component = "dvf-rtd";
    m.state = o.state;
    m.fault_flags = 0;
    m.cycles = o.cycles;
    m.overruns = o.overruns;
    m.max_latency = o.timing.wake_max;
    m.run_id = run_id;
    m.safety = o.safety;
    m.reason = o.reason;
    m.message =
        std::string(safety_state_name(static_cast<SafetyState>(o.safety))) + ": " + o.reason;
    if (o.other_daemon) {
      m.message += "; another dvf-rtd on this bus: run " + std::to_string(o.other_run_id) +
                   " (the same channels: neither may drive)";
    }
    if (o.arm_singular) {
      m.message +=
          "; arm at a singular pose: the twist's share along a direction it has lost "
          "is scaled to zero";
    }
    if (o.arm_workspace) {
      m.message += "; arm's tool at its workspace's face: the twist scaled to stop before it";
    }
    if (signer == nullptr) m.message += "; open bus: no keys, any process on it can drive this";
    m.transitions = o.transitions;
    m.hold_episodes = o.hold_episodes;
    m.window = o.timing.window;
    m.wake_p50 = o.timing.wake_p50;
    m.wake_p99 = o.timing.wake_p99;
    m.compute_p50 = o.timing.compute_p50;
    m.compute_p99 = o.timing.compute_p99;
    m.compute_max = o.timing.compute_max;
    if (o.config_seq >= 0) {
      m.config_result = o.config_applied ? "applied seq " + std::to_string(o.config_seq)
                                         : "rejected seq " + std::to_string(o.config_seq) + ": " +
                                               (o.config_problem ? o.config_problem : "invalid");
    }
    m.num_channels = kStreams;
    for (int c = 0; c < kStreams; ++c) {
      m.channel.push_back(arbiter.policy(static_cast<Stream>(c)).channel);
      m.received.push_back(o.counts[c].received);
      m.dropped.push_back(o.counts[c].dropped);
      m.rejected.push_back(o.counts[c].rejected);
      m.auth_refused.emplace_back(o.counts[c].refused, o.counts[c].refused + kAuthRefusals);
    }
    m.authenticated = signer != nullptr ? 1 : 0;
    m.num_auth_reasons = kAuthRefusals;
    m.proxy_states_dropped = o.proxy_states_dropped;
    publish_message(config.channels.status, m);
  }
};

DaemonCore::DaemonCore(const DaemonConfig& config, const DeviceModel& device, Bus& bus,
                       const Clock& clock, int64_t run_id, const SE3& X_WT0, const AuthHooks& hooks)
    : impl_(std::make_unique<Impl>(config, device, bus, clock, run_id, X_WT0, hooks)) {
  Impl& d = *impl_;
  for (int s = 0; s < kStreams; ++s) {
    const auto stream = static_cast<Stream>(s);
    // Without an arm its channel is not heard: a Drake simulation's arm elsewhere on the bus
    // is none of this daemon's business (its states would count as refused inputs).
    if (stream == kArmStream && d.arm == nullptr) continue;
    const StreamPolicy& p = d.arbiter.policy(stream);
    bus.subscribe(
        p.channel,
        [&d, stream](const void* data, int size) {
          d.arbiter.receive(stream, data, size, d.clock.now(), d.clock.wall_us());
        },
        p.queue);
  }
}

DaemonCore::~DaemonCore() = default;

bool DaemonCore::tick(long k, double lateness, bool slept, bool stopping) noexcept {
  return impl_->tick(k, lateness, slept, stopping);
}

LoopStats& DaemonCore::loop_stats() { return impl_->stats; }

bool DaemonCore::publish_pending() {
  Impl& d = *impl_;
  bool any = false;
  while (d.arm_out.try_dequeue(d.outgoing_arm)) {
    d.publish(d.outgoing_arm);
    any = true;
  }
  while (d.proxy_out.try_dequeue(d.outgoing)) {
    d.publish(d.outgoing);
    any = true;
  }
  while (d.status_out.try_dequeue(d.outgoing_status)) {
    d.publish(d.outgoing_status);
    any = true;
  }
  return any;
}

int64_t DaemonCore::run_id() const { return impl_->run_id; }
double DaemonCore::dt() const { return impl_->cycle.dt(); }
SafetyState DaemonCore::safety_state() const { return impl_->safety.state(); }
const char* DaemonCore::safety_reason() const { return impl_->safety.reason(); }
const RtCycle& DaemonCore::cycle() const { return impl_->cycle; }
StreamCounts DaemonCore::counts(Stream stream) const { return impl_->arbiter.counts(stream); }
bool DaemonCore::authenticated() const { return impl_->signer != nullptr; }

}  // namespace dvf_rt
