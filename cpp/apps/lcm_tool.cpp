// dvf-rt-lcm: the C++ side of the LCM message contract.
//   version                  liblcm and lcm-gen versions
//   fingerprints             "<type> <hash as 16 hex digits>" for every message type
//   encode-samples DIR       one <type>.bin per type, filled with the sample values that
//                            tests/test_lcm_types.py expects field by field
//   echo URL IN OUT N MS     republish N status_t messages from IN on OUT ("echo: " + message),
//                            giving up after MS milliseconds without a message
//   pong URL IN OUT SIZE N MS [PERIOD_US]
//                            answer N raw messages on IN with SIZE bytes on OUT whose first
//                            8 are the request's (the bare LCM round trip of dvf-rt bench);
//                            with PERIOD_US > 0, answer once per period instead, as the
//                            daemon's control cycle does: bytes 0-7 the count k of requests
//                            since the last answer, then the first 8 bytes of each
#include <poll.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "dvf_lcm/command_t.hpp"
#include "dvf_lcm/controller_config_t.hpp"
#include "dvf_lcm/device_command_t.hpp"
#include "dvf_lcm/ecg_t.hpp"
#include "dvf_lcm/environment_t.hpp"
#include "dvf_lcm/joint_state_t.hpp"
#include "dvf_lcm/lcmt_panda_command.hpp"
#include "dvf_lcm/lcmt_panda_status.hpp"
#include "dvf_lcm/observation_t.hpp"
#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_lcm/status_t.hpp"
#include "dvf_rt/common/channels.hpp"

