#include "dvf_rt/daemon/input_arbiter.hpp"

#include <readerwriterqueue/readerwriterqueue.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "dvf_lcm/command_t.hpp"
#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_lcm/lcmt_panda_status.hpp"
#include "dvf_rt/daemon/config.hpp"
#include "messages.hpp"

namespace dvf_rt {

namespace {
constexpr double kOtherDaemonWindow = 1.0;  // [s] another daemon counts this long after heard

StreamPolicy row(std::string name, std::string channel, int queue, Ordering order,
                 ClockPolicy clock, double stale_after) {
  StreamPolicy p;
  p.name = std::move(name);
  p.channel = std::move(channel);
  p.queue = queue;
  p.order = order;
  p.clock = clock;
  p.stale_after = stale_after;
  return p;
}
}  // namespace

std::array<StreamPolicy, kStreams> stream_policies(const DaemonConfig& config) {
  const ChannelNames& c = config.channels;
  const SafetyConfig& safety = config.safety;
  const StreamClocks& k = config.clocks;
  const double never = std::numeric_limits<double>::infinity();
  using O = Ordering;
  using C = ClockPolicy;
  // Queues: a second of 1 kHz joints, half a second of 500 Hz environment.
  std::array<StreamPolicy, kStreams> t;
  t[kJointStream] =
      row("joint_state", c.joint_state, 1024, O::kSeq, k.joint_state, safety.joint_stale);
  t[kJointStream].time_advances = true;
  t[kEnvironmentStream] =
      row("environment", c.environment, 256, O::kSeq, k.environment, safety.environment_stale);
  t[kEnvironmentStream].sigma_max = safety.environment_sigma;
  t[kEnvironmentStream].distrust = safety.environment_distrust;
  t[kConfigStream] = row("config", c.config, 64, O::kSeq, C::kArrival, never);
  t[kConfigStream].superseded_refused = true;
  t[kCommandStream] = row("command", c.command, 64, O::kArrival, C::kArrival, never);
  t[kPeerStatusStream] = row("status", c.status, 64, O::kArrival, C::kArrival, kOtherDaemonWindow);
  // Drake's arm status has no seq: newest by its utime; taken at its arrival (its stamp is the
  // driver's clock), stale after arm_stale.
  t[kArmStream] = row("arm_status", c.arm_status, 1024, O::kTime, C::kArrival, safety.arm_stale);
  t[kArmStream].time_advances = true;
  t[kArmStream].role = kArmStatusChannel.publisher;
  t[kJointStream].role = kJointStateChannel.publisher;
  t[kEnvironmentStream].role = kEnvironmentChannel.publisher;
  t[kConfigStream].role = kConfigChannel.publisher;
  t[kCommandStream].role = kCommandChannel.publisher;
  t[kPeerStatusStream].role = kStatusChannel.publisher;
  // Another dvf-rtd's status holds this one even unsigned: two controllers must never drive
  // from the same inputs, and an open daemon can read signed ones (docs/security.md).
  t[kPeerStatusStream].signed_with_keys = false;
  return t;
}

template <typename T>
using Queue = moodycamel::ReaderWriterQueue<T>;

// One row's state: its queue (receive side to real-time side), its ordering and clock, counts.
template <typename Sample>
struct StreamState {
  explicit StreamState(const StreamPolicy& p)
      : policy(p), queue(static_cast<size_t>(p.queue)), gate(p.resync_after) {}
  StreamPolicy policy;
  Queue<Sample> queue;
  SeqGate gate;
  ClockMap clock;
  std::atomic<int64_t> received{0}, dropped{0};
  std::atomic<int64_t> refused[kAuthRefusals] = {};
  int64_t rejected = 0;
  bool has = false;       // a message was ever accepted
  double t_newest = 0.0;  // [s] the newest accepted one's time
  int bad_in_a_row = 0;
  bool distrusted = false;  // valid samples came since the newest accepted, none trusted
  Sample newest;            // the newest accepted, for TickInputs

