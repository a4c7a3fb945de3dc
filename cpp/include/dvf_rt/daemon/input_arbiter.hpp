// The daemon's inputs, each stream by one row of a policy table: the receive side (any thread
// but the real-time one) verifies and decodes a message and queues it with its arrival time;
// the real-time thread drains every queue once per tick into one TickInputs, mapping each
// message's time by its stream's clock policy, ordering it by its key and checking the newest
// once. Every message drained is listed in the cycle's record (ArrivalLog), so that replay hands
// the daemon the same messages at the same ticks. New streams are new rows, not new branches.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "dvf_rt/control/controller.hpp"
#include "dvf_rt/daemon/clock_map.hpp"
#include "dvf_rt/daemon/clock_policy.hpp"
#include "dvf_rt/daemon/cycle_record.hpp"
#include "dvf_rt/daemon/message_auth.hpp"
#include "dvf_rt/daemon/seq_gate.hpp"
#include "dvf_rt/reference/environment_state.hpp"

namespace dvf_rt {

struct DaemonConfig;

// The rows of the table, in status_t's channel order (and ArrivalLog's stream numbers).
enum Stream : int8_t {
  kJointStream = 0,
  kEnvironmentStream = 1,
  kConfigStream = 2,
  kCommandStream = 3,
  kPeerStatusStream = 4,  // another component's status_t: is another dvf-rtd on this bus?
  kArmStream = 5,         // the arm's state (Drake's lcmt_panda_status), with an arm
  kStreams = 6,
};
// Streams whose clock policy a cycle's record keeps (proxy_state_t.clock_policy); the arm's
// is fixed (arrival).
constexpr int kRecordedClockStreams = 5;

enum class Ordering : int8_t {
  kSeq,      // newest by seq wins (SeqGate: followed again after resync_after older in a row)
  kTime,     // the same by utime, for a message without a seq (Drake's)
  kArrival,  // each message as it came (requests, heartbeats)
};

struct StreamPolicy {
  std::string name;     // for messages, e.g. "joint_state"
  std::string channel;  // its LCM channel
  int queue = 64;       // [-] messages waiting for the real-time thread (and in the bus before)
  Ordering order = Ordering::kSeq;
  bool time_advances = false;  // a message newer by seq but not by time is refused
  // A message superseded by a newer one in the same drain is counted as refused (a request
  // that was never acted on); otherwise it is simply skipped (a sample stream's jitter).
  bool superseded_refused = false;
  ClockPolicy clock = ClockPolicy::kSendTime;
  double stale_after = 0.0;  // [s] the stream is stale this long after its newest message
  int resync_after = 50;     // [-] see Ordering::kSeq
  // A stream of estimates (the environment's): a valid message with a larger 1-sigma, or with
  // one of these confidence bits, is taken for none (safety.environment_sigma and _distrust).
  double sigma_max = std::numeric_limits<double>::infinity();  // [m]
  int32_t distrust = 0;                                        // [-] common/confidence.hpp
  Role role = Role::kConsole;    // who may publish it when the daemon has keys
  bool signed_with_keys = true;  // with keys, only its role's signed messages are taken
  // Judges a message's bytes before they are decoded, on the receive side (`wall_us`: this
  // host's wall clock at arrival); empty: every message is taken (an open daemon).
  std::function<AuthResult(const void* data, int size, int64_t wall_us)> authenticate;
};

// The table for `config`: joint samples, environment states, configurations, commands, status,
// the arm's state.
std::array<StreamPolicy, kStreams> stream_policies(const DaemonConfig& config);

constexpr int kMaxJoints = 16;

struct Arrival {
  int64_t seq = 0;          // the 8 bytes after utime (message_stamp): seq, where it has one
  int64_t utime = 0;        // [us] the sender's stamp
  double t_recv = 0.0;      // [s] arrival, run clock
  double t = 0.0;           // [s] its time on the run clock, by the stream's clock policy
  bool new_sender = false;  // the first message of an authenticated sender (a new epoch)
};
struct JointSample {
  Arrival at;
  int n = 0;  // joints; -1: the arrays did not fit
  int32_t valid_mask = 0;
  bool finite = true;  // every value of the message is finite (its rates too)
  double q[kMaxJoints] = {};
};
struct EnvironmentSample {
  Arrival at;
  bool fits = false;  // its arrays fit EnvironmentState
  EnvironmentState state;
  double sigma = 0.0;      // [m] environment_t's estimate of its own 1-sigma
  int32_t confidence = 0;  // [-] environment_t's confidence bits (common/confidence.hpp)
};
struct ArmSample {
  Arrival at;
  int n = 0;  // joints; -1: the arrays did not fit
  bool finite = true;
  bool reflex = false;        // robot_mode says the driver stopped the arm (reflex, user stop)
  double q[kMaxJoints] = {};  // [rad] measured
};
struct ConfigRequest {
  Arrival at;
  ControllerConfig config;
};
struct CommandRequest {
  Arrival at;
  int8_t command = 0;
  int64_t run_id = 0;
};
struct PeerStatus {  // another dvf-rtd's
  Arrival at;
  int64_t run_id = 0;
};

// One tick's inputs. The pointers are valid until the next drain.
struct TickInputs {
  double t = 0.0;                                  // [s] the tick
  const JointSample* joint = nullptr;              // a new accepted joint sample, or none
  const EnvironmentSample* environment = nullptr;  // a new accepted state, or none
  const ConfigRequest* config = nullptr;           // the newest configuration request, or none
  const ArmSample* arm_state = nullptr;            // a new accepted arm state, or none
  bool arm = false, disarm = false;                // requests addressed to this run
  bool has_joint = false, has_environment = false;
  double t_joint = 0.0, t_environment = 0.0;  // [s] the newest accepted ones' times
  bool environment_distrusted = false;        // states came since the newest accepted, none trusted
  bool has_arm = false;                       // an arm state was ever accepted
  double t_arm = 0.0;                         // [s] the newest one's arrival
  bool arm_reflex = false;                    // the newest one's driver stopped the arm
  int bad_in_a_row = 0;                       // [-] refused newest samples in a row, any stream
  bool other_daemon = false;                  // another dvf-rtd heard within stale_after
  int64_t other_run_id = 0;
  bool has_enable = false;  // an ENABLE addressed to this run was ever drained
  double t_enable = 0.0;    // [s] the newest one's arrival
};

struct StreamCounts {
  int64_t received = 0;                 // decoded and queued
  int64_t dropped = 0;                  // not authentic, did not decode, or found the queue full
  int64_t rejected = 0;                 // drained but refused (older, time going back, invalid)
  int64_t refused[kAuthRefusals] = {};  // of the dropped: not authentic, by AuthRefusal
};

class InputArbiter {
 public:
  // `dof`: joints the device model has; `run_id`: this daemon's (commands, other daemons);
  // `arm_dof`: the arm's joints (0: no arm, its stream refuses every state).
  InputArbiter(const std::array<StreamPolicy, kStreams>& policies, int dof, int64_t run_id,
               int arm_dof = 0);
  ~InputArbiter();

  // Receive side: one message's bytes on `stream`, arrived at t_recv [s] on the run clock and
  // wall_us [us] on this host's wall clock.
  void receive(Stream stream, const void* data, int size, double t_recv, int64_t wall_us);

  // Real-time side: everything queued, at tick t [s]; each message drained is listed in `log`
  // as drained at the cycle's tick `tick_in_cycle`. `wall_offset_ns`: the wall clock minus the
  // run clock [ns], for the streams of ClockPolicy::kWall. Allocation-free.
  const TickInputs& drain(double t, int tick_in_cycle, int64_t wall_offset_ns,
                          ArrivalLog* log) noexcept;
  // A drained message its consumer refused (a configuration the cycle cannot run): counted.
  void refused(Stream s) noexcept;

  const StreamPolicy& policy(Stream s) const;
  StreamCounts counts(Stream s) const;  // the receive side's counts are read atomically

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dvf_rt
