// The daemon's one record of a control cycle: what the cycle published and every input of its
// ticks. The real-time thread fills it (fixed size, no allocation), the publish thread encodes
// it once as proxy_state_t (record_codec.hpp), replay decodes it with the same code and compares
// it with what the replayed daemon published, field by field, through the one field list below.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace dvf_rt {

constexpr int kMaxTicksPerCycle = 64;  // haptic ticks per control cycle a record holds
constexpr int kMaxArrivals = 256;      // messages drained per control cycle a record lists

// The messages the input arbiter drained during one control cycle, in the order it took them.
struct ArrivalLog {
  int32_t n = 0;     // listed
  int32_t lost = 0;  // drained past the capacity: not listed
  int8_t stream[kMaxArrivals] = {};
  int8_t tick[kMaxArrivals] = {};  // the tick of the cycle that drained it
  int64_t seq[kMaxArrivals] = {};
  int64_t utime[kMaxArrivals] = {};  // [us]
  double t_recv[kMaxArrivals] = {};  // [s] run clock
  int8_t flags[kMaxArrivals] = {};   // kNewSender

  static constexpr int8_t kNewSender = 1;  // the first message of an authenticated sender

  void clear() noexcept { n = lost = 0; }
  void add(int8_t s, int8_t i, int64_t message_seq, int64_t message_utime, double t,
           int8_t message_flags) noexcept {
    if (n == kMaxArrivals) {
      ++lost;
      return;
    }
    stream[n] = s;
    tick[n] = i;
    seq[n] = message_seq;
    utime[n] = message_utime;
    t_recv[n] = t;
    flags[n] = message_flags;
    ++n;
  }
};

struct CycleRecord {
  int64_t utime = 0;  // [us] daemon wall clock when the control cycle ran
  int64_t seq = 0;    // [-] control cycle counter
  int64_t tick = 0;   // [-] its first haptic tick
  double t = 0.0;     // [s] that tick's time on the run clock
  int8_t safety = 0;  // [-] SafetyState at that tick
  // At the first tick, as the law saw them (proxy_state_t has each field's frame and unit).
  double p_WT[3] = {}, quat_WT[4] = {}, p_WD[3] = {}, quat_WD[4] = {};
  double log_e[6] = {}, e_p = 0.0, e_r = 0.0;
  double F_T[6] = {}, V_WD[6] = {}, V_adm_T[6] = {}, V_fb_T[6] = {}, V_ff_T[6] = {};
  double V_cmd_T[6] = {};
  int32_t status = 0;
  // Per tick of the cycle.
  int32_t num_ticks = 0;
  int64_t joint_seq[kMaxTicksPerCycle] = {};
  double t_joint[kMaxTicksPerCycle] = {};
  int64_t env_seq[kMaxTicksPerCycle] = {};
  double t_env[kMaxTicksPerCycle] = {};
  int64_t config_seq[kMaxTicksPerCycle] = {};
  int8_t hold[kMaxTicksPerCycle] = {};
  float wake[kMaxTicksPerCycle] = {};
  int8_t slept[kMaxTicksPerCycle] = {};
  ArrivalLog arrivals;
  int8_t clock_policy[5] = {};  // each stream's ClockPolicy, by the arrivals' stream numbers
  int64_t wall_offset_ns = 0;   // [ns] wall minus run clock, for ClockPolicy::kWall, this cycle
};

// What a field is to a replay: a result of the daemon's code (compared), or what the live run
// measured and the replay is given (the loop's timing, the arrivals).
enum class FieldRole { kResult, kGiven };

namespace record_detail {
template <class T, size_t N>
T* at(T (&x)[N]) {
  return x;
}
template <class T, size_t N>
const T* at(const T (&x)[N]) {
  return x;
}
template <class V>
auto at(V& x) -> decltype(x.data()) {
  return x.data();
}
}  // namespace record_detail

// Every value field of the record once: f(name, role, a_values, b_values, count) over two
// objects with these field names (CycleRecord or proxy_state_t, in either order), for encoding,
// decoding and comparing alike. The counts are a's; the caller sizes b's arrays to match.
template <class A, class B, class F>
void for_each_field(A& a, B& b, F&& f) {
  using record_detail::at;
  constexpr FieldRole R = FieldRole::kResult, G = FieldRole::kGiven;
  f("safety", R, &a.safety, &b.safety, 1);
  f("p_WT", R, at(a.p_WT), at(b.p_WT), 3);
  f("quat_WT", R, at(a.quat_WT), at(b.quat_WT), 4);
  f("p_WD", R, at(a.p_WD), at(b.p_WD), 3);
  f("quat_WD", R, at(a.quat_WD), at(b.quat_WD), 4);
  f("log_e", R, at(a.log_e), at(b.log_e), 6);
  f("e_p", R, &a.e_p, &b.e_p, 1);
  f("e_r", R, &a.e_r, &b.e_r, 1);
  f("F_T", R, at(a.F_T), at(b.F_T), 6);
  f("V_WD", R, at(a.V_WD), at(b.V_WD), 6);
  f("V_adm_T", R, at(a.V_adm_T), at(b.V_adm_T), 6);
  f("V_fb_T", R, at(a.V_fb_T), at(b.V_fb_T), 6);
  f("V_ff_T", R, at(a.V_ff_T), at(b.V_ff_T), 6);
  f("V_cmd_T", R, at(a.V_cmd_T), at(b.V_cmd_T), 6);
  f("status", R, &a.status, &b.status, 1);
  const int n = a.num_ticks;
  f("joint_seq", R, at(a.joint_seq), at(b.joint_seq), n);
  f("t_joint", R, at(a.t_joint), at(b.t_joint), n);
  f("env_seq", R, at(a.env_seq), at(b.env_seq), n);
  f("t_env", R, at(a.t_env), at(b.t_env), n);
  f("config_seq", R, at(a.config_seq), at(b.config_seq), n);
  f("hold", R, at(a.hold), at(b.hold), n);
  f("wake", G, at(a.wake), at(b.wake), n);
  f("slept", G, at(a.slept), at(b.slept), n);
  f("clock_policy", G, at(a.clock_policy), at(b.clock_policy), 5);
  f("wall_offset_ns", G, &a.wall_offset_ns, &b.wall_offset_ns, 1);
}

// The compared fields' names and the largest |recorded - replayed| of each so far.
class RecordDiff {
 public:
  RecordDiff();  // every field at 0
  void add(const CycleRecord& recorded, const CycleRecord& replayed);
  const std::vector<std::pair<std::string, double>>& fields() const { return fields_; }
  double worst() const;

 private:
  std::vector<std::pair<std::string, double>> fields_;
};

}  // namespace dvf_rt
