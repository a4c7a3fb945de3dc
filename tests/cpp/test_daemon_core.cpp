// The daemon driven tick by tick on the in-process bus in simulated time (DaemonCore on a
// FakeBus and a VirtualClock): every safety transition and stream rule, deterministically, with
// no process or socket. What is checked is what the daemon publishes (status_t, proxy_state_t).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dvf_lcm/command_t.hpp"
#include "dvf_lcm/controller_config_t.hpp"
#include "dvf_lcm/environment_t.hpp"
#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_lcm/lcmt_panda_command.hpp"
#include "dvf_lcm/lcmt_panda_status.hpp"
#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_lcm/status_t.hpp"
#include "dvf_rt/daemon/daemon_core.hpp"
#include "dvf_rt/daemon/fake_bus.hpp"
#include "dvf_rt/daemon/message_auth.hpp"
#include "dvf_rt/daemon/replay.hpp"
#include "dvf_rt/reference/surface.hpp"
#include "dvf_rt/sim/arm_sim.hpp"

using namespace dvf_rt;

namespace {

constexpr int64_t kRun = 1001;

template <typename M>
std::vector<uint8_t> encode(const M& m) {
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

template <typename M>
M decode(const std::vector<uint8_t>& bytes) {
  M m;
  EXPECT_GE(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())), 0);
  return m;
}

// The daemon, the peers it listens to (a device at 1 kHz, a beating sphere at 500 Hz) and what
// it published, on one fake bus.
class Bench {
 public:
  explicit Bench(const DaemonConfig& c = DaemonConfig{}, double w = 20.0,
                 const Vec3& center = Vec3::Zero())
      : config(c),
        device(DeviceModel::from_urdf_file(DVF_TEST_URDF, "base", "stylus")),
        sphere(center, 0.015, 0.005, w) {
    daemon = std::make_unique<DaemonCore>(config, device, bus, clock, kRun, start_pose(config));
  }

  // Signs what the peers send with their roles' keys (a daemon with security.keys).
  void sign_with(const RoleKeys& keys) {
    for (int r = 0; r < kRoles; ++r) {
      signers[r] = std::make_unique<Signer>(static_cast<Role>(r), keys.key[r]);
    }
  }

  // Messages as a peer sends them: stamped with the (virtual) wall clock.
  void send_joint(double q4 = 0.5, int64_t seq = -1, int64_t utime_shift = 0) {
    dvf_lcm::joint_state_t j{};
    j.utime = clock.wall_us() + utime_shift;
    j.seq = seq >= 0 ? seq : joint_seq++;
    j.num_joints = 6;
    j.position = {0.0, 0.7, -1.0, 0.0, q4, 0.0};
    j.velocity.assign(6, 0.0);
    j.valid_mask = 0x3f;
    send(config.channels.joint_state, j);
  }
  // The sphere's state `age` [s] ago, stamped with the instant it was taken.
  void send_environment(double age = 0.0) {
    EnvironmentState s;
    sphere.state(clock.now() - age, &s);
    dvf_lcm::environment_t e{};
    e.utime = clock.wall_us() - std::llround(age * 1e6);
    e.seq = env_seq++;
    e.kind = static_cast<int8_t>(s.kind);
    e.num_params = s.num_params;
    e.params.assign(s.params, s.params + s.num_params);
    e.dparams.assign(s.dparams, s.dparams + s.num_params);
    e.ddparams.assign(s.ddparams, s.ddparams + s.num_params);
    e.sigma = env_sigma;
    e.confidence = env_confidence;
    send(config.channels.environment, e);
  }
  void send_command(int8_t command, int64_t run_id = 0) {
    dvf_lcm::command_t c{};
    c.utime = clock.wall_us();
    c.seq = command_seq++;
    c.command = command;
    c.run_id = run_id;
    send(config.channels.command, c);
  }
  void send_config(double k_p) {
    dvf_lcm::controller_config_t c{};
    const ControllerConfig d;
    c.utime = clock.wall_us();
    c.seq = c.utime;
    c.k_p = k_p;
    c.k_r = d.k_r;
    c.c_r = d.c_r;
    c.c_p = d.c_p;
    c.feedforward = static_cast<int8_t>(d.feedforward);
    c.law = static_cast<int8_t>(d.law);
    c.v_max = d.v_max;
    c.w_max = d.w_max;
    c.a_max = d.a_max;
    c.alpha_max = d.alpha_max;
    c.blend_time = d.blend_time;
    send(config.channels.config, c);
  }
  // The arm's state as its driver publishes it after a period (robot_mode from its reflex).
  // `offset` [rad] is added to its measured joints (a reading the arm's motion did not give).
  void send_arm(const ArmSim& sim, const VecX& offset = VecX::Zero(7)) {
    dvf_lcm::lcmt_panda_status m{};
    m.utime = clock.wall_us();
    m.num_joints = sim.arm().dof();
    const auto values = [](const VecX& v) {
      return std::vector<double>(v.data(), v.data() + v.size());
    };
    m.joint_position = values(sim.measured_position() + offset);
    m.joint_position_desired = values(sim.q_desired());
    m.joint_velocity = values(sim.qd());
    m.joint_velocity_desired = values(sim.qd_desired());
    m.joint_acceleration_desired = values(sim.qdd_desired());
    m.joint_torque = m.joint_torque_desired = values(sim.torque());
    m.joint_torque_external.assign(static_cast<size_t>(m.num_joints), 0.0);
    m.robot_mode = (sim.reflex() & kReflexUserStop) ? dvf_lcm::lcmt_panda_status::kUserStopped
                   : sim.reflex() != kReflexNone    ? dvf_lcm::lcmt_panda_status::kReflex
                                                    : dvf_lcm::lcmt_panda_status::kMove;
    m.robot_utime = std::llround(sim.time() * 1e6);
    m.control_mode = dvf_lcm::lcmt_panda_status::CONTROL_MODE_VELOCITY;
    send(config.channels.arm_status, m);
  }
  void send_other_daemon_status(int64_t run_id) {
    dvf_lcm::status_t s{};
    s.utime = clock.wall_us();
    s.component = "dvf-rtd";
    s.run_id = run_id;
    send(config.channels.status, s);
  }

  // One tick: the peers' messages due now (unless stopped), the bus, the tick, what it published.
  void step(double lateness = 1e-5) {
    const double t = static_cast<double>(k) * daemon->dt();
    clock.set(t);
    if (joints_on) send_joint();
    if (environment_on && k % 2 == 0) send_environment();
    if (before_tick) before_tick(k);
    bus.handle(0);
    daemon->tick(k, lateness, true, false);
    daemon->publish_pending();
    for (const FakeBus::Message& m : bus.published()) {
      if (m.channel == config.channels.status) {
        statuses.push_back(decode<dvf_lcm::status_t>(m.data));
      } else if (m.channel == config.channels.proxy_state) {
        proxies.push_back(decode<dvf_lcm::proxy_state_t>(m.data));
      } else if (m.channel == config.channels.arm_command) {
        arm_commands.push_back(decode<dvf_lcm::lcmt_panda_command>(m.data));
      }
    }
    log.insert(log.end(), bus.published().begin(), bus.published().end());
    bus.clear_published();
    ++k;
  }
  void run_for(double seconds) {
    const long end = k + std::lround(seconds / daemon->dt());
    while (k < end) step();
  }
  void arm_and_settle() {
    run_for(0.05);
    send_command(dvf_lcm::command_t::ARM);
    run_for(0.05);
    ASSERT_EQ(daemon->safety_state(), SafetyState::kArmed) << daemon->safety_reason();
  }
  // The tick a status was sent at (its utime is the virtual wall clock at that tick).
  long tick_of(const dvf_lcm::status_t& s) const {
    const int64_t wall0 = clock.wall_us() - std::llround(clock.now() * 1e6);
    return std::lround(1e-6 * static_cast<double>(s.utime - wall0) / daemon->dt());
  }
  const dvf_lcm::status_t* first_status(const std::string& reason) const {
    for (const auto& s : statuses)
      if (s.reason == reason) return &s;
    return nullptr;
  }
  int64_t channel_count(const dvf_lcm::status_t& s, const std::vector<int64_t>& counts,
                        const std::string& channel) const {
    for (size_t i = 0; i < s.channel.size(); ++i)
      if (s.channel[i] == channel) return counts[i];
    ADD_FAILURE() << "no channel " << channel;
    return -1;
  }

