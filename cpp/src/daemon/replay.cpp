#include "dvf_rt/daemon/replay.hpp"

#include <Eigen/Geometry>
#include <array>
#include <deque>
#include <memory>
#include <stdexcept>
#include <unordered_map>

#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_rt/daemon/bus.hpp"
#include "dvf_rt/daemon/clock.hpp"
#include "dvf_rt/daemon/daemon_core.hpp"
#include "messages.hpp"
#include "record_codec.hpp"

namespace dvf_rt {
namespace {

// A logged message by its channel and stamp: which of the log's events the daemon received.
struct Key {
  std::string_view channel;
  int64_t seq, utime;
  bool operator==(const Key& o) const {
    return seq == o.seq && utime == o.utime && channel == o.channel;
  }
};
struct KeyHash {
  size_t operator()(const Key& k) const {
    return std::hash<std::string_view>()(k.channel) ^ std::hash<int64_t>()(k.seq) * 31 ^
           std::hash<int64_t>()(k.utime) * 1000003;
  }
};

// The bus of a replay: messages come from the log, each when the replay schedules it, with the
// virtual clock set to its recorded arrival; what the daemon publishes is kept per channel.
class LogBus final : public Bus {
 public:
  LogBus(const LogReader& log, VirtualClock& clock) : clock_(clock) {
    for (const LogEvent& e : log.events()) {
      int64_t utime = 0, seq = 0;
      if (message_stamp(e.data, e.size, &utime, &seq))
        index_.emplace(Key{e.channel, seq, utime}, &e);
    }
  }
  void subscribe(const std::string& channel, Handler handler, int) override {
    handlers_.emplace_back(channel, std::move(handler));
  }
  bool publish(const std::string& channel, const void* data, int size) override {
    const auto* b = static_cast<const uint8_t*>(data);
    published_[channel].emplace_back(b, b + size);
    return true;
  }
  void handle(int) override {
    for (const Scheduled& s : scheduled_) {
      clock_.set(s.t_recv);
      flags_ = s.flags;
      for (auto& [channel, handler] : handlers_) {
        if (channel == s.event->channel) handler(s.event->data, s.event->size);
      }
    }
    scheduled_.clear();
  }
  // The logged message of `channel` with this stamp, for the next handle(), with the flags its
  // drain recorded; false when the log does not hold it.
  bool schedule(const std::string& channel, int64_t seq, int64_t utime, double t_recv,
                int8_t flags) {
    const auto it = index_.find(Key{channel, seq, utime});
    if (it == index_.end()) return false;
    scheduled_.push_back({it->second, t_recv, flags});
    return true;
  }
  int8_t flags() const { return flags_; }  // the recorded flags of the message being handed
  std::vector<std::vector<uint8_t>> take(const std::string& channel) {
    std::vector<std::vector<uint8_t>> out = std::move(published_[channel]);
    published_.clear();
    return out;
  }