  void queue_one(const Sample& s) {
    if (queue.try_enqueue(s)) {
      ++received;
    } else {
      ++dropped;
    }
  }
  double map(const Arrival& a, int64_t wall_offset_ns) noexcept {
    switch (policy.clock) {
      case ClockPolicy::kSendTime:
        return clock.map(1e-6 * static_cast<double>(a.utime), a.t_recv);
      case ClockPolicy::kWall:
        return wall_stamp_time(a.utime, wall_offset_ns);
      case ClockPolicy::kArrival:
        break;
    }
    return a.t_recv;
  }
  // Drains the queue: the newest admitted sample by the row's order, or nullptr. `valid`
  // judges that one sample (a refused one counts toward bad_in_a_row); `trusted` then says
  // whether a valid one is to be taken (an untrusted one is taken for none: rejected, without
  // counting as bad; `distrusted` until a trusted one comes).
  template <typename Valid, typename Trusted>
  const Sample* drain(Stream id, int tick, int64_t wall_offset_ns, ArrivalLog* log, Valid valid,
                      Trusted trusted) noexcept {
    Sample s;
    bool fresh = false;
    while (queue.try_dequeue(s)) {
      log->add(id, static_cast<int8_t>(tick), s.at.seq, s.at.utime, s.at.t_recv,
               s.at.new_sender ? ArrivalLog::kNewSender : 0);
      s.at.t = map(s.at, wall_offset_ns);
      if (s.at.new_sender) gate.restart();  // a restarted sender is followed at once
      const bool admitted = policy.order == Ordering::kArrival ||
                            gate.admit(policy.order == Ordering::kTime ? s.at.utime : s.at.seq);
      // newer by seq, but its time goes backwards: stale, refused
      const bool back =
          policy.time_advances && (has || fresh) && s.at.t <= (fresh ? newest.at.t : t_newest);
      if (!admitted || back) {
        ++rejected;
        continue;
      }
      if (fresh && policy.superseded_refused) ++rejected;
      newest = s;
      fresh = true;
    }
    if (!fresh) return nullptr;
    if (!valid(newest)) {
      ++rejected;
      ++bad_in_a_row;
      return nullptr;
    }
    bad_in_a_row = 0;
    if (!trusted(newest)) {
      ++rejected;
      distrusted = true;
      return nullptr;
    }
    distrusted = false;
    has = true;
    t_newest = newest.at.t;
    return &newest;
  }
  template <typename Valid>
  const Sample* drain(Stream id, int tick, int64_t wall_offset_ns, ArrivalLog* log,
                      Valid valid) noexcept {
    return drain(id, tick, wall_offset_ns, log, valid, [](const Sample&) { return true; });
  }
  StreamCounts counts() const {
    StreamCounts c{received.load(std::memory_order_relaxed),
                   dropped.load(std::memory_order_relaxed), rejected};
    for (int r = 0; r < kAuthRefusals; ++r)
      c.refused[r] = refused[r].load(std::memory_order_relaxed);
    return c;
  }
};

struct InputArbiter::Impl {
  Impl(const std::array<StreamPolicy, kStreams>& p, int d, int64_t id, int a)
      : dof(d),
        arm_dof(a),
        run_id(id),
        joints(p[kJointStream]),
        environments(p[kEnvironmentStream]),
        configs(p[kConfigStream]),
        commands(p[kCommandStream]),
        peers(p[kPeerStatusStream]),
        arms(p[kArmStream]) {}
  int dof, arm_dof;
  int64_t run_id;
  StreamState<JointSample> joints;
  StreamState<EnvironmentSample> environments;
  StreamState<ConfigRequest> configs;
  StreamState<CommandRequest> commands;
  StreamState<PeerStatus> peers;
  StreamState<ArmSample> arms;
  TickInputs in;