  DaemonConfig config;
  DeviceModel device;
  Sphere sphere;
  FakeBus bus;
  VirtualClock clock{1765000000123456};  // not replay's wall clock: its offset must be recorded
  std::unique_ptr<DaemonCore> daemon;
  long k = 0;
  bool joints_on = true, environment_on = true;
  std::function<void(long)> before_tick;
  int64_t joint_seq = 0, env_seq = 0, command_seq = 0;
  double env_sigma = 0.0;      // [m] the states' own 1-sigma, as a tracker would send it
  int32_t env_confidence = 0;  // their confidence bits (common/confidence.hpp)
  std::vector<dvf_lcm::status_t> statuses;
  std::vector<dvf_lcm::proxy_state_t> proxies;
  std::vector<dvf_lcm::lcmt_panda_command> arm_commands;
  std::vector<FakeBus::Message> log;                    // everything the daemon published, in order
  std::array<std::unique_ptr<Signer>, kRoles> signers;  // none: unsigned
  std::vector<uint8_t> last_sent;                       // the bytes of the last message sent

  // A message's bytes as its role's peer publishes them (signed when sign_with was called).
  template <typename M>
  std::vector<uint8_t> bytes_of(const std::string& channel, const M& m) {
    std::vector<uint8_t> bytes = encode(m);
    const Role role = channel == config.channels.joint_state   ? Role::kDevice
                      : channel == config.channels.environment ? Role::kEnvironment
                                                               : Role::kConsole;
    Signer* signer = signers[static_cast<int>(role)].get();
    if (signer == nullptr) return bytes;
    std::vector<uint8_t> out;
    signer->sign(channel, bytes.data(), static_cast<int>(bytes.size()), clock.wall_us(), &out);
    return out;
  }

 private:
  template <typename M>
  void send(const std::string& channel, const M& m) {
    last_sent = bytes_of(channel, m);
    bus.publish(channel, last_sent.data(), static_cast<int>(last_sent.size()));
  }
};

// A deployment's four role keys (seeded by `salt`, not secret) in a folder of their own, mode
// 0600 as dvf-rt keygen writes them.
RoleKeys write_keys(const std::string& name, int salt = 0) {
  const std::string dir = testing::TempDir() + "/" + name;
  mkdir(dir.c_str(), 0700);
  RoleKeys keys;
  const char* names[kRoles] = {"console", "device", "environment", "daemon"};
  for (int r = 0; r < kRoles; ++r) {
    std::string hex;
    for (int i = 0; i < kKeyBytes; ++i) {
      keys.key[r][i] = static_cast<uint8_t>(37 * r + 11 * i + 5 + salt);
      char two[3];
      std::snprintf(two, sizeof two, "%02x", keys.key[r][i]);
      hex += two;
    }
    keys.has[r] = true;
    const std::string path = dir + "/" + names[r] + ".key";
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs((hex + "\n").c_str(), f);
    std::fclose(f);
    chmod(path.c_str(), 0600);
  }
  return keys;
}

// The bus's whole traffic as a logger records it, each message first passed to `change`.
void write_log(const std::string& path, std::vector<FakeBus::Message> log,
               const std::function<void(FakeBus::Message&)>& change = {}) {
  lcm::LogFile out(path, "w");
  lcm::LogEvent e{};
  for (FakeBus::Message& m : log) {
    if (change) change(m);
    e.timestamp = e.eventnum;
    e.channel = m.channel;
    e.datalen = static_cast<int32_t>(m.data.size());
    e.data = m.data.data();
    out.writeEvent(&e);
    ++e.eventnum;
  }
}

// The bench's run, logged as a logger records it, replays whole: no stop, every cycle compared,
// every field equal.
void expect_replayed_whole(const Bench& b, const DaemonConfig& config, const std::string& name) {
  const std::string path = testing::TempDir() + "/" + name + ".lcm";
  write_log(path, b.log);
  const ReplayResult r = replay_log(LogReader(path), config, b.device, false);
  EXPECT_EQ(r.stopped, "");
  EXPECT_EQ(r.cycles, static_cast<long>(b.proxies.size()));
  for (const auto& [field, d] : r.max_diff) EXPECT_EQ(d, 0.0) << field;
  std::remove(path.c_str());
}

// The shipped Panda with an instrument on its hand, at its ready pose, the law at 1 kHz (as
// dvf-rt up --robot runs it: arm_settings() in dvf_rt/cli/up.py).
const std::vector<double> kPandaReady = {0.0, -M_PI / 4, 0.0,     -3 * M_PI / 4,
                                         0.0, M_PI / 2,  M_PI / 4};
const std::vector<double> kPandaAcceleration = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
const std::vector<double> kPandaJerk = {7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0};

DaemonConfig with_panda(const std::vector<double>& q0 = kPandaReady) {
  DaemonConfig c;
  c.arm.urdf = DVF_TEST_PANDA_URDF;
  c.arm.tool_rpy = Vec3(M_PI, 0.0, 0.0);
  c.arm.acceleration = kPandaAcceleration;
  c.arm.jerk = kPandaJerk;
  c.arm.q0 = q0;
  c.cycle.control_rate = 1000.0;
  return c;
}

// The same arm as its driver's side models it (sim/arm_sim.hpp).
ArmModel panda_model() {
  SE3 X_ET;
  X_ET.R = Vec3(1.0, -1.0, -1.0).asDiagonal();
  const auto map = [](const std::vector<double>& v) {
    return VecX(Eigen::Map<const VecX>(v.data(), 7));
  };
  return ArmModel(DeviceModel::from_urdf_file(DVF_TEST_PANDA_URDF, "panda_link0", "panda_hand_tcp"),
                  X_ET, map(kPandaAcceleration), map(kPandaJerk));
}

// A daemon configuration with security.keys naming a folder of new keys (`keys`: them).
DaemonConfig keyed(const std::string& name, RoleKeys* keys) {
  *keys = write_keys(name);
  DaemonConfig config;
  config.security.keys = testing::TempDir() + "/" + name;
  return config;
}

}  // namespace

TEST(DaemonCore, StartsDisarmedAndArmsOnlyOnRequestOnceBothStreamsAreFresh) {
  Bench b;
  b.environment_on = false;
  b.run_for(0.1);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  b.send_command(dvf_lcm::command_t::ARM);
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  ASSERT_FALSE(b.statuses.empty());
  EXPECT_EQ(b.statuses.back().reason, "no environment state yet");  // refused, and says why
  b.environment_on = true;
  b.run_for(0.1);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);  // fresh streams alone do not arm
  b.send_command(dvf_lcm::command_t::ARM, kRun + 1);            // addressed to another run: refused
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  b.send_command(99);  // no such command: refused
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  b.send_command(dvf_lcm::command_t::ARM, kRun);
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed);
  EXPECT_EQ(b.daemon->counts(kCommandStream).rejected, 2);
  b.send_command(dvf_lcm::command_t::DISARM);
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  EXPECT_EQ(b.statuses.back().reason, "disarm requested");
}

