// The input arbiter on its own: one message's bytes in, one tick's inputs out. The rules of the
// streams the daemon's own tests reach only through the whole cycle (the arm's state, another
// daemon's status, an estimate's bounds), each checked at its edge.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "dvf_lcm/environment_t.hpp"
#include "dvf_lcm/lcmt_panda_status.hpp"
#include "dvf_lcm/status_t.hpp"
#include "dvf_rt/daemon/config.hpp"
#include "dvf_rt/daemon/input_arbiter.hpp"

using namespace dvf_rt;

namespace {

constexpr int kDeviceDof = 6;
constexpr int kArmDof = 7;
constexpr int64_t kOurRun = 1001;
using Panda = dvf_lcm::lcmt_panda_status;

template <typename M>
std::vector<uint8_t> encode(const M& m) {
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

Panda arm_state(int64_t utime, int joints, int8_t mode = Panda::kMove) {
  Panda m{};
  m.utime = utime;
  m.num_joints = joints;
  for (int i = 0; i < joints; ++i) m.joint_position.push_back(0.1 * (i + 1));
  const std::vector<double> zeros(static_cast<size_t>(joints), 0.0);
  m.joint_position_desired = m.joint_velocity = m.joint_velocity_desired = zeros;
  m.joint_acceleration_desired = m.joint_torque = m.joint_torque_desired = zeros;
  m.joint_torque_external = zeros;
  m.robot_mode = mode;
  return m;
}

// The arbiter with the daemon's default table, an arm of `arm_dof` joints.
struct Arbiter {
  explicit Arbiter(int arm_dof = kArmDof, std::array<StreamPolicy, kStreams> p = defaults())
      : a(p, kDeviceDof, kOurRun, arm_dof) {}
  static std::array<StreamPolicy, kStreams> defaults() { return stream_policies(DaemonConfig{}); }
  template <typename M>
  void receive(Stream s, const M& m, double t_recv) {
    const std::vector<uint8_t> bytes = encode(m);
    a.receive(s, bytes.data(), static_cast<int>(bytes.size()), t_recv, 0);
  }
  const TickInputs& drain(double t) {
    log.clear();
    return a.drain(t, 0, 0, &log);
  }
  InputArbiter a;
  ArrivalLog log;
};

dvf_lcm::status_t status_of(const std::string& component, int64_t run_id) {
  dvf_lcm::status_t s{};
  s.utime = 5;
  s.seq = 1;
  s.component = component;
  s.run_id = run_id;
  return s;
}

dvf_lcm::environment_t sphere(int64_t seq, double r, double sigma) {
  dvf_lcm::environment_t e{};
  e.utime = 1000 * seq;
  e.seq = seq;
  e.kind = dvf_lcm::environment_t::SPHERE;
  e.num_params = 4;
  e.params = {0.0, 0.0, 0.1, r};
  e.dparams = e.ddparams = {0.0, 0.0, 0.0, 0.0};
  e.sigma = sigma;
  return e;
}

}  // namespace

TEST(InputArbiter, AnArmStateIsTakenWithEveryJointAndNoneBeyond) {
  Arbiter b;
  b.receive(kArmStream, arm_state(100, kArmDof), 0.25);
  const TickInputs& in = b.drain(0.25);
  ASSERT_NE(in.arm_state, nullptr);
  EXPECT_EQ(in.arm_state->n, kArmDof);
  for (int i = 0; i < kArmDof; ++i) EXPECT_DOUBLE_EQ(in.arm_state->q[i], 0.1 * (i + 1)) << i;
  for (int i = kArmDof; i < kMaxJoints; ++i) EXPECT_EQ(in.arm_state->q[i], 0.0) << i;
  EXPECT_TRUE(in.has_arm);
  EXPECT_EQ(in.t_arm, 0.25);  // its arrival: the driver's stamp is on another clock
  EXPECT_FALSE(in.arm_reflex);
  EXPECT_EQ(b.a.counts(kArmStream).received, 1);
  EXPECT_EQ(b.a.counts(kArmStream).rejected, 0);
}

TEST(InputArbiter, OnlyAReflexOrAUserStopSaysTheDriverStoppedTheArm) {
  const int8_t modes[] = {Panda::kOther,
                          Panda::kIdle,
                          Panda::kMove,
                          Panda::kGuiding,
                          Panda::kReflex,
                          Panda::kUserStopped,
                          Panda::kAutomaticErrorRecovery};
  for (const int8_t mode : modes) {
    Arbiter b;
    b.receive(kArmStream, arm_state(100, kArmDof, mode), 0.25);
    const TickInputs& in = b.drain(0.25);
    ASSERT_NE(in.arm_state, nullptr) << int(mode);
    const bool stopped = mode == Panda::kReflex || mode == Panda::kUserStopped;
    EXPECT_EQ(in.arm_reflex, stopped) << int(mode);
  }
}

TEST(InputArbiter, AnArmStateOfTheWrongJointsOrNotFiniteOrWithNoArmIsRefusedAndCounted) {
  {
    Arbiter b;  // six joints for a seven-joint arm
    b.receive(kArmStream, arm_state(100, kArmDof - 1), 0.25);
    EXPECT_EQ(b.drain(0.25).arm_state, nullptr);
    EXPECT_EQ(b.a.counts(kArmStream).rejected, 1);
    EXPECT_EQ(b.drain(0.25).bad_in_a_row, 1);
    EXPECT_FALSE(b.drain(0.25).has_arm);
  }
  {
    Arbiter b;  // a joint not finite
    Panda m = arm_state(100, kArmDof);
    m.joint_position[3] = std::numeric_limits<double>::quiet_NaN();
    b.receive(kArmStream, m, 0.25);
    EXPECT_EQ(b.drain(0.25).arm_state, nullptr);
    EXPECT_EQ(b.a.counts(kArmStream).rejected, 1);
  }
  {
    Arbiter b(0);  // no arm: even a state of no joints is refused
    b.receive(kArmStream, arm_state(100, 0), 0.25);
    EXPECT_EQ(b.drain(0.25).arm_state, nullptr);
    EXPECT_EQ(b.a.counts(kArmStream).rejected, 1);
  }
}

TEST(InputArbiter, AnArmStateThatIsNotAuthenticIsDroppedBeforeItIsDecoded) {
  std::array<StreamPolicy, kStreams> p = Arbiter::defaults();
  int asked = 0;
  p[kArmStream].authenticate = [&asked](const void*, int, int64_t) {
    ++asked;
    return AuthResult{false, AuthRefusal::kBadTag, false};
  };
  Arbiter b(kArmDof, p);
  b.receive(kArmStream, arm_state(100, kArmDof), 0.25);
  EXPECT_EQ(b.drain(0.25).arm_state, nullptr);
  EXPECT_EQ(asked, 1);
  const StreamCounts c = b.a.counts(kArmStream);
  EXPECT_EQ(c.received, 0);
  EXPECT_EQ(c.dropped, 1);
  EXPECT_EQ(c.refused[static_cast<int>(AuthRefusal::kBadTag)], 1);
}

TEST(InputArbiter, OnlyAnotherRunsDaemonIsAnotherDaemon) {
  struct Case {
    std::string component;
    int64_t run_id;
    bool other;
  };
  const Case cases[] = {{"dvf-rtd", kOurRun, false},  // this daemon's own status, heard back
                        {"dvf-rtd", 0, false},        // not a run
                        {"dvf-env", 77, false},       // a peer's status
                        {"dvf-rtd", 77, true}};
  for (const Case& c : cases) {
    Arbiter b;
    b.receive(kPeerStatusStream, status_of(c.component, c.run_id), 0.5);
    const TickInputs& in = b.drain(0.5);
    EXPECT_EQ(in.other_daemon, c.other) << c.component << " " << c.run_id;
    EXPECT_EQ(in.other_run_id, c.other ? 77 : 0) << c.component << " " << c.run_id;
  }
}

TEST(InputArbiter, AnotherDaemonCountsForLessThanItsWindowAfterItWasHeard) {
  Arbiter b;
  const double window = b.a.policy(kPeerStatusStream).stale_after;
  ASSERT_EQ(window, 1.0);  // the times below are exact in binary
  b.receive(kPeerStatusStream, status_of("dvf-rtd", 77), 0.5);
  EXPECT_TRUE(b.drain(0.5).other_daemon);
  EXPECT_TRUE(b.drain(1.25).other_daemon);
  EXPECT_FALSE(b.drain(0.5 + window).other_daemon);  // the window is over at its end
}

TEST(InputArbiter, AnEnvironmentStateWithAProblemOrNoFiniteSigmaIsRefusedAsBad) {
  Arbiter b;
  b.receive(kEnvironmentStream, sphere(1, -0.05, 0.0), 0.25);  // a negative radius
  EXPECT_EQ(b.drain(0.25).environment, nullptr);
  EXPECT_EQ(b.drain(0.25).bad_in_a_row, 1);
  b.receive(kEnvironmentStream, sphere(2, 0.05, std::numeric_limits<double>::infinity()), 0.5);
  EXPECT_EQ(b.drain(0.5).environment, nullptr);
  EXPECT_EQ(b.drain(0.5).bad_in_a_row, 2);
  EXPECT_EQ(b.a.counts(kEnvironmentStream).rejected, 2);
  b.receive(kEnvironmentStream, sphere(3, 0.05, 0.0), 0.75);
  const TickInputs& in = b.drain(0.75);
  ASSERT_NE(in.environment, nullptr);
  EXPECT_EQ(in.bad_in_a_row, 0);
}

TEST(InputArbiter, AnEstimateAtItsSigmaBoundIsTakenAndOneAboveItIsNot) {
  std::array<StreamPolicy, kStreams> p = Arbiter::defaults();
  p[kEnvironmentStream].sigma_max = 0.5e-3;  // [m]
  Arbiter b(kArmDof, p);
  b.receive(kEnvironmentStream, sphere(1, 0.05, 0.5e-3), 0.25);
  EXPECT_NE(b.drain(0.25).environment, nullptr);
  b.receive(kEnvironmentStream, sphere(2, 0.05, std::nextafter(0.5e-3, 1.0)), 0.5);
  const TickInputs& in = b.drain(0.5);
  EXPECT_EQ(in.environment, nullptr);
  EXPECT_TRUE(in.environment_distrusted);
  EXPECT_EQ(in.bad_in_a_row, 0);  // distrusted, not bad
}