  // Whether the message is authentic (always, for an open stream); `new_sender` set for the
  // first of a sender's epoch.
  template <typename S>
  bool verified(S& s, const void* data, int size, int64_t wall_us, bool* new_sender) {
    *new_sender = false;
    if (!s.policy.authenticate) return true;
    const AuthResult r = s.policy.authenticate(data, size, wall_us);
    if (!r.ok) {
      ++s.refused[static_cast<int>(r.refusal)];
      ++s.dropped;
      return false;
    }
    *new_sender = r.new_sender;
    return true;
  }
  template <typename S, typename M>
  bool decoded(S& s, const void* data, int size, M* m, int count_offset = -1, int max = 0) {
    // With count_offset >= 0, the array length field there must lie in [0, max] before
    // anything is decoded (messages.hpp).
    if ((count_offset >= 0 && !length_within(data, size, count_offset, max)) ||
        !lcm_decode(data, size, m)) {
      ++s.dropped;
      return false;
    }
    return true;
  }
};

InputArbiter::InputArbiter(const std::array<StreamPolicy, kStreams>& policies, int dof,
                           int64_t run_id, int arm_dof)
    : impl_(std::make_unique<Impl>(policies, dof, run_id, arm_dof)) {}

InputArbiter::~InputArbiter() = default;

void InputArbiter::receive(Stream stream, const void* data, int size, double t_recv,
                           int64_t wall_us) {
  Impl& d = *impl_;
  bool new_sender = false;  // the first message of an authenticated sender
  switch (stream) {
    case kJointStream: {
      dvf_lcm::joint_state_t m{};
      if (!d.verified(d.joints, data, size, wall_us, &new_sender) ||
          !d.decoded(d.joints, data, size, &m, kJointCountOffset, kMaxJoints)) {
        return;
      }
      JointSample s;
      s.at = {m.seq, m.utime, t_recv, 0.0, new_sender};
      s.n = static_cast<int>(m.position.size()) == m.num_joints ? m.num_joints : -1;
      s.valid_mask = m.valid_mask;
      for (int i = 0; i < s.n; ++i) {
        s.q[i] = m.position[i];
        s.finite &= std::isfinite(s.q[i]);
      }
      for (const double v : m.velocity) s.finite &= std::isfinite(v);
      d.joints.queue_one(s);
      return;
    }
    case kEnvironmentStream: {
      dvf_lcm::environment_t m{};
      if (!d.verified(d.environments, data, size, wall_us, &new_sender) ||
          !d.decoded(d.environments, data, size, &m, kEnvCountOffset,
                     EnvironmentState::kMaxParams)) {
        return;
      }
      EnvironmentSample s;
      s.at = {m.seq, m.utime, t_recv, 0.0, new_sender};
      s.fits = environment_state_from(m, 0.0, &s.state);
      s.sigma = m.sigma;
      s.confidence = m.confidence;
      d.environments.queue_one(s);
      return;
    }
    case kConfigStream: {
      dvf_lcm::controller_config_t m{};
      if (!d.verified(d.configs, data, size, wall_us, &new_sender) ||
          !d.decoded(d.configs, data, size, &m))
        return;
      d.configs.queue_one({{m.seq, m.utime, t_recv, 0.0, new_sender}, controller_config_from(m)});
      return;
    }
    case kCommandStream: {
      dvf_lcm::command_t m{};
      if (!d.verified(d.commands, data, size, wall_us, &new_sender)) return;
      if (!string_fits(data, size, kCommandRequesterOffset)) {  // before lcm-gen reads it
        ++d.commands.dropped;
        return;
      }
      if (!d.decoded(d.commands, data, size, &m)) return;
      d.commands.queue_one({{m.seq, m.utime, t_recv, 0.0, new_sender}, m.command, m.run_id});
      return;
    }
    case kPeerStatusStream: {
      // Only the leading fields are read (a status carries strings the daemon need not decode);
      // only another dvf-rtd's status is this stream's: the peers' and this daemon's own are not.
      PeerStatus s;
      std::string component;
      if (!status_sender(data, size, &s.at.utime, &s.at.seq, &component, &s.run_id) ||
          component != "dvf-rtd" || s.run_id == 0 || s.run_id == d.run_id) {
        return;
      }
      if (!d.verified(d.peers, data, size, wall_us, &new_sender)) return;
      s.at.t_recv = t_recv;
      d.peers.queue_one(s);
      return;
    }
    case kArmStream: {
      dvf_lcm::lcmt_panda_status m{};
      if (!d.verified(d.arms, data, size, wall_us, &new_sender) ||
          !d.decoded(d.arms, data, size, &m, kArmCountOffset, kMaxJoints)) {
        return;
      }
      ArmSample s;
      int64_t utime = 0, stamp = 0;
      message_stamp(data, size, &utime, &stamp);  // decoded: long enough
      s.at = {stamp, m.utime, t_recv, 0.0, new_sender};
      s.n = static_cast<int>(m.joint_position.size()) == m.num_joints ? m.num_joints : -1;
      for (int i = 0; i < s.n; ++i) {
        s.q[i] = m.joint_position[i];
        s.finite &= std::isfinite(s.q[i]);
      }
      s.reflex = m.robot_mode == dvf_lcm::lcmt_panda_status::kReflex ||
                 m.robot_mode == dvf_lcm::lcmt_panda_status::kUserStopped;
      d.arms.queue_one(s);
      return;
    }
    case kStreams:
      break;
  }
}

const TickInputs& InputArbiter::drain(double t, int tick, int64_t wall_offset_ns,
                                      ArrivalLog* log) noexcept {
  Impl& d = *impl_;
  TickInputs& in = d.in;
  in.t = t;
  const int dof = d.dof;
  const int mask = (1 << dof) - 1;
  in.joint =
      d.joints.drain(kJointStream, tick, wall_offset_ns, log, [dof, mask](const JointSample& s) {
        return s.n == dof && (s.valid_mask & mask) == mask && s.finite && std::isfinite(s.at.t);
      });
  in.environment = d.environments.drain(
      kEnvironmentStream, tick, wall_offset_ns, log,
      [](EnvironmentSample& s) {
        s.state.t_env = s.at.t;
        return s.fits && environment_state_problem(s.state) == nullptr && std::isfinite(s.sigma);
      },
      [&p = d.environments.policy](const EnvironmentSample& s) {
        return s.sigma <= p.sigma_max && (s.confidence & p.distrust) == 0;
      });
  // A configuration is judged by the cycle it is for (RtCycle::configure), whole.
  in.config = d.configs.drain(kConfigStream, tick, wall_offset_ns, log,
                              [](const ConfigRequest&) { return true; });
  // Every request counts, each judged on its own.
  in.arm = in.disarm = false;
  CommandRequest c;
  while (d.commands.queue.try_dequeue(c)) {
    log->add(kCommandStream, static_cast<int8_t>(tick), c.at.seq, c.at.utime, c.at.t_recv,
             c.at.new_sender ? ArrivalLog::kNewSender : 0);
    const bool ours = c.run_id == 0 || c.run_id == d.run_id;
    const bool known = c.command == dvf_lcm::command_t::ARM ||
                       c.command == dvf_lcm::command_t::DISARM ||
                       c.command == dvf_lcm::command_t::ENABLE;
    if (!ours || !known) {
      ++d.commands.rejected;
      continue;
    }
    in.arm |= c.command == dvf_lcm::command_t::ARM;
    in.disarm |= c.command == dvf_lcm::command_t::DISARM;
    if (c.command == dvf_lcm::command_t::ENABLE) {
      in.t_enable = in.has_enable ? std::max(in.t_enable, c.at.t_recv) : c.at.t_recv;
      in.has_enable = true;
    }
  }
  d.peers.drain(kPeerStatusStream, tick, wall_offset_ns, log,
                [](const PeerStatus&) { return true; });
  const int arm_dof = d.arm_dof;
  in.arm_state = d.arms.drain(kArmStream, tick, wall_offset_ns, log, [arm_dof](const ArmSample& s) {
    return arm_dof > 0 && s.n == arm_dof && s.finite;
  });
  if (in.arm_state != nullptr) in.arm_reflex = in.arm_state->reflex;
  in.has_arm = d.arms.has;
  in.t_arm = d.arms.t_newest;
  in.has_joint = d.joints.has;
  in.t_joint = d.joints.t_newest;
  in.has_environment = d.environments.has;
  in.t_environment = d.environments.t_newest;
  in.environment_distrusted = d.environments.distrusted;
  in.bad_in_a_row =
      std::max({d.joints.bad_in_a_row, d.environments.bad_in_a_row, d.arms.bad_in_a_row});
  in.other_daemon = d.peers.has && t - d.peers.t_newest < d.peers.policy.stale_after;
  in.other_run_id = d.peers.newest.run_id;
  return in;
}

void InputArbiter::refused(Stream s) noexcept {
  switch (s) {
    case kJointStream:
      ++impl_->joints.rejected;
      break;
    case kEnvironmentStream:
      ++impl_->environments.rejected;
      break;
    case kConfigStream:
      ++impl_->configs.rejected;
      break;
    case kCommandStream:
      ++impl_->commands.rejected;
      break;
    case kArmStream:
      ++impl_->arms.rejected;
      break;
    default:
      ++impl_->peers.rejected;
  }
}

const StreamPolicy& InputArbiter::policy(Stream s) const {
  switch (s) {
    case kJointStream:
      return impl_->joints.policy;
    case kEnvironmentStream:
      return impl_->environments.policy;
    case kConfigStream:
      return impl_->configs.policy;
    case kCommandStream:
      return impl_->commands.policy;
    case kArmStream:
      return impl_->arms.policy;
    default:
      return impl_->peers.policy;
  }
}

StreamCounts InputArbiter::counts(Stream s) const {
  switch (s) {
    case kJointStream:
      return impl_->joints.counts();
    case kEnvironmentStream:
      return impl_->environments.counts();
    case kConfigStream:
      return impl_->configs.counts();
    case kCommandStream:
      return impl_->commands.counts();
    case kArmStream:
      return impl_->arms.counts();
    default:
      return impl_->peers.counts();
  }
}

}  // namespace dvf_rt