// A stream stops while ARMED (joints or environment, at a seeded instant, 100 trials): HOLD
// within the stale limit plus one tick, the reason said; from there each command within the
// acceleration limits of the last and never faster, at rest by the end; the stream back,
// ARMED again after rearm_after of fresh data.
TEST(DaemonCore, AStoppedStreamGivesHoldInTimeTheCommandRampsToRestAndFreshDataRearms) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> when(0.3, 0.6);
  int passed = 0;
  for (int trial = 0; trial < 100; ++trial) {
    Bench b;
    const bool joints_stop = trial % 2 == 0;
    b.arm_and_settle();
    const double dt = b.daemon->dt(), T = dt * b.daemon->cycle().ticks_per_control();
    const double t_stop = when(rng), t_resume = t_stop + 0.4;
    const ControllerConfig limits = b.config.cycle.controller;
    double t_hold = -1.0, t_rearmed = -1.0;
    bool ok = true;
    size_t seen = b.proxies.size();
    Vec6 V_prev = Vec6::Zero();
    while (b.k * dt < t_resume + 0.3) {
      const double t = b.k * dt;
      (joints_stop ? b.joints_on : b.environment_on) = t < t_stop || t >= t_resume;
      b.step();
      const SafetyState s = b.daemon->safety_state();
      if (t_hold < 0.0 && s == SafetyState::kHold) {
        t_hold = t;
        ok &= std::string(b.daemon->safety_reason()) ==
              (joints_stop ? "joint stream stale" : "environment stale");
      }
      if (t_hold >= 0.0 && t_rearmed < 0.0 && s == SafetyState::kArmed) t_rearmed = t;
      for (; seen < b.proxies.size(); ++seen) {
        const auto& p = b.proxies[seen];
        Vec6 V;
        for (int i = 0; i < 6; ++i) V(i) = p.V_cmd_T[i];
        if (t_hold >= 0.0 && t_rearmed < 0.0 && p.t > t_hold) {
          const Vec6 dV = V - V_prev;
          ok &= dV.head<3>().norm() <= limits.alpha_max * T * (1 + 1e-9);
          ok &= dV.tail<3>().norm() <= limits.a_max * T * (1 + 1e-9);
          ok &= V.norm() <= V_prev.norm() + 1e-15;
          if (p.t > t_resume - 0.01) ok &= V.norm() == 0.0;  // at rest before the stream is back
        }
        V_prev = V;
      }
    }
    // The limit is judged on the newest sample's time: the last one was sent at the tick
    // before t_stop (joints each tick, the environment each second one); mapped from the
    // sender's wall clock (1.7e9 s) onto the run clock, a time is good to its ulp there.
    const double limit =
        joints_stop ? b.config.safety.joint_stale : b.config.safety.environment_stale;
    const double last = joints_stop ? std::ceil(t_stop / dt - 1e-9) * dt - dt
                                    : std::ceil(t_stop / (2 * dt) - 1e-9) * 2 * dt - 2 * dt;
    ok &= t_hold > t_stop && t_hold - last <= limit + dt + 1e-6 && t_hold - last >= limit - 1e-6;
    // the first sample after the gap, then rearm_after of fresh data (a tick either way, as
    // above)
    const double back = joints_stop ? std::ceil(t_resume / dt - 1e-9) * dt
                                    : std::ceil(t_resume / (2 * dt) - 1e-9) * 2 * dt;
    ok &= t_rearmed > t_resume &&
          std::abs(t_rearmed - back - b.config.safety.rearm_after) <= dt + 1e-6;
    if (!ok)
      ADD_FAILURE() << "trial " << trial << ": hold at " << t_hold << ", stop " << t_stop
                    << ", re-armed " << t_rearmed;
    passed += ok;
  }
  EXPECT_EQ(passed, 100);
}

TEST(DaemonCore, NonFiniteSamplesInARowAndAStalledLoopGiveHold) {
  Bench b;
  b.arm_and_settle();
  b.joints_on = false;
  b.before_tick = [&](long) { b.send_joint(NAN); };  // in place of the good ones
  for (int i = 0; i < 2; ++i) b.step();              // two in a row: still ARMED
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed);
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kHold);
  EXPECT_STREQ(b.daemon->safety_reason(), "non-finite inputs in a row");
  EXPECT_EQ(b.daemon->counts(kJointStream).rejected, 3);

  Bench stalled;
  stalled.arm_and_settle();
  stalled.step(0.019);  // late, within the stall limit
  EXPECT_EQ(stalled.daemon->safety_state(), SafetyState::kArmed);
  stalled.step(0.021);  // the host stalled the loop past it
  EXPECT_EQ(stalled.daemon->safety_state(), SafetyState::kHold);
  EXPECT_STREQ(stalled.daemon->safety_reason(), "loop stalled past the stale limit");
}

// The seq gate and the time order of the joint stream: a duplicate, an older sample, and a
// sample newer by seq but older by time are refused and counted; the sample the tick uses is
// the newest; a sender that restarts from 0 is followed again after 50 samples.
TEST(DaemonCore, TheJointStreamTakesTheNewestBySeqAndTimeAndFollowsARestartAfter50) {
  Bench b;
  b.joints_on = false;
  b.run_for(0.01);
  b.send_joint(0.5, 100);
  b.step();
  const int64_t base = b.daemon->counts(kJointStream).rejected;
  b.send_joint(0.5, 101);
  b.send_joint(0.5, 101);          // duplicate
  b.send_joint(0.5, 99);           // older
  b.send_joint(0.5, 102, -20000);  // newer by seq, 20 ms older by time
  b.step();
  EXPECT_EQ(b.daemon->counts(kJointStream).rejected - base, 3);
  b.run_for(0.004);  // complete the control cycle: its record names the samples used
  ASSERT_FALSE(b.proxies.empty());
  const auto& p = b.proxies.back();
  EXPECT_EQ(p.joint_seq[0], 100);
  EXPECT_EQ(p.joint_seq[1], 101);
  // restarted: 49 samples counting from 0 are refused, the 50th is followed
  for (int64_t s = 0; s < 50; ++s) {
    b.send_joint(0.5, s);
    b.step();
    if (s < 49) EXPECT_EQ(b.daemon->counts(kJointStream).rejected - base, 4 + s) << s;
  }
  EXPECT_EQ(b.daemon->counts(kJointStream).rejected - base, 3 + 49);
  b.send_joint(0.5, 50);
  b.step();
  EXPECT_EQ(b.daemon->counts(kJointStream).rejected - base, 3 + 49);
}

// Found by mutation testing (scripts/mutate.py): a joint sample newer by seq must be newer by
// time too, against the newest of its own tick or, first in a tick, the newest taken before.
TEST(DaemonCore, AJointSampleNoNewerByTimeIsRefusedInItsTickOrALaterOne) {
  Bench b;
  b.joints_on = false;
  b.run_for(0.01);
  b.send_joint(0.5, 100);
  b.step();
  const int64_t base = b.daemon->counts(kJointStream).rejected;
  b.send_joint(0.5, 101, -3000);  // a tick later, stamped 2 ms before the one taken
  b.step();
  EXPECT_EQ(b.daemon->counts(kJointStream).rejected - base, 1);
  b.send_joint(0.5, 102);
  b.send_joint(0.5, 103);  // the same stamp as 102's, in the same tick
  b.step();
  EXPECT_EQ(b.daemon->counts(kJointStream).rejected - base, 2);
}

// A burst past a stream's queue (1024 joint samples, perhaps rounded up) within one tick: the
// bus hands over two full batches before the tick drains it; what does not fit is dropped and
// counted, every sample is either.
TEST(DaemonCore, ABurstPastTheQueueIsDroppedAndCounted) {
  Bench b;
  b.joints_on = false;
  b.run_for(0.01);
  const auto before = b.daemon->counts(kJointStream);
  const int batch = 1024;
  b.before_tick = [&b, batch](long) {
    for (int i = 0; i < batch; ++i) b.send_joint(0.5);
    b.bus.handle(0);
    for (int i = 0; i < batch; ++i) b.send_joint(0.5);
  };
  b.step();
  b.before_tick = nullptr;
  const auto after = b.daemon->counts(kJointStream);
  const int64_t received = after.received - before.received;
  const int64_t dropped = after.dropped - before.dropped;
  EXPECT_EQ(b.bus.dropped(), 0);
  EXPECT_GE(received, batch);
  EXPECT_GT(dropped, 0);
  EXPECT_EQ(received + dropped, 2 * batch);
}

// Two controllers must never both drive: another dvf-rtd's status refuses arming, holds an
// armed daemon, and is named in the status; a second of silence later it may arm again. The
// decision is the tick's, and the status says what the tick decided.
TEST(DaemonCore, AnotherDaemonOnTheBusRefusesArmingHoldsAndIsNamed) {
  Bench b;
  b.run_for(0.05);
  b.send_other_daemon_status(555);
  b.send_command(dvf_lcm::command_t::ARM);
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  EXPECT_EQ(b.statuses.back().reason, "another dvf-rtd on this bus");
  EXPECT_NE(b.statuses.back().message.find("another dvf-rtd on this bus: run 555"),
            std::string::npos);
  b.run_for(1.0);  // silent for a second
  b.send_command(dvf_lcm::command_t::ARM);
  b.step();
  ASSERT_EQ(b.daemon->safety_state(), SafetyState::kArmed);
  EXPECT_EQ(b.statuses.back().message.find("another dvf-rtd"), std::string::npos);
  b.send_other_daemon_status(555);
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kHold);
  EXPECT_EQ(b.statuses.back().reason, "another dvf-rtd on this bus");
  // its own status, heard back on the bus, is no other daemon
  b.run_for(1.2);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
}