namespace {

template <typename T>
void print_fingerprint(const char* name) {
  std::printf("%s %016llx\n", name, static_cast<unsigned long long>(T::getHash()));
}

template <typename T>
bool write_encoded(const std::string& dir, const char* name, const T& msg) {
  std::vector<char> buf(static_cast<size_t>(msg.getEncodedSize()));
  if (msg.encode(buf.data(), 0, static_cast<int>(buf.size())) < 0) return false;
  std::ofstream out(dir + "/" + name + ".bin", std::ios::binary);
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  return static_cast<bool>(out);
}

// Element i of the sample array that is field number f of a message: f + i / 8.
double sample(int f, int i) { return f + i / 8.0; }

template <size_t N>
void fill(double (&a)[N], int f) {
  for (size_t i = 0; i < N; ++i) a[i] = sample(f, static_cast<int>(i));
}

int encode_samples(const std::string& dir) {
  dvf_lcm::joint_state_t js;
  js.utime = 1700000000123456;
  js.seq = 42;
  js.num_joints = 6;
  for (int i = 0; i < 6; ++i) {
    js.position.push_back(sample(3, i));
    js.velocity.push_back(-sample(4, i));
  }
  js.valid_mask = 0x3f;

  dvf_lcm::device_command_t dc;
  dc.utime = 1700000000123457;
  dc.seq = 42;
  dc.num_joints = 3;
  for (int i = 0; i < 3; ++i) dc.torque.push_back(-sample(3, i) / 100.0);

  dvf_lcm::environment_t env;
  env.utime = 1700000000200000;
  env.seq = 7;
  env.t_env = 1.25;
  env.kind = dvf_lcm::environment_t::SPHERE;
  env.num_params = 4;
  env.params = {0.0, 0.0, 0.0, 0.015};
  env.dparams = {0.0, 0.0, 0.0, 0.025};
  env.sigma = 0.0003;
  env.confidence = 8;
  env.ddparams = {0.0, 0.0, 0.0, -0.125};

  dvf_lcm::proxy_state_t ps;
  ps.utime = 1700000000300000;
  ps.seq = 1001;
  fill(ps.p_WT, 2);
  fill(ps.quat_WT, 3);
  fill(ps.p_WD, 4);
  fill(ps.quat_WD, 5);
  fill(ps.log_e, 6);
  ps.e_p = 7.5;
  ps.e_r = 8.5;
  fill(ps.F_T, 9);
  fill(ps.V_WD, 10);
  fill(ps.V_adm_T, 11);
  fill(ps.V_fb_T, 12);
  fill(ps.V_ff_T, 13);
  fill(ps.V_cmd_T, 14);
  ps.status = 0x15;
  ps.run_id = 77;
  ps.tick = 1000;
  ps.t = 1.0;
  ps.safety = dvf_lcm::status_t::SAFETY_ARMED;
  ps.num_ticks = 5;
  for (int i = 0; i < 5; ++i) {
    ps.joint_seq.push_back(100 + i);
    ps.t_joint.push_back(sample(16, i));
    ps.env_seq.push_back(7);
    ps.t_env.push_back(sample(17, i));
    ps.config_seq.push_back(-1);
    ps.hold.push_back(0);
    ps.wake.push_back(static_cast<float>(sample(18, i) / 1e4));
    ps.slept.push_back(static_cast<int8_t>(i % 2));
  }
  ps.schema = dvf_lcm::proxy_state_t::SCHEMA;
  ps.num_arrivals = 3;
  for (int i = 0; i < 3; ++i) {
    ps.arrival_stream.push_back(static_cast<int8_t>(i));
    ps.arrival_tick.push_back(static_cast<int8_t>(4 - i));
    ps.arrival_seq.push_back(200 + i);
    ps.arrival_utime.push_back(1700000000300000 - i);
    ps.arrival_t_recv.push_back(sample(19, i));
    ps.arrival_flags.push_back(static_cast<int8_t>(i == 1));
  }
  ps.arrivals_lost = 6;
  ps.wall_offset_ns = 1699999999876543210;
  for (int i = 0; i < 5; ++i) ps.clock_policy[i] = static_cast<int8_t>(i % 3);

  dvf_lcm::controller_config_t cc;
  cc.utime = 1700000000400000;
  cc.seq = 3;
  cc.k_p = 20.0;
  cc.k_r = 4.0;
  cc.c_r = 0.1;
  cc.c_p = 0.1;
  cc.feedforward = dvf_lcm::controller_config_t::FF_DFT;
  cc.law = dvf_lcm::controller_config_t::LAW_LOGARITHMIC;
  cc.v_max = 0.5;
  cc.w_max = 3.0;
  cc.a_max = 10.0;
  cc.alpha_max = 60.0;
  cc.blend_time = 0.05;

  dvf_lcm::status_t st;
  st.utime = 1700000000500000;
  st.seq = 9;
  st.component = "dvf-rt-daemon";
  st.state = dvf_lcm::status_t::DEGRADED;
  st.fault_flags = 0x5;
  st.cycles = 123456789012;
  st.overruns = 3;
  st.max_latency = 1.5e-4;
  st.message = "stall 120 ms \xce\xbc";  // UTF-8 survives the round trip
  st.run_id = 77;
  st.safety = dvf_lcm::status_t::SAFETY_HOLD;
  st.reason = "joint stream stale";
  st.num_channels = 2;
  st.channel = {dvf_rt::kJointStateChannel.channel, dvf_rt::kEnvironmentChannel.channel};
  st.received = {10, 20};
  st.dropped = {1, 2};
  st.rejected = {3, 4};
  st.proxy_states_dropped = 12;
  st.authenticated = 1;
  st.num_auth_reasons = 5;
  st.auth_refused = {{1, 2, 3, 4, 5}, {6, 7, 8, 9, 10}};

  dvf_lcm::command_t cmd;
  cmd.utime = 1700000000600000;
  cmd.seq = 2;
  cmd.command = dvf_lcm::command_t::ARM;
  cmd.run_id = 77;
  cmd.requester = "dvf-rt arm";

  // The arm's contract (Drake's types): 7 joints, array field f holding sample(f, i).
  dvf_lcm::lcmt_panda_status as;
  as.utime = 1700000000700000;
  as.num_joints = 7;
  int f = 2;
  for (auto* a : {&as.joint_position, &as.joint_position_desired, &as.joint_velocity,
                  &as.joint_velocity_desired, &as.joint_acceleration_desired, &as.joint_torque,
                  &as.joint_torque_desired, &as.joint_torque_external}) {
    for (int i = 0; i < 7; ++i) a->push_back(sample(f, i));
    ++f;
  }
  as.control_command_success_rate = 0.98;
  as.robot_mode = dvf_lcm::lcmt_panda_status::kMove;
  as.robot_utime = 123456789;
  as.control_mode = dvf_lcm::lcmt_panda_status::CONTROL_MODE_VELOCITY;

  dvf_lcm::lcmt_panda_command ac;
  ac.utime = 1700000000800000;
  ac.num_joint_position = 0;
  ac.num_joint_velocity = 7;
  for (int i = 0; i < 7; ++i) ac.joint_velocity.push_back(-sample(4, i));
  ac.num_joint_torque = 0;
  ac.control_mode_expected = dvf_lcm::lcmt_panda_status::CONTROL_MODE_VELOCITY;

  dvf_lcm::observation_t ob;
  ob.utime = 1700000000900000;
  ob.seq = 12;
  ob.utime_acquired = 1700000000830000;
  ob.modality = "ultrasound";
  ob.kind = dvf_lcm::observation_t::SURFACE;
  ob.sigma = 0.0003;
  ob.num_points = 5;
  for (int i = 0; i < 5; ++i) {
    ob.x.push_back(sample(19, i));
    ob.y.push_back(sample(20, i));
    ob.z.push_back(sample(21, i));
  }

  dvf_lcm::ecg_t ecg;
  ecg.utime = 1700000000950000;
  ecg.seq = 3;
  ecg.utime_r_wave = 1700000000949000;
  ecg.heart_rate = 72.5;

  const bool ok =
      write_encoded(dir, "observation_t", ob) && write_encoded(dir, "ecg_t", ecg) &&
      write_encoded(dir, "joint_state_t", js) && write_encoded(dir, "environment_t", env) &&
      write_encoded(dir, "proxy_state_t", ps) && write_encoded(dir, "controller_config_t", cc) &&
      write_encoded(dir, "status_t", st) && write_encoded(dir, "command_t", cmd) &&
      write_encoded(dir, "device_command_t", dc) && write_encoded(dir, "lcmt_panda_status", as) &&
      write_encoded(dir, "lcmt_panda_command", ac);
  if (!ok) std::fprintf(stderr, "dvf-rt-lcm: cannot write samples to %s\n", dir.c_str());
  return ok ? 0 : 1;
}

class Echo {
 public:
  Echo(lcm::LCM& lc, std::string out) : lc_(lc), out_(std::move(out)) {}
  void handle(const lcm::ReceiveBuffer*, const std::string&, const dvf_lcm::status_t* msg) {
    dvf_lcm::status_t reply = *msg;
    reply.message = "echo: " + msg->message;
    lc_.publish(out_, &reply);
    ++count;
  }
  int count = 0;