 private:
  VirtualClock& clock_;
  std::unordered_map<Key, const LogEvent*, KeyHash> index_;
  std::vector<std::pair<std::string, Handler>> handlers_;
  struct Scheduled {
    const LogEvent* event;
    double t_recv;
    int8_t flags;
  };
  std::vector<Scheduled> scheduled_;
  int8_t flags_ = 0;
  std::unordered_map<std::string, std::vector<std::vector<uint8_t>>> published_;
};

bool decode_proxy_state(const void* data, int size, dvf_lcm::proxy_state_t* m) {
  return proxy_state_fits(data, size, kMaxTicksPerCycle, kMaxArrivals) && lcm_decode(data, size, m);
}

// A log has no present: a record's stamp is not judged against one (30 years either way).
constexpr double kAnyTime = 1e9;  // [s]

// Counts one verdict of the tag check; true for the first refusal, which the caller names.
bool first_refusal(const AuthResult& r, TagCheck* tags) {
  ++tags->checked;
  return !r.ok && tags->refused++ == 0;
}

}  // namespace

ReplayResult replay_log(const LogReader& log, const DaemonConfig& config, const DeviceModel& device,
                        bool start_from_log, const RoleKeys* keys) {
  const std::string& channel = config.channels.proxy_state;
  // The run: the first proxy state of this layout names it.
  dvf_lcm::proxy_state_t first{};
  long on_channel = 0;
  bool found = false;
  for (const LogEvent& e : log.events()) {
    if (e.channel != channel) continue;
    ++on_channel;
    if (decode_proxy_state(e.data, e.size, &first)) {
      found = true;
      break;
    }
  }
  if (!found) {
    throw std::invalid_argument(
        "no proxy_state_t of layout " + std::to_string(dvf_lcm::proxy_state_t::SCHEMA) + " on " +
        channel + ": nothing to replay" +
        (on_channel > 0 ? " (its " + std::to_string(on_channel) +
                              " messages are of another layout: a log of an older dvf-rtd, "
                              "which this replay cannot feed)"
                        : ""));
  }
  SE3 X_WT0 = start_pose(config);
  if (start_from_log) {
    const double* q = first.quat_WT;
    X_WT0.p = Vec3(first.p_WT[0], first.p_WT[1], first.p_WT[2]);
    X_WT0.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  }
  VirtualClock clock;
  LogBus bus(log, clock);
  // The messages handed are the ones the run took (its record lists only those): each is taken
  // as authentic, a new sender where the run found one; with keys, its tag is checked as well.
  DaemonConfig replayed_config = config;
  replayed_config.security.keys.clear();
  // The stamps are mapped as the run mapped them, whatever the configuration given says.
  replayed_config.clocks.joint_state = static_cast<ClockPolicy>(first.clock_policy[kJointStream]);
  replayed_config.clocks.environment =
      static_cast<ClockPolicy>(first.clock_policy[kEnvironmentStream]);
  const auto policies = stream_policies(config);
  ReplayResult result;
  result.tags_checked = keys != nullptr;
  std::array<std::unique_ptr<StreamAuthenticator>, kStreams> checkers;
  AuthHooks as_recorded;
  for (int i = 0; i < kStreams; ++i) {
    const StreamPolicy& p = policies[i];
    if (keys != nullptr && p.signed_with_keys) {
      checkers[i] = std::make_unique<StreamAuthenticator>(p.role, keys->key, keys->has,
                                                          config.security.window);
    }
    as_recorded[i] = [&bus, &result, &p, checker = checkers[i].get()](const void* data, int size,
                                                                      int64_t wall_us) {
      if (checker != nullptr) {
        const AuthResult v = checker->check(p.channel, data, size, wall_us);
        if (first_refusal(v, &result.tags)) {
          result.tags.first_refused = p.name + " message handed at wall clock " +
                                      std::to_string(wall_us) +
                                      " us: " + auth_refusal_name(v.refusal);
        }
      }
      AuthResult r;
      r.ok = true;
      r.new_sender = (bus.flags() & ArrivalLog::kNewSender) != 0;
      return r;
    };
  }
  DaemonCore daemon(replayed_config, device, bus, clock, first.run_id, X_WT0, as_recorded);
  const RoleKeys none;
  const RoleKeys& k = keys != nullptr ? *keys : none;
  StreamAuthenticator records(Role::kDaemon, k.key, k.has, kAnyTime);

  RecordDiff diff;
  CycleRecord recorded, replayed;
  dvf_lcm::proxy_state_t m{};
  long next_tick = 0;
  for (const LogEvent& e : log.events()) {
    if (e.channel != channel || !decode_proxy_state(e.data, e.size, &m) ||
        m.run_id != first.run_id || !from_lcm(m, &recorded)) {
      continue;
    }
    ++result.recorded_cycles;
    if (result.recorded_cycles == 1) result.signed_run = has_trailer(e.data, e.size);
    if (keys != nullptr) {
      const AuthResult v = records.check(channel, e.data, e.size, m.utime);
      if (first_refusal(v, &result.tags)) {
        result.tags.first_refused = "the record of the cycle at tick " +
                                    std::to_string(recorded.tick) + ": " +
                                    auth_refusal_name(v.refusal);
      }
    }
    if (!result.stopped.empty()) continue;
    const std::string so_far =
        ": replayed the " + std::to_string(result.cycles) + " cycles before it";
    if (recorded.tick != next_tick) {  // a control cycle is missing: its ticks' inputs are unknown
      result.stopped = "the control cycle at tick " + std::to_string(next_tick) +
                       " is not in the log (the next one is at tick " +
                       std::to_string(recorded.tick) + ")" + so_far;
      continue;
    }
    if (recorded.arrivals.lost > 0) {
      result.stopped = "the control cycle at tick " + std::to_string(recorded.tick) + " drained " +
                       std::to_string(recorded.arrivals.lost) +
                       " more messages than its record lists" + so_far;
      continue;
    }
    const ArrivalLog& a = recorded.arrivals;
    clock.set_wall_offset_ns(recorded.wall_offset_ns);
    int j = 0;
    for (int i = 0; i < recorded.num_ticks && result.stopped.empty(); ++i) {
      for (; j < a.n && a.tick[j] == i; ++j) {
        const StreamPolicy& p = policies[a.stream[j] < kStreams ? a.stream[j] : 0];
        if (a.stream[j] < 0 || a.stream[j] >= kStreams ||
            !bus.schedule(p.channel, a.seq[j], a.utime[j], a.t_recv[j], a.flags[j])) {
          result.stopped = p.name + " message seq " + std::to_string(a.seq[j]) + " (utime " +
                           std::to_string(a.utime[j]) + "), drained at tick " +
                           std::to_string(recorded.tick + i) +
                           ", is not in the log (lost before the logger)" + so_far;
          break;
        }
      }
      if (!result.stopped.empty()) break;
      bus.handle(0);
      // A cycle recorded STOPPED began on the daemon's last tick (with the law at the haptic
      // rate, that cycle is published too): the replayed daemon stops on it as well.
      const bool stopping = i == 0 && recorded.safety == static_cast<int8_t>(SafetyState::kStopped);
      daemon.tick(next_tick, recorded.wake[i], recorded.slept[i] != 0, stopping);
      ++next_tick;
      ++result.ticks;
    }
    if (!result.stopped.empty()) continue;
    daemon.publish_pending();
    const auto out = bus.take(channel);
    dvf_lcm::proxy_state_t mine{};
    if (out.size() != 1 || !lcm_decode(out[0].data(), static_cast<int>(out[0].size()), &mine) ||
        !from_lcm(mine, &replayed)) {
      throw std::logic_error("the replayed daemon published " + std::to_string(out.size()) +
                             " proxy states for the cycle at tick " +
                             std::to_string(recorded.tick) + "; expected one");
    }
    diff.add(recorded, replayed);
    ++result.cycles;
  }
  result.max_diff = diff.fields();
  return result;
}

}  // namespace dvf_rt