// safety.environment_stale_action = "freeze": the environment stops while ARMED (at 20 rad/s,
// dft, 3 ms of transport delay) and comes back. One decision on the tick's clock: no cycle's
// reference is frozen before the status says so, and every one from then is, on the sphere
// where the last states' Taylor polynomial put it at the stale limit, still; a fresh state
// makes it live again, said too.
TEST(DaemonCore, AFrozenReferenceIsAnnouncedAtTheTickItFreezes) {
  DaemonConfig config;
  config.safety.environment_stale_action = EnvironmentStaleAction::kFreeze;
  config.cycle.transport_delay = 0.003;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> when(0.3, 0.6);
  for (int trial = 0; trial < 20; ++trial) {
    Bench b(config);
    b.arm_and_settle();
    const double dt = b.daemon->dt(), t_stop = when(rng), t_resume = t_stop + 0.2;
    double t_last_env = 0.0;
    b.before_tick = [&](long k) {
      if (b.environment_on && k % 2 == 0) t_last_env = k * dt;
    };
    while (b.k * dt < t_resume + 0.1) {
      b.environment_on = b.k * dt < t_stop || b.k * dt >= t_resume;
      b.step();
      EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed);
    }
    const auto* frozen = b.first_status("environment stale: reference frozen");
    const auto* live = b.first_status("environment fresh: reference live again");
    ASSERT_TRUE(frozen != nullptr && live != nullptr) << trial;
    const long said = b.tick_of(*frozen), said_live = b.tick_of(*live);
    // the last state sent before the stop, and its sphere at the stale limit: its Taylor
    // polynomial, the third derivative from the change of acceleration since the state before
    EnvironmentState last, before;
    const double t_env = std::floor((t_stop - 1e-9) / (2 * dt)) * 2 * dt;
    b.sphere.state(t_env, &last);
    b.sphere.state(t_env - 2 * dt, &before);
    const double h = config.safety.environment_stale;
    const double jerk = (last.ddparams[3] - before.ddparams[3]) / (2 * dt);
    const double r_frozen =
        last.params[3] + h * (last.dparams[3] + 0.5 * h * (last.ddparams[3] + h * jerk / 3.0));
    // the first tick past it (the mapped t_env is good to its ulp at the wall clock: a tick
    // either way when the limit falls on one)
    EXPECT_NEAR(said, (t_env + h) / dt, 1.0 + 1e-6) << trial;
    EXPECT_GT(said * dt, t_env + h - 1e-6) << trial;
    int frozen_cycles = 0;
    for (const auto& p : b.proxies) {
      const double V = std::hypot(std::hypot(p.V_WD[0], p.V_WD[1], p.V_WD[2]),
                                  std::hypot(p.V_WD[3], p.V_WD[4], p.V_WD[5]));
      const double r = std::hypot(p.p_WD[0], p.p_WD[1], p.p_WD[2]);
      if (p.t < 0.1) continue;  // before the first states: the still placeholder
      const bool in_frozen_span = p.tick >= said && p.tick < said_live;
      EXPECT_EQ(V == 0.0, in_frozen_span) << "trial " << trial << " tick " << p.tick;
      if (in_frozen_span) {
        EXPECT_NEAR(r, r_frozen, 1e-7) << p.tick;  // 0.1 m/s over the ulp of the wall clock
        ++frozen_cycles;
      }
    }
    EXPECT_GT(frozen_cycles, 20);
  }
}

// A tracker's estimate the daemon distrusts (its sigma past safety.environment_sigma, or a bit
// of safety.environment_distrust in its confidence) is taken for no state: valid, so not bad
// input, but the environment goes stale and the stale action (HOLD) follows at the stale limit,
// said as distrust; a trusted state rearms. A bit not distrusted (ectopic) changes nothing.
TEST(DaemonCore, AnEstimateItDistrustsIsTakenForNoStateAndTheEnvironmentGoesStale) {
  const DaemonConfig config;
  const int32_t outliers = 4, ectopic = 8;  // common/confidence.hpp
  ASSERT_TRUE(config.safety.environment_distrust & outliers);
  ASSERT_FALSE(config.safety.environment_distrust & ectopic);
  for (const auto& [sigma, confidence] :
       {std::pair{2.0 * config.safety.environment_sigma, 0}, std::pair{0.0003, outliers}}) {
    Bench b(config);
    b.env_sigma = 0.0003;
    b.arm_and_settle();
    const double dt = b.daemon->dt();
    const long k_distrust = b.k;
    const int64_t rejected = b.daemon->counts(kEnvironmentStream).rejected;
    b.env_sigma = sigma;
    b.env_confidence = confidence;
    b.run_for(0.2);
    EXPECT_EQ(b.daemon->safety_state(), SafetyState::kHold);
    const auto* hold = b.first_status("environment distrusted (its sigma or confidence): stale");
    ASSERT_NE(hold, nullptr) << b.daemon->safety_reason();
    // the last trusted state came at most two ticks before; HOLD one stale limit after it
    const double after = (b.tick_of(*hold) - k_distrust) * dt;
    EXPECT_GE(after, config.safety.environment_stale - 2 * dt);
    EXPECT_LE(after, config.safety.environment_stale + 2 * dt);
    EXPECT_EQ(b.daemon->counts(kEnvironmentStream).rejected - rejected, 100);  // 0.2 s at 500 Hz
    EXPECT_EQ(b.first_status("non-finite inputs in a row"), nullptr);
    b.env_sigma = 0.0003;
    b.env_confidence = ectopic;
    b.run_for(0.3);
    EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
  }
}

// safety.environment_stale_action = "retract": the beating sphere's states stop; at the stale
// limit the reference goes to the frozen sphere grown by retract_standoff, the tool backs off
// to it within the controller's speed and acceleration limits and stays; said each way, and
// replayed bit for bit.
TEST(DaemonCore, ARetractBacksTheToolOffToTheStandOffAndKeepsItThere) {
  DaemonConfig config;
  config.safety.environment_stale_action = EnvironmentStaleAction::kRetract;
  Bench b(config);
  b.arm_and_settle();
  b.run_for(0.3);
  const double dt = b.daemon->dt();
  const long k_stop = b.k;
  b.environment_on = false;
  b.run_for(0.8);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
  const auto* retract = b.first_status("environment stale: retracting to the stand-off");
  ASSERT_NE(retract, nullptr);
  const long said = b.tick_of(*retract);
  EXPECT_NEAR((said - k_stop) * dt, config.safety.environment_stale, 3 * dt);
  const ControllerConfig& c = b.daemon->cycle().controller().config();
  double r_ref = 0.0, v_before = 0.0;
  for (const auto& p : b.proxies) {
    if (p.tick < said) continue;
    const double r = std::hypot(p.p_WD[0], p.p_WD[1], p.p_WD[2]);
    if (r_ref == 0.0) r_ref = r;
    EXPECT_NEAR(r, r_ref, 1e-9) << p.tick;  // the retracted sphere is still
    const double v = std::hypot(p.V_cmd_T[3], p.V_cmd_T[4], p.V_cmd_T[5]);
    EXPECT_LE(v, c.v_max * (1 + 1e-9));
    EXPECT_LE(std::abs(v - v_before), c.a_max * dt * p.num_ticks * (1 + 1e-6) + 1e-12);
    v_before = v;
  }
  // the frozen sphere (its radius within r0 +- dr) grown by the stand-off
  EXPECT_GE(r_ref - config.safety.retract_standoff, 0.015 - 0.005 - 1e-4);
  EXPECT_LE(r_ref - config.safety.retract_standoff, 0.015 + 0.005 + 1e-4);
  // 0.5 s after: at the stand-off (the tool within 0.2 mm of the retracted sphere) and still
  const auto& last = b.proxies.back();
  EXPECT_NEAR(std::hypot(last.p_WT[0], last.p_WT[1], last.p_WT[2]), r_ref, 2e-4);
  EXPECT_LT(std::hypot(last.V_cmd_T[3], last.V_cmd_T[4], last.V_cmd_T[5]), 1e-3);
  b.environment_on = true;
  b.run_for(0.1);
  EXPECT_NE(b.first_status("environment fresh: reference live again"), nullptr);
  expect_replayed_whole(b, config, "daemon_core_retract");
}