 private:
  lcm::LCM& lc_;
  std::string out_;
};

int echo(const std::string& url, const std::string& in, const std::string& out, int n, int ms) {
  lcm::LCM lc(url);
  if (!lc.good()) {
    std::fprintf(stderr, "dvf-rt-lcm: cannot open LCM at %s\n", url.c_str());
    return 1;
  }
  Echo e(lc, out);
  lc.subscribe(in, &Echo::handle, &e);
  std::printf("ready\n");
  std::fflush(stdout);
  while (e.count < n) {
    const int r = lc.handleTimeout(ms);
    if (r <= 0) {
      std::fprintf(stderr, "dvf-rt-lcm: %s after %d of %d messages on %s\n",
                   r == 0 ? "timed out" : "LCM error", e.count, n, in.c_str());
      return 1;
    }
  }
  return 0;
}

int pong(const std::string& url, const std::string& in, const std::string& out, int size, int n,
         int ms, long period_us) {
  if (size < 8 || n < 1 || ms < 1 || period_us < 0) {
    std::fprintf(stderr,
                 "dvf-rt-lcm pong: SIZE must be >= 8 bytes, COUNT and TIMEOUT_MS >= 1, "
                 "PERIOD_US >= 0; got %d, %d, %d, %ld\n",
                 size, n, ms, period_us);
    return 2;
  }
  lcm::LCM lc(url);
  if (!lc.good()) {
    std::fprintf(stderr, "dvf-rt-lcm: cannot open LCM at %s\n", url.c_str());
    return 1;
  }
  struct Pong {
    lcm::LCM& lc;
    const std::string& out;
    bool batch;
    std::string reply;
    int count = 0;
    std::uint64_t pending = 0;  // requests held for the next answer (batch)
    void handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
      const auto* data = static_cast<const char*>(rbuf->data);
      const size_t head = std::min<size_t>(8, rbuf->data_size);
      ++count;
      if (!batch) {
        std::copy_n(data, head, reply.begin());
        lc.publish(out, reply.data(), static_cast<unsigned>(reply.size()));
        return;
      }
      if (8 * (pending + 2) > reply.size()) return;  // no room: not answered (counted)
      std::copy_n(data, head, reply.begin() + static_cast<long>(8 * (pending + 1)));
      ++pending;
    }
    void answer() {
      std::memcpy(reply.data(), &pending, 8);
      lc.publish(out, reply.data(), static_cast<unsigned>(reply.size()));
      pending = 0;
    }
  } p{lc, out, period_us > 0, std::string(static_cast<size_t>(size), '\0')};
  lc.subscribe(in, &Pong::handle, &p);
  std::printf("ready\n");
  std::fflush(stdout);
  if (period_us == 0) {
    while (p.count < n) {
      if (lc.handleTimeout(ms) <= 0) return 1;
    }
    return 0;
  }
  // Once per period on the monotonic clock, waiting on LCM's socket to the microsecond.
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::microseconds(period_us);
  auto next = Clock::now() + period;
  auto last_message = Clock::now();
  pollfd fd{lc.getFileno(), POLLIN, 0};
  while (p.count < n) {
    const auto now = Clock::now();
    if (now >= next) {
      if (p.pending > 0) p.answer();
      next += period;
      continue;
    }
    if (now - last_message > std::chrono::milliseconds(ms)) return 1;
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(next - now);
    const timespec wait{static_cast<time_t>(left.count() / 1000000000),
                        static_cast<long>(left.count() % 1000000000)};
    if (ppoll(&fd, 1, &wait, nullptr) > 0) {
      lc.handle();
      last_message = Clock::now();
    }
  }
  if (p.pending > 0) p.answer();
  return 0;
}

