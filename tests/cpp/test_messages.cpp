// The daemon's reads of encoded messages before it decodes them (daemon/messages.hpp), against
// lcm-gen's own encoders; and a junk array length refused before any allocation.
#include <gtest/gtest.h>

#include <vector>

#include "dvf_lcm/command_t.hpp"
#include "dvf_lcm/environment_t.hpp"
#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_lcm/lcmt_panda_status.hpp"
#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_lcm/status_t.hpp"
#include "messages.hpp"

using namespace dvf_rt;

namespace {
template <typename M>
std::vector<uint8_t> encode(const M& m) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}
}  // namespace

TEST(Messages, LengthFieldsAreWhereTheEncoderPutsThem) {
  dvf_lcm::joint_state_t j{};
  j.num_joints = 6;
  j.position.assign(6, 0.5);
  j.velocity.assign(6, 0.0);
  const auto jb = encode(j);
  EXPECT_EQ(lcm_int32_at(jb.data(), static_cast<int>(jb.size()), kJointCountOffset), 6);
  dvf_lcm::environment_t e{};
  e.kind = e.SPHERE;
  e.num_params = 4;
  e.params.assign(4, 1.0);
  e.dparams.assign(4, 0.0);
  e.ddparams.assign(4, 0.0);
  const auto eb = encode(e);
  EXPECT_EQ(lcm_int32_at(eb.data(), static_cast<int>(eb.size()), kEnvCountOffset), 4);
  EXPECT_EQ(lcm_int32_at(eb.data(), 10, kEnvCountOffset), -1);  // too short to hold it
  dvf_lcm::lcmt_panda_status a{};
  a.num_joints = 7;
  for (auto* v : {&a.joint_position, &a.joint_position_desired, &a.joint_velocity,
                  &a.joint_velocity_desired, &a.joint_acceleration_desired, &a.joint_torque,
                  &a.joint_torque_desired, &a.joint_torque_external}) {
    v->assign(7, 0.25);
  }
  const auto ab = encode(a);
  EXPECT_EQ(lcm_int32_at(ab.data(), static_cast<int>(ab.size()), kArmCountOffset), 7);
  dvf_lcm::proxy_state_t ps{};
  ps.num_ticks = 5;
  ps.joint_seq.assign(5, 0);
  ps.t_joint.assign(5, 0.0);
  ps.env_seq.assign(5, 0);
  ps.t_env.assign(5, 0.0);
  ps.config_seq.assign(5, 0);
  ps.hold.assign(5, 0);
  ps.wake.assign(5, 0.0f);
  ps.slept.assign(5, 1);
  ps.num_arrivals = 3;
  ps.arrival_stream.assign(3, 0);
  ps.arrival_tick.assign(3, 0);
  ps.arrival_seq.assign(3, 0);
  ps.arrival_utime.assign(3, 0);
  ps.arrival_t_recv.assign(3, 0.0);
  ps.arrival_flags.assign(3, 0);
  const auto pb = encode(ps);
  const int size = static_cast<int>(pb.size());
  EXPECT_EQ(lcm_int32_at(pb.data(), size, kProxyTicksOffset), 5);
  EXPECT_EQ(lcm_int32_at(pb.data(), size, kProxyTicksOffset + 4 + 5 * kProxyBytesPerTick), 3);
  EXPECT_TRUE(proxy_state_fits(pb.data(), size, 64, 256));
  EXPECT_FALSE(proxy_state_fits(pb.data(), size, 4, 256));  // more ticks than a record holds
  EXPECT_FALSE(proxy_state_fits(pb.data(), size, 64, 2));   // more arrivals
}

TEST(Messages, AJunkArrayLengthIsRefusedBeforeDecoding) {
  dvf_lcm::joint_state_t j{};
  j.num_joints = 6;
  j.position.assign(6, 0.5);
  j.velocity.assign(6, 0.0);
  auto b = encode(j);
  b[kJointCountOffset] = 0x40;  // num_joints ~ 1e9: lcm-gen would reserve 8 GB per array
  const int size = static_cast<int>(b.size());
  EXPECT_FALSE(length_within(b.data(), size, kJointCountOffset, 16));
  b[kJointCountOffset] = 0xFF;  // negative
  EXPECT_FALSE(length_within(b.data(), size, kJointCountOffset, 16));
}

TEST(Messages, ACommandsRequesterIsCheckedBeforeDecoding) {
  dvf_lcm::command_t c{};
  c.command = c.ARM;
  c.requester = "dvf-rt arm";
  auto b = encode(c);
  const int size = static_cast<int>(b.size());
  // where the encoder puts the requester's length (with its NUL)
  EXPECT_EQ(lcm_int32_at(b.data(), size, kCommandRequesterOffset), 11);
  EXPECT_TRUE(string_fits(b.data(), size, kCommandRequesterOffset));
  EXPECT_FALSE(string_fits(b.data(), size - 1, kCommandRequesterOffset));  // cut short
  for (const uint32_t junk : {0u, 0xFFFFFFFFu, 0x80000000u, 0x7FFFFFFFu, 12u}) {
    for (int i = 0; i < 4; ++i) b[kCommandRequesterOffset + i] = uint8_t(junk >> (24 - 8 * i));
    EXPECT_FALSE(string_fits(b.data(), size, kCommandRequesterOffset)) << junk;
  }
}

TEST(Messages, TheSenderOfAStatusIsReadFromItsLeadingFields) {
  dvf_lcm::status_t s{};
  s.component = "dvf-rtd";
  s.message = "ARMED: armed on request";
  s.run_id = 1234567890123;
  s.reason = "armed on request";
  s.num_channels = 1;
  s.channel = {"DVF_JOINT_STATE"};
  s.received = {1};
  s.dropped = {0};
  s.rejected = {0};
  s.utime = 1700000000123456;
  s.seq = 42;
  const auto b = encode(s);
  std::string component;
  int64_t run_id = 0, utime = 0, seq = 0;
  ASSERT_TRUE(
      status_sender(b.data(), static_cast<int>(b.size()), &utime, &seq, &component, &run_id));
  EXPECT_EQ(component, "dvf-rtd");
  EXPECT_EQ(run_id, 1234567890123);
  EXPECT_EQ(utime, s.utime);
  EXPECT_EQ(seq, 42);
  for (int cut = 0; cut < static_cast<int>(b.size()) - 60; ++cut) {  // any prefix: no overrun
    std::string c;
    int64_t r, u, q;
    if (status_sender(b.data(), cut, &u, &q, &c, &r)) EXPECT_EQ(r, run_id);
  }
  auto wrong = b;
  wrong[0] ^= 1;  // another type
  EXPECT_FALSE(status_sender(wrong.data(), static_cast<int>(wrong.size()), &utime, &seq, &component,
                             &run_id));
}