TEST(DaemonCore, AConfigurationIsAppliedOrRejectedWholeAndSaidSo) {
  Bench b;
  b.arm_and_settle();
  b.send_config(20.0);
  b.step();

  EXPECT_EQ(b.daemon->cycle().controller().config().k_p, 20.0);
  b.run_for(0.05);  // the next periodic status carries the result
  EXPECT_EQ(b.statuses.back().config_result.rfind("applied seq ", 0), 0u);
  b.send_config(1e6);  // k_p T >= 2: the discrete loop cannot run it
  b.run_for(0.06);
  EXPECT_EQ(b.daemon->cycle().controller().config().k_p, 20.0);
  EXPECT_EQ(b.statuses.back().config_result.rfind("rejected seq ", 0), 0u)
      << b.statuses.back().config_result;
  EXPECT_EQ(b.daemon->counts(kConfigStream).rejected, 1);  // refused by the cycle: counted
  b.send_config(15.0);
  b.clock.set(b.clock.now() + 1e-6);  // a newer one in the same tick supersedes it: counted
  b.send_config(12.0);
  b.step();
  EXPECT_EQ(b.daemon->cycle().controller().config().k_p, 12.0);
  EXPECT_EQ(b.daemon->counts(kConfigStream).rejected, 2);
  EXPECT_EQ(b.daemon->counts(kConfigStream).received, 4);
}

TEST(DaemonCore, TheLastTickStopsItAndSaysSo) {
  Bench b;
  b.arm_and_settle();
  b.clock.set(b.k * b.daemon->dt());
  b.daemon->tick(b.k++, 1e-5, true, true);
  b.daemon->publish_pending();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kStopped);
  const auto last = decode<dvf_lcm::status_t>(b.bus.published().back().data);
  EXPECT_EQ(last.state, dvf_lcm::status_t::STOPPED);
  EXPECT_EQ(last.safety, dvf_lcm::status_t::SAFETY_STOPPED);
  b.send_command(dvf_lcm::command_t::ARM);  // nothing arms a stopped daemon
  b.step();
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kStopped);
}

// A control cycle whose record the publish queue cannot take (its publisher stalled) is
// counted and the status reports it; the records queued before are published in order.
TEST(DaemonCore, ARecordThePublishQueueCannotTakeIsCountedAndReported) {
  Bench b;
  const long cycles = 2000, ratio = b.daemon->cycle().ticks_per_control();
  for (long i = 0; i < cycles * ratio; ++i) {  // no publishing meanwhile
    b.clock.set(b.k * b.daemon->dt());
    b.send_joint();
    b.bus.handle(0);
    b.daemon->tick(b.k++, 1e-5, true, false);
  }
  b.daemon->publish_pending();
  std::vector<int64_t> seqs;
  for (const auto& m : b.bus.published()) {
    if (m.channel == b.config.channels.proxy_state)
      seqs.push_back(decode<dvf_lcm::proxy_state_t>(m.data).seq);
  }
  ASSERT_FALSE(seqs.empty());
  const long held = static_cast<long>(seqs.size());
  EXPECT_LT(held, cycles);
  for (long i = 0; i < held; ++i) EXPECT_EQ(seqs[i], i);
  b.bus.clear_published();
  b.run_for(0.06);  // the next status
  EXPECT_EQ(b.statuses.back().proxy_states_dropped, cycles - held);
}

// Every message drained is accounted for: a message on a stream whose verification refuses it
// is dropped at the receive side (counted), never drained; a full queue drops the newest.
TEST(DaemonCore, JunkThatDoesNotDecodeIsDroppedAndCounted) {
  Bench b;
  b.run_for(0.01);
  const StreamCounts before = b.daemon->counts(kJointStream);
  EXPECT_EQ(before.received, 10);
  EXPECT_EQ(before.dropped, 0);
  uint8_t junk[40] = {};
  b.bus.publish(b.config.channels.joint_state, junk, sizeof junk);
  b.step();
  EXPECT_EQ(b.daemon->counts(kJointStream).dropped, 1);  // did not decode
  EXPECT_EQ(b.daemon->counts(kJointStream).received, 11);
}

// With keys, the daemon acts only on fresh messages signed by the key of the stream's role:
// every other kind is refused before it is decoded and counted by its reason, in the status
// too; a signed DISARM is obeyed; its own outputs are signed with the daemon's key.
TEST(DaemonCore, WithKeysOnlyFreshMessagesSignedByTheirRoleAreTakenAndEachRefusalIsCounted) {
  RoleKeys keys;
  const DaemonConfig config = keyed("keys_refusals", &keys);
  Bench b(config);
  ASSERT_TRUE(b.daemon->authenticated());
  b.sign_with(keys);
  b.arm_and_settle();
  const auto refused = [&](AuthRefusal r) {
    return b.daemon->counts(kCommandStream).refused[static_cast<int>(r)];
  };
  dvf_lcm::command_t disarm{};
  disarm.command = dvf_lcm::command_t::DISARM;
  auto send_raw = [&](const std::vector<uint8_t>& bytes) {
    b.bus.publish(b.config.channels.command, bytes.data(), static_cast<int>(bytes.size()));
    b.step();
  };
  auto signed_by = [&](Role role, const Key& key, int64_t stamp_us) {
    Signer signer(role, key);
    std::vector<uint8_t> out;
    const auto bytes = encode(disarm);
    signer.sign(b.config.channels.command, bytes.data(), static_cast<int>(bytes.size()), stamp_us,
                &out);
    return out;
  };
  send_raw(encode(disarm));  // unsigned
  EXPECT_EQ(refused(AuthRefusal::kUnsigned), 1);
  Key wrong = keys.key[0];
  wrong[3] ^= 1;
  send_raw(signed_by(Role::kConsole, wrong, b.clock.wall_us()));
  EXPECT_EQ(refused(AuthRefusal::kBadTag), 1);
  send_raw(signed_by(Role::kEnvironment, keys.key[2], b.clock.wall_us()));  // not its role
  EXPECT_EQ(refused(AuthRefusal::kWrongRole), 1);
  auto flipped = signed_by(Role::kConsole, keys.key[0], b.clock.wall_us());
  flipped[flipped.size() - 7] ^= 0x40;  // one bit of the tag
  send_raw(flipped);
  EXPECT_EQ(refused(AuthRefusal::kBadTag), 2);
  send_raw(signed_by(Role::kConsole, keys.key[0], b.clock.wall_us() - 2000000));  // 2 s old
  EXPECT_EQ(refused(AuthRefusal::kStale), 1);
  b.send_command(dvf_lcm::command_t::ARM);  // genuine (armed already: no change) ...
  const auto captured = b.last_sent;
  b.step();
  send_raw(captured);  // ... and re-sent at once
  b.run_for(0.5);
  send_raw(captured);  // and half a second later
  EXPECT_EQ(refused(AuthRefusal::kReplayed), 2);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << "acted on a refused message";
  b.send_command(dvf_lcm::command_t::DISARM);  // genuine: obeyed
  b.run_for(0.01);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  b.run_for(0.1);
  const dvf_lcm::status_t& s = b.statuses.back();
  EXPECT_EQ(s.authenticated, 1);
  ASSERT_EQ(s.num_auth_reasons, kAuthRefusals);
  const int command = static_cast<int>(kCommandStream);
  EXPECT_EQ(s.auth_refused[command], (std::vector<int64_t>{1, 2, 1, 1, 2}));
  EXPECT_EQ(s.dropped[command], 7);
  EXPECT_EQ(s.message.find("open bus"), std::string::npos);
  // its outputs verify under the daemon's key (and not under another's)
  StreamAuthenticator daemon_key(Role::kDaemon, keys.key, keys.has, 1e6);
  StreamAuthenticator console_key(Role::kConsole, keys.key, keys.has, 1e6);
  int verified = 0;
  for (const FakeBus::Message& m : b.log) {
    if (m.channel != config.channels.status && m.channel != config.channels.proxy_state) continue;
    const int size = static_cast<int>(m.data.size());
    verified += daemon_key.check(m.channel, m.data.data(), size, b.clock.wall_us()).ok;
    EXPECT_FALSE(console_key.check(m.channel, m.data.data(), size, b.clock.wall_us()).ok);
  }
  EXPECT_GT(verified, 100);
}