int usage() {
  std::fprintf(stderr,
               "usage: dvf-rt-lcm version | fingerprints | encode-samples DIR | "
               "echo URL IN OUT COUNT TIMEOUT_MS | pong URL IN OUT SIZE COUNT TIMEOUT_MS "
               "[PERIOD_US]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string cmd = argv[1];
  if (cmd == "version" && argc == 2) {
    std::printf("liblcm %d.%d.%d\nlcm-gen %s\n", LCM_MAJOR_VERSION, LCM_MINOR_VERSION,
                LCM_MICRO_VERSION, DVF_LCM_GEN_VERSION);
    return 0;
  }
  if (cmd == "fingerprints" && argc == 2) {
    print_fingerprint<dvf_lcm::command_t>("command_t");
    print_fingerprint<dvf_lcm::controller_config_t>("controller_config_t");
    print_fingerprint<dvf_lcm::device_command_t>("device_command_t");
    print_fingerprint<dvf_lcm::ecg_t>("ecg_t");
    print_fingerprint<dvf_lcm::environment_t>("environment_t");
    print_fingerprint<dvf_lcm::joint_state_t>("joint_state_t");
    print_fingerprint<dvf_lcm::lcmt_panda_command>("lcmt_panda_command");
    print_fingerprint<dvf_lcm::lcmt_panda_status>("lcmt_panda_status");
    print_fingerprint<dvf_lcm::observation_t>("observation_t");
    print_fingerprint<dvf_lcm::proxy_state_t>("proxy_state_t");
    print_fingerprint<dvf_lcm::status_t>("status_t");
    return 0;
  }
  if (cmd == "encode-samples" && argc == 3) return encode_samples(argv[2]);
  if (cmd == "pong" && (argc == 8 || argc == 9)) {
    return pong(argv[2], argv[3], argv[4], std::atoi(argv[5]), std::atoi(argv[6]),
                std::atoi(argv[7]), argc == 9 ? std::atol(argv[8]) : 0);
  }
  if (cmd == "echo" && argc == 7) {
    return echo(argv[2], argv[3], argv[4], std::atoi(argv[5]), std::atoi(argv[6]));
  }
  return usage();
}
