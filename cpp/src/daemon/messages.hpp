// LCM messages to the core's types, shared by the daemon and replay so that both read a
// message the same way.
#pragma once

#include <cstdint>
#include <exception>
#include <string>

#include "dvf_lcm/controller_config_t.hpp"
#include "dvf_lcm/environment_t.hpp"
#include "dvf_lcm/status_t.hpp"
#include "dvf_rt/control/controller.hpp"
#include "dvf_rt/reference/environment_state.hpp"

namespace dvf_rt {

inline ControllerConfig controller_config_from(const dvf_lcm::controller_config_t& m) {
  ControllerConfig c;
  c.k_p = m.k_p;
  c.k_r = m.k_r;
  c.c_r = m.c_r;
  c.c_p = m.c_p;
  c.feedforward = static_cast<FeedForward>(m.feedforward);
  c.law = static_cast<FeedbackLaw>(m.law);
  c.v_max = m.v_max;
  c.w_max = m.w_max;
  c.a_max = m.a_max;
  c.alpha_max = m.alpha_max;
  c.blend_time = m.blend_time;
  return c;
}

// The state of `m` at t_env on the run clock; false when its arrays do not fit.
inline bool environment_state_from(const dvf_lcm::environment_t& m, double t_env,
                                   EnvironmentState* state) {
  const bool fits = m.num_params >= 0 && m.num_params <= EnvironmentState::kMaxParams;
  state->kind = static_cast<EnvironmentKind>(m.kind);
  state->num_params = fits ? m.num_params : 0;
  state->t_env = t_env;
  for (int i = 0; i < state->num_params; ++i) {
    state->params[i] = m.params[i];
    state->dparams[i] = m.dparams[i];
    state->ddparams[i] = m.ddparams[i];
  }
  return fits;
}

// ---- Decoding bytes from the bus ---------------------------------------------------------
// lcm-gen's decoders throw on some malformed input (a string of length 0 asks
// std::string::assign for SIZE_MAX bytes): that is a message that does not decode, never the
// end of the daemon or of a replay.
template <typename M>
bool lcm_decode(const void* data, int size, M* msg) noexcept {
  try {
    return msg->decode(data, 0, size) >= 0;
  } catch (const std::exception&) {
    return false;
  }
}

// ---- Before decoding bytes from the bus ---------------------------------------------------
// lcm-gen's decoders size a variable-length array from its length field before checking that
// the message holds that many elements: a junk length asks for gigabytes. These read the
// big-endian fields of an encoded message (after its 8-byte type hash) with bounds checks.

// The int32 at byte `offset` of `data` (size bytes), or -1 when the message is shorter.
inline int64_t lcm_int32_at(const void* data, int size, int offset) {
  if (offset < 0 || offset + 4 > size) return -1;
  const auto* b = static_cast<const uint8_t*>(data) + offset;
  return static_cast<int32_t>(uint32_t{b[0]} << 24 | uint32_t{b[1]} << 16 | uint32_t{b[2]} << 8 |
                              uint32_t{b[3]});
}

// The big-endian int64 at byte `offset` of `data`; the caller has checked the size.
inline int64_t lcm_int64_at(const void* data, int offset) {
  const auto* b = static_cast<const uint8_t*>(data) + offset;
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = v << 8 | b[i];
  return static_cast<int64_t>(v);
}

// Whether the array length field at `offset` lies in [0, max].
inline bool length_within(const void* data, int size, int offset, int max) {
  const int64_t n = lcm_int32_at(data, size, offset);
  return n >= 0 && n <= max;
}

// The offsets of the length fields of the messages the daemon decodes (8 bytes of hash, then
// the fields in order: tests/cpp/test_messages.cpp checks them against encoded messages).
constexpr int kJointCountOffset = 8 + 8 + 8;        // joint_state_t: utime, seq; num_joints
constexpr int kEnvCountOffset = 8 + 8 + 8 + 8 + 1;  // environment_t: utime, seq, t_env, kind
// command_t: utime, seq, command, run_id; then requester's length (a string's, with its NUL)
constexpr int kCommandRequesterOffset = 8 + 8 + 8 + 1 + 8;
constexpr int kArmCountOffset = 8 + 8;  // lcmt_panda_status: utime; num_joints (every array's)

// Whether the string whose length field is at `offset` fits the message: that length (its NUL
// counted) in [1, the bytes after it]. lcm-gen's string decoder trusts a negative length: at
// -2^31 its length - 1 overflows and it copies 2 GiB from past the message.
inline bool string_fits(const void* data, int size, int offset) {
  const int64_t n = lcm_int32_at(data, size, offset);
  return n >= 1 && n <= static_cast<int64_t>(size) - offset - 4;
}
// proxy_state_t: utime, seq, run_id, schema, tick, t, safety; four poses' parts; log_e, e_p, e_r;
// six twists and wrenches; status; then num_ticks.
constexpr int kProxyTicksOffset =
    8 + 3 * 8 + 2 + 2 * 8 + 1 + 24 + 32 + 24 + 32 + 48 + 16 + 6 * 48 + 4;
// Then per tick: joint_seq, t_joint, env_seq, t_env, config_seq, hold, wake, slept; then
// num_arrivals.
constexpr int kProxyBytesPerTick = 8 + 8 + 8 + 8 + 8 + 1 + 4 + 1;

// Whether a proxy_state_t's array lengths lie within what a record holds (ticks, arrivals).
inline bool proxy_state_fits(const void* data, int size, int max_ticks, int max_arrivals) {
  const int64_t ticks = lcm_int32_at(data, size, kProxyTicksOffset);
  if (ticks < 0 || ticks > max_ticks) return false;
  const int at = kProxyTicksOffset + 4 + static_cast<int>(ticks) * kProxyBytesPerTick;
  return length_within(data, size, at, max_arrivals);
}

// A message's utime and seq: every message of lcm_types/ begins with them (after the 8-byte
// hash); false when it is shorter.
inline bool message_stamp(const void* data, int size, int64_t* utime, int64_t* seq) {
  if (size < 8 + 8 + 8) return false;
  *utime = lcm_int64_at(data, 8);
  *seq = lcm_int64_at(data, 16);
  return true;
}

// The sender of a status_t and its stamp, read from its leading fields only (utime, seq,
// component, run id), so that nothing else in it is decoded; false when the bytes are not a
// status_t's.
inline bool status_sender(const void* data, int size, int64_t* utime, int64_t* seq,
                          std::string* component, int64_t* run_id) {
  const auto* b = static_cast<const uint8_t*>(data);
  if (!message_stamp(data, size, utime, seq) ||
      lcm_int64_at(data, 0) != dvf_lcm::status_t::getHash()) {
    return false;
  }
  int pos = 8 + 8 + 8;  // hash, utime, seq
  auto skip_string = [&](std::string* out) {
    const int64_t n = lcm_int32_at(data, size, pos);  // length with its NUL
    if (n < 1 || pos + 4 + n > size) return false;
    if (out != nullptr) out->assign(reinterpret_cast<const char*>(b + pos + 4), n - 1);
    pos += 4 + static_cast<int>(n);
    return true;
  };
  if (!skip_string(component)) return false;
  pos += 1 + 4 + 8 + 8 + 8;  // state, fault_flags, cycles, overruns, max_latency
  if (pos > size || !skip_string(nullptr) || pos + 8 > size) return false;  // message
  *run_id = lcm_int64_at(data, pos);
  return true;
}

}  // namespace dvf_rt