// A signed sender that restarts (a new epoch, seq from 0) is followed at once; copies of its
// old messages, however many, are refused and cannot make the seq gate resynchronise.
TEST(DaemonCore, ARestartedSignedSenderIsFollowedAtOnceAndCopiesCannotResyncTheGate) {
  RoleKeys keys;
  const DaemonConfig config = keyed("keys_restart", &keys);
  Bench b(config);
  b.sign_with(keys);
  b.arm_and_settle();
  std::vector<std::vector<uint8_t>> captured;  // the device's samples so far, as logged
  for (const FakeBus::Message& m : b.log) {
    if (m.channel == config.channels.joint_state) captured.push_back(m.data);
  }
  ASSERT_GE(captured.size(), 60u);
  b.joints_on = false;
  const auto replayed = [&] {
    return b.daemon->counts(kJointStream).refused[static_cast<int>(AuthRefusal::kReplayed)];
  };
  const int64_t before = replayed();
  for (int i = 0; i < 60; ++i) {  // old samples, seq increasing, each already taken
    const auto& m = captured[static_cast<size_t>(i)];
    b.bus.publish(b.config.channels.joint_state, m.data(), static_cast<int>(m.size()));
  }
  b.step();
  EXPECT_EQ(replayed() - before, 60);
  b.signers[static_cast<int>(Role::kDevice)] =
      std::make_unique<Signer>(Role::kDevice, keys.key[static_cast<int>(Role::kDevice)]);
  b.joint_seq = 0;
  b.joints_on = true;
  const long restart = b.k;
  b.run_for(0.02);
  int checked = 0;
  for (const auto& p : b.proxies) {
    for (int i = 0; i < p.num_ticks; ++i) {
      if (p.tick + i < restart) continue;
      EXPECT_EQ(p.joint_seq[i], p.tick + i - restart) << "tick " << p.tick + i;
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed);
}

// A signed run replays bit for bit without its keys: the record says which messages the run
// took and which began a new sender.
TEST(DaemonCore, ASignedRunReplaysBitForBitWithoutItsKeys) {
  RoleKeys keys;
  const DaemonConfig config = keyed("keys_replay", &keys);
  Bench b(config);
  b.sign_with(keys);
  b.before_tick = [&](long k) {
    if (k == 400) {  // the device restarts
      b.signers[1] = std::make_unique<Signer>(Role::kDevice, keys.key[1]);
      b.joint_seq = 0;
    }
    if (k == 600) {  // an unsigned sample and a copy
      dvf_lcm::joint_state_t j{};
      const auto bytes = encode(j);
      b.bus.publish(b.config.channels.joint_state, bytes.data(), static_cast<int>(bytes.size()));
      b.bus.publish(b.config.channels.joint_state, b.last_sent.data(),
                    static_cast<int>(b.last_sent.size()));
    }
  };
  b.arm_and_settle();
  b.run_for(1.0);
  const std::string path = testing::TempDir() + "/daemon_core_signed.lcm";
  write_log(path, b.log);
  int new_senders = 0;
  for (const auto& p : b.proxies) {
    for (int8_t f : p.arrival_flags) new_senders += f & 1;
  }
  EXPECT_EQ(new_senders, 4);  // each role's first message, and the device's restart
  const ReplayResult r = replay_log(LogReader(path), config, b.device, false);
  EXPECT_EQ(r.stopped, "");
  EXPECT_EQ(r.cycles, static_cast<long>(b.proxies.size()));
  for (const auto& [field, d] : r.max_diff) EXPECT_EQ(d, 0.0) << field;
  EXPECT_TRUE(r.signed_run);
  EXPECT_FALSE(r.tags_checked);
  // With the keys every tag is checked: each input the run took (its records list them) and
  // each record; none refused.
  long taken = 0;
  for (const auto& p : b.proxies) taken += p.num_arrivals;
  const ReplayResult with_keys = replay_log(LogReader(path), config, b.device, false, &keys);
  ASSERT_TRUE(with_keys.tags_checked);
  EXPECT_EQ(with_keys.tags.checked, taken + static_cast<long>(b.proxies.size()));
  EXPECT_EQ(with_keys.tags.refused, 0) << with_keys.tags.first_refused;
  for (const auto& [field, d] : with_keys.max_diff) EXPECT_EQ(d, 0.0) << field;
  // Another deployment's keys refuse every one; one flipped tag byte in a record, that one.
  const RoleKeys others = write_keys("keys_replay_other", 1);
  const ReplayResult foreign = replay_log(LogReader(path), config, b.device, false, &others);
  EXPECT_EQ(foreign.tags.refused, foreign.tags.checked);
  EXPECT_EQ(foreign.tags.checked, with_keys.tags.checked);
  int record = 0;
  write_log(path, b.log, [&](FakeBus::Message& m) {
    if (m.channel == config.channels.proxy_state && record++ == 100) m.data.back() ^= 1;
  });
  const ReplayResult forged = replay_log(LogReader(path), config, b.device, false, &keys);
  EXPECT_EQ(forged.tags.refused, 1);
  const std::string expected =
      "the record of the cycle at tick " + std::to_string(b.proxies[100].tick) + ": bad tag";
  EXPECT_EQ(forged.tags.first_refused, expected);
  for (const auto& [field, d] : forged.max_diff) EXPECT_EQ(d, 0.0) << field;  // the tag only
  const ReplayResult unsigned_run = [&] {
    Bench open;
    open.arm_and_settle();
    open.run_for(0.2);
    write_log(path, open.log);
    return replay_log(LogReader(path), DaemonConfig{}, open.device, false, &keys);
  }();
  EXPECT_FALSE(unsigned_run.signed_run);
  EXPECT_EQ(unsigned_run.tags.refused, unsigned_run.tags.checked);
  EXPECT_EQ(unsigned_run.tags.first_refused.substr(unsigned_run.tags.first_refused.size() - 8),
            "unsigned");
  std::remove(path.c_str());
}

// With safety.enable_timeout the console's enabling device must be held: ENABLE (console
// role) arms and keeps it ARMED, its silence gives HOLD with the reason, ENABLE again re-arms;
// the commands are in the record, so the replay reproduces all of it.
TEST(DaemonCore, TheEnablingDeviceKeepsItArmedOnlyWhileHeldAndReplayFollowsIt) {
  DaemonConfig config;
  config.safety.enable_timeout = 0.1;
  Bench b(config);
  bool held = false;
  b.before_tick = [&](long k) {
    if (held && k % 20 == 0) b.send_command(dvf_lcm::command_t::ENABLE);
  };
  b.run_for(0.05);
  b.send_command(dvf_lcm::command_t::ARM);
  b.run_for(0.05);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kDisarmed);
  EXPECT_STREQ(b.daemon->safety_reason(), "enabling device released");
  held = true;
  b.run_for(0.05);
  b.send_command(dvf_lcm::command_t::ARM);
  b.run_for(0.5);
  ASSERT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
  held = false;
  const long released = b.k;
  b.run_for(0.3);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kHold);
  const auto hold = std::find_if(b.statuses.begin(), b.statuses.end(), [](const auto& s) {
    return s.safety == dvf_lcm::status_t::SAFETY_HOLD;
  });
  ASSERT_NE(hold, b.statuses.end());
  EXPECT_EQ(hold->reason, "enabling device released");
  // the last ENABLE was sent at most 20 ticks before the release; HOLD by timeout + one tick
  const double after = (b.tick_of(*hold) - released) * b.daemon->dt();
  EXPECT_LE(after, config.safety.enable_timeout + b.daemon->dt() + 1e-9);
  EXPECT_GE(after, config.safety.enable_timeout - 0.02 - 1e-9);
  held = true;
  b.run_for(0.3);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
  expect_replayed_whole(b, config, "daemon_core_enable");
}

// A stamp that is an acquisition time, 3 ms before the message arrives: by the clock policy
// "wall" the state is as old as it is; by "send-time" (the smallest delay seen taken as
// transport) it looks fresh, which would hide an imaging pipeline's latency.
TEST(DaemonCore, TheClockPolicyWallKeepsAnAcquisitionStampsAgeAndSendTimeAbsorbsIt) {
  for (const ClockPolicy policy : {ClockPolicy::kWall, ClockPolicy::kSendTime}) {
    DaemonConfig config;
    config.clocks.environment = policy;
    Bench b(config);
    b.environment_on = false;
    b.before_tick = [&](long k) {
      if (k % 2 == 0) b.send_environment(0.003);
    };
    b.run_for(0.1);
    ASSERT_FALSE(b.proxies.empty());
    const auto& p = b.proxies.back();
    for (int i = 0; i < p.num_ticks; ++i) {
      const double t = p.t + i * b.daemon->dt();  // the tick
      const double newest = t - std::fmod(static_cast<double>(p.tick + i), 2.0) * 1e-3;
      const double expected = policy == ClockPolicy::kWall ? newest - 0.003 : newest;
      // (send-time maps through a wall clock of 1.8e9 s: to its doubles' 0.24 us)
      const double tol = policy == ClockPolicy::kWall ? 1e-9 : 1e-6;
      EXPECT_NEAR(p.t_env[i], expected, tol) << clock_policy_name(policy) << " tick " << i;
    }
  }
  ClockPolicy parsed;
  for (const ClockPolicy policy :
       {ClockPolicy::kWall, ClockPolicy::kSendTime, ClockPolicy::kArrival}) {
    ASSERT_TRUE(parse_clock_policy(clock_policy_name(policy), &parsed));
    EXPECT_EQ(parsed, policy);
  }
  EXPECT_FALSE(parse_clock_policy("host", &parsed));
}

// Replay is the daemon's own code on a log of this run: bit for bit, every cycle compared; and
// the comparison can fail: one logged joint sample changed after the run is found.
TEST(DaemonCore, ReplayOfItsLogReproducesEveryCycleBitForBitAndFindsAChangedSample) {
  DaemonConfig config;
  config.clocks.joint_state = ClockPolicy::kWall;  // and the environment by its send time
  config.safety.environment_stale_action = EnvironmentStaleAction::kFreeze;
  config.cycle.transport_delay = 0.003;
  Bench b(config);
  b.before_tick = [&](long k) {
    if (k == 300) b.environment_on = false;  // frozen, then live again
    if (k == 450) b.environment_on = true;
    if (k == 700) b.joints_on = false;  // HOLD, then re-armed
    if (k == 760) b.joints_on = true;
    if (k == 1000) b.send_joint(NAN);
    if (k == 1200) b.send_other_daemon_status(77);
  };
  b.arm_and_settle();
  b.run_for(2.5);
  // The bus's whole traffic as a logger records it: the peers' messages and the daemon's.
  const std::string path = testing::TempDir() + "/daemon_core_replay.lcm";
  auto write = [&](const std::function<void(FakeBus::Message&)>& change) {
    write_log(path, b.log, change);
  };
  write([](FakeBus::Message&) {});
  ReplayResult r = replay_log(LogReader(path), config, b.device, false);
  EXPECT_EQ(r.stopped, "");
  EXPECT_EQ(r.recorded_cycles, static_cast<long>(b.proxies.size()));
  EXPECT_EQ(r.cycles, r.recorded_cycles);
  EXPECT_GT(r.cycles, 500);
  for (const auto& [field, d] : r.max_diff) EXPECT_EQ(d, 0.0) << field;
  // ten joint samples' positions moved by 1e-9 rad after the run (the estimator takes every
  // fifth: 200 Hz)
  int changed = 0;
  write([&](FakeBus::Message& m) {
    if (m.channel != config.channels.joint_state) return;
    auto j = decode<dvf_lcm::joint_state_t>(m.data);
    if (j.seq < 900 || j.seq >= 910) return;
    j.position[1] += 1e-9;
    m.data = encode(j);
    ++changed;
  });
  ASSERT_EQ(changed, 10);
  r = replay_log(LogReader(path), config, b.device, false);
  double worst = 0.0;
  for (const auto& [field, d] : r.max_diff) worst = std::max(worst, d);
  EXPECT_GT(worst, 0.0);
  std::remove(path.c_str());
}

// The daemon driving the simulated Panda in lockstep, as dvf-rt robot does: each tick the
// command of the tick before steps the arm, and its state is sent with `offset` [rad] added to
// its measured joints (a reading its motion did not give); the beating sphere 2 mm below the
// instrument's tip.
struct PandaBench {
  ArmModel arm = panda_model();
  VecX q0;
  ArmSim sim;
  VecX offset = VecX::Zero(7);
  Bench b;
  size_t taken = 0;

  // The daemon and the arm start at `q_start`, the sphere 2 mm under the tool; a workspace
  // box half that wide about the tool's start shifted by `workspace_shift` [m] when
  // `workspace_half` [m] is not zero.
  explicit PandaBench(const std::vector<double>& q_start = kPandaReady,
                      const Vec3& workspace_half = Vec3::Zero(),
                      const Vec3& workspace_shift = Vec3::Zero())
      : q0(Eigen::Map<const VecX>(q_start.data(), 7)),
        sim(arm, ArmServoConfig{}, q0),
        b(config(q_start, workspace_half, workspace_shift), 5.0, sphere_center()) {
    b.before_tick = [this](long) {
      if (taken < b.arm_commands.size()) {
        const dvf_lcm::lcmt_panda_command& m = b.arm_commands[taken++];
        const VecX qd = Eigen::Map<const VecX>(m.joint_velocity.data(), m.num_joint_velocity);
        sim.step(&qd);
      }
      b.send_arm(sim, offset);
    };
  }
  SE3 start_pose() const {
    DeviceDataPtr data = make_device_data(arm.chain());
    return arm_tool_pose(arm, *data, q0);
  }
  // Its normal under the tool 0.29 rad off the tool's axis, toward the tool's x.
  Vec3 sphere_center() const {
    const SE3 X_WT = start_pose();
    return X_WT.p - 0.017 * (X_WT.R * Vec3(0.3, 0.0, 1.0)).normalized();
  }
  DaemonConfig config(const std::vector<double>& q_start, const Vec3& half,
                      const Vec3& shift) const {
    DaemonConfig c = with_panda(q_start);
    if (half.isZero()) return c;
    const Vec3 lo = start_pose().p + shift - half, hi = start_pose().p + shift + half;
    c.arm.workspace = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
    return c;
  }
  // Armed and settled, the arm reports a false reading for 50 ms (`falsify` sets `offset`
  // each tick), then its true state: HOLD with `reason` the tick after the first false state,
  // ARMED again after, no reflex.
  void expect_hold_for_a_false_reading(const std::function<void()>& falsify,
                                       const std::string& reason) {
    b.arm_and_settle();
    b.run_for(0.5);
    ASSERT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
    const long k0 = b.k;
    b.before_tick = [this, k0, falsify, inner = b.before_tick](long k) {
      if (k < k0 + 50) {
        falsify();
      } else {
        offset.setZero();
      }
      inner(k);
    };
    b.run_for(0.05);
    EXPECT_EQ(b.daemon->safety_state(), SafetyState::kHold);
    const dvf_lcm::status_t* held = b.first_status(reason);
    ASSERT_NE(held, nullptr) << reason;
    EXPECT_LE(b.tick_of(*held), k0 + 2);
    b.run_for(0.5);
    EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
    EXPECT_EQ(sim.reflex(), kReflexNone);
  }
};

TEST(DaemonCore, WhileTheArmsDriverHasItStoppedItsCommandsRestAndItsRecoveryKeepsTheLimits) {
  PandaBench p;
  Bench& b = p.b;
  ArmSim& sim = p.sim;
  const ArmLimits& L = p.arm.limits();
  b.arm_and_settle();
  // Its user stop pressed twice while it moves: for 30 ms (released while a stop ramp would
  // still run), then for 0.3 s. The driver ignores the commands meanwhile and its recovery
  // starts from rest, so each command from the tick the daemon hears of the stop must keep
  // the limits from rest (|qd| <= min(A dt, J dt^2)); HOLD meanwhile, ARMED again after.
  const double dt = b.daemon->dt();
  for (const double stop : {0.03, 0.3}) {
    b.run_for(0.5);
    ASSERT_EQ(sim.reflex(), kReflexNone);
    ASSERT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
    sim.stop_by_user();
    const size_t from = b.arm_commands.size();
    b.run_for(stop);
    EXPECT_EQ(b.daemon->safety_state(), SafetyState::kHold);
    EXPECT_EQ(b.daemon->safety_reason(), "arm stopped by its driver (reflex or user stop)");
    for (size_t i = from; i < b.arm_commands.size(); ++i) {
      for (int j = 0; j < 7; ++j) {
        const double bound = std::min(L.acceleration[j] * dt, L.jerk[j] * dt * dt);
        ASSERT_LE(std::abs(b.arm_commands[i].joint_velocity[j]), bound * (1 + 1e-9))
            << stop << " s stop, its tick " << i - from << ", joint " << j;
      }
    }
    sim.recover();
    b.run_for(0.5);
    EXPECT_EQ(sim.reflex(), kReflexNone) << "after the " << stop << " s stop";
    EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
  }
}

TEST(DaemonCore, AtASingularPoseTheTwistAlongTheLostDirectionIsScaledToZeroAndSaid) {
  // Shoulder and wrist straight (q2 = q5 = 0) with the elbow at -0.467 rad: the tool's body
  // Jacobian loses a direction (its least singular value, by Eigen's SVD here, under 1e-6).
  const std::vector<double> singular = {0.0, 0.0, 0.0, -0.467, 0.0, M_PI / 2, M_PI / 4};
  PandaBench p(singular);
  Bench& b = p.b;
  DeviceDataPtr data = make_device_data(p.arm.chain());
  Mat6X J(6, 7);
  arm_tool_jacobian(p.arm, *data, p.q0, &J);
  ASSERT_LT(Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues()[5], 1e-6);
  b.arm_and_settle();
  b.run_for(3.0);
  // The lost direction is mostly a translation across the tool's axis, and the sphere's
  // normal (along which it beats, 5 mm at 5 rad/s) has a share along it. The fixture's twist
  // is scaled to zero while the arm has lost it, flagged in the cycle and said in the status.
  // The null-space motion cannot take the arm off this pose by itself (its least singular
  // value stays near the solve's threshold), so the tool follows the beat only where it
  // can: its error stays within the beat and the start's 2 mm, never running away. Every
  // command keeps the four limits (the simulated driver's reflexes), every output is finite,
  // and the daemon stays ARMED.
  long singular_cycles = 0;
  double e_late = 0.0;
  for (size_t i = 0; i < b.proxies.size(); ++i) {
    const auto& m = b.proxies[i];
    ASSERT_TRUE(std::isfinite(m.e_p)) << "cycle " << i;
    for (int j = 0; j < 6; ++j) ASSERT_TRUE(std::isfinite(m.V_cmd_T[j])) << "cycle " << i;
    singular_cycles += (m.status & kArmSingular) != 0;
    if (i + 1000 >= b.proxies.size()) e_late = std::max(e_late, m.e_p);
  }
  std::printf("singular pose: %ld of %zu cycles singular; e_p over the last second <= %.2f mm\n",
              singular_cycles, b.proxies.size(), e_late * 1e3);
  EXPECT_GT(singular_cycles, 100);
  EXPECT_LT(e_late, 0.005 + 0.002 + 0.001);  // [m] over the last second
  bool said = false;
  for (const auto& s : b.statuses) {
    EXPECT_NE(s.safety, dvf_lcm::status_t::SAFETY_HOLD) << s.reason;
    said = said || s.message.find("arm at a singular pose") != std::string::npos;
  }
  EXPECT_TRUE(said);
  EXPECT_EQ(p.sim.reflex(), kReflexNone);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
}

TEST(DaemonCore, TheMeasuredToolOutsideItsWorkspaceGivesHold) {
  // The box is 4 mm wide across the sphere's normal (y) about the tool's start. For 50 ms the
  // arm reports joint 1 9 mrad on: its tool 2.8 mm to the side, outside; then its true state.
  PandaBench p(kPandaReady, Vec3(0.05, 0.002, 0.05));
  p.expect_hold_for_a_false_reading([&p] { p.offset[0] = 0.009; },
                                    "arm's tool outside its workspace (measured)");
}

TEST(DaemonCore, TheFixtureDrivingTheToolIntoAFaceStopsItBeforeTheFaceWithoutHold) {
  // The box's face across the sphere's normal 1 mm from the tool's start toward the sphere,
  // which beats 5 mm at 5 rad/s: for part of each beat the fixture drives the tool into the
  // face. The twist is scaled to stop it before the face (WORKSPACE in the cycles, said in the
  // status), so the measured tool never leaves the box: no HOLD, no reflex, every command
  // within the four limits. Without the scaling this run is HOLD "outside its workspace".
  PandaBench probe;
  const Vec3 n = (probe.sphere_center() - probe.start_pose().p).normalized();
  int axis = 0;
  n.cwiseAbs().maxCoeff(&axis);
  const double side = n(axis) > 0.0 ? 1.0 : -1.0;
  Vec3 shift = Vec3::Zero();
  shift(axis) = side * (0.001 - 0.05);
  PandaBench p(kPandaReady, Vec3::Constant(0.05), shift);
  Bench& b = p.b;
  const double face = p.start_pose().p(axis) + side * 0.001;
  b.arm_and_settle();
  b.run_for(3.0);
  long scaled = 0;
  double nearest = 1.0;  // [m] the measured tool's least distance inside the face
  for (const auto& m : b.proxies) {
    ASSERT_TRUE(std::isfinite(m.e_p));
    scaled += (m.status & kWorkspace) != 0;
    nearest = std::min(nearest, side * (face - m.p_WT[axis]));
  }
  std::printf("workspace face: %ld of %zu cycles scaled; the tool at least %.3f mm inside\n",
              scaled, b.proxies.size(), nearest * 1e3);
  EXPECT_GT(scaled, 200);
  EXPECT_GT(nearest, 0.0);
  EXPECT_LT(nearest, 0.5e-3 + 0.2e-3);  // it came to the margin (0.5 mm), not short of it
  bool said = false;
  for (const auto& s : b.statuses) {
    ASSERT_NE(s.safety, dvf_lcm::status_t::SAFETY_HOLD) << s.reason;
    said = said || s.message.find("at its workspace's face") != std::string::npos;
  }
  EXPECT_TRUE(said);
  EXPECT_EQ(p.sim.reflex(), kReflexNone);
  EXPECT_EQ(b.daemon->safety_state(), SafetyState::kArmed) << b.daemon->safety_reason();
}

TEST(DaemonCore, AWorkspaceThatIsNotABoxIsRefusedNamingTheKey) {
  // Not six values, a lower bound over its upper one, and a box 1 mm wide with a margin of
  // 0.5 mm (nothing left inside it): each refused, naming its key.
  struct Case {
    std::vector<double> box;
    double margin;
    const char* key;
  };
  for (const Case& bad :
       {Case{{0.0, 0.0, 0.0}, 0.5e-3, "arm.workspace:"},
        Case{{0.0, 0.0, 0.0, 1.0, -1.0, 1.0}, 0.5e-3, "arm.workspace:"},
        Case{{0.0, 0.0, 0.0, 1.0, 0.001, 1.0}, 0.5e-3, "arm.workspace_margin:"}}) {
    DaemonConfig c = with_panda();
    c.arm.workspace = bad.box;
    c.cycle.workspace.margin = bad.margin;
    const DeviceModel device = DeviceModel::from_urdf_file(DVF_TEST_URDF, "base", "stylus");
    FakeBus bus;
    VirtualClock clock{1765000000123456};
    try {
      DaemonCore daemon(c, device, bus, clock, kRun, start_pose(c));
      ADD_FAILURE() << "accepted a workspace of " << bad.box.size() << " values";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).find(bad.key), 0u) << e.what();
    }
  }
}

TEST(DaemonCore, AMeasuredJointPastItsLimitGivesHold) {
  // For 50 ms the arm reports joint 4 1 mrad past its upper limit, then its true state again.
  PandaBench p;
  const double upper = p.arm.limits().upper[3];
  p.expect_hold_for_a_false_reading(
      [&p, upper] { p.offset[3] = upper + 0.001 - p.sim.measured_position()[3]; },
      "arm past a joint's position limit (measured)");
}
