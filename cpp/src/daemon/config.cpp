#include "dvf_rt/daemon/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>

#include "dvf_rt/common/confidence.hpp"
#include "dvf_rt/daemon/cycle_record.hpp"

namespace dvf_rt {
namespace {

enum class Check { kAny, kPositive, kNonNegative, kRotation };

// One key of the file: where it lives, its unit and meaning, how to read and show it.
struct Key {
  std::string name;  // "section.key"
  std::string unit;
  std::string doc;
  std::function<void(DaemonConfig&, const toml::node&, const std::string&)> read;
  std::function<std::string(const DaemonConfig&)> show;
};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ConfigError(where + ": " + what);
}

// The shortest form that reads back exactly, laid out as Python's repr: 0.1 (not
// 0.10000000000000001), 1000.0, 1e-05, 1.5e+300.
std::string number_text(double x) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0.0 ? "inf" : "-inf");
  char buf[48];
  int digits = 1;
  for (; digits < 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
  const int exponent = std::atoi(std::strchr(buf, 'e') + 1);
  if (exponent >= -4 && exponent < 16) {
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, digits - 1 - exponent), x);
  }
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

Key number(std::string name, std::string unit, std::string doc, double& (*get)(DaemonConfig&),
           Check check) {
  Key k{name, unit, doc, nullptr, nullptr};
  k.read = [get, check](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const std::optional<double> v = n.value<double>();
    if (!v) fail(where, "not a number; expected a number");
    const double x = *v;
    if (!std::isfinite(x)) fail(where, "not finite; expected a finite number");
    if (check == Check::kPositive && !(x > 0.0)) {
      fail(where, "is " + number_text(x) + "; expected a number > 0");
    }
    if (check == Check::kNonNegative && !(x >= 0.0)) {
      fail(where, "is " + number_text(x) + "; expected a number >= 0");
    }
    get(c) = x;
  };
  k.show = [get](const DaemonConfig& c) { return number_text(get(const_cast<DaemonConfig&>(c))); };
  return k;
}

Key integer(std::string name, std::string unit, std::string doc, int& (*get)(DaemonConfig&), int lo,
            int hi) {
  Key k{name, unit, doc, nullptr, nullptr};
  k.read = [get, lo, hi](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const std::optional<int64_t> v = n.value_exact<int64_t>();
    if (!v || *v < lo || *v > hi) {
      fail(where,
           "expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
    }
    get(c) = static_cast<int>(*v);
  };
  k.show = [get](const DaemonConfig& c) {
    return std::to_string(get(const_cast<DaemonConfig&>(c)));
  };
  return k;
}

Key text(std::string name, std::string doc, std::string& (*get)(DaemonConfig&), bool non_empty) {
  Key k{name, "", doc, nullptr, nullptr};
  k.read = [get, non_empty](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const std::optional<std::string> v = n.value_exact<std::string>();
    if (!v) fail(where, "not a string; expected a quoted string");
    if (non_empty && v->empty()) fail(where, "is empty; expected a name");
    get(c) = *v;
  };
  k.show = [get](const DaemonConfig& c) { return "\"" + get(const_cast<DaemonConfig&>(c)) + "\""; };
  return k;
}

Key flag(std::string name, std::string doc, bool& (*get)(DaemonConfig&)) {
  Key k{name, "", doc, nullptr, nullptr};
  k.read = [get](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const std::optional<bool> v = n.value_exact<bool>();
    if (!v) fail(where, "expected true or false");
    get(c) = *v;
  };
  k.show = [get](const DaemonConfig& c) {
    return get(const_cast<DaemonConfig&>(c)) ? "true" : "false";
  };
  return k;
}

Key vector3(std::string name, std::string unit, std::string doc, Vec3& (*get)(DaemonConfig&)) {
  Key k{name, unit, doc, nullptr, nullptr};
  k.read = [get](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() != 3) fail(where, "expected an array of 3 numbers");
    for (int i = 0; i < 3; ++i) {
      const std::optional<double> v = (*a)[i].value<double>();
      if (!v || !std::isfinite(*v)) fail(where, "expected an array of 3 finite numbers");
      get(c)(i) = *v;
    }
  };
  k.show = [get](const DaemonConfig& c) {
    const Vec3& v = get(const_cast<DaemonConfig&>(c));
    return "[" + number_text(v(0)) + ", " + number_text(v(1)) + ", " + number_text(v(2)) + "]";
  };
  return k;
}

// An array of finite numbers of any length (its length is checked against the model it is for).
Key numbers(std::string name, std::string unit, std::string doc,
            std::vector<double>& (*get)(DaemonConfig&)) {
  Key k{name, unit, doc, nullptr, nullptr};
  k.read = [get](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() > 64) fail(where, "expected an array of numbers");
    std::vector<double> out;
    for (const toml::node& e : *a) {
      const std::optional<double> v = e.value<double>();
      if (!v || !std::isfinite(*v)) fail(where, "expected an array of finite numbers");
      out.push_back(*v);
    }
    get(c) = out;
  };
  k.show = [get](const DaemonConfig& c) {
    std::string out = "[";
    for (const double x : get(const_cast<DaemonConfig&>(c))) {
      out += (out.size() > 1 ? ", " : "") + number_text(x);
    }
    return out + "]";
  };
  return k;
}

// An array of names of kConfidenceBits, read as their bit set.
Key confidence_bits(std::string name, std::string doc, int32_t& (*get)(DaemonConfig&)) {
  Key k{name, "-", doc, nullptr, nullptr};
  std::string names;
  for (const ConfidenceBit& b : kConfidenceBits) {
    names += (names.empty() ? "\"" : ", \"") + std::string(b.name) + "\"";
  }
  k.read = [get, names](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const toml::array* a = n.as_array();
    if (a == nullptr) fail(where, "expected an array of names from " + names);
    int32_t bits = 0;
    for (const toml::node& e : *a) {
      const std::optional<std::string> v = e.value<std::string>();
      const ConfidenceBit* found = nullptr;
      for (const ConfidenceBit& b : kConfidenceBits) {
        if (v && *v == b.name) found = &b;
      }
      if (found == nullptr) {
        fail(where, (v ? "\"" + *v + "\"" : std::string("an element")) +
                        " is not a name; expected names from " + names);
      }
      bits |= found->bit;
    }
    get(c) = bits;
  };
  k.show = [get](const DaemonConfig& c) {
    std::string out = "[";
    for (const ConfidenceBit& b : kConfidenceBits) {
      if (get(const_cast<DaemonConfig&>(c)) & b.bit) {
        out += (out.size() > 1 ? ", \"" : "\"") + std::string(b.name) + "\"";
      }
    }
    return out + "]";
  };
  return k;
}

template <typename E>
Key mode(std::string name, std::string doc, E& (*get)(DaemonConfig&),
         bool (*parse)(const std::string&, E*), const char* (*name_of)(E), std::string options) {
  Key k{name, "", doc, nullptr, nullptr};
  k.read = [get, parse, options](DaemonConfig& c, const toml::node& n, const std::string& where) {
    const std::optional<std::string> v = n.value_exact<std::string>();
    if (!v || !parse(*v, &get(c))) fail(where, "expected one of " + options);
  };
  k.show = [get, name_of](const DaemonConfig& c) {
    return "\"" + std::string(name_of(get(const_cast<DaemonConfig&>(c)))) + "\"";
  };
  return k;
}

// Every key, in the order config_as_toml prints them.
const std::vector<Key>& keys() {
  using C = DaemonConfig;
  static const std::vector<Key> all = {
      text(
          "lcm.url", "LCM provider URL", [](C& c) -> std::string& { return c.lcm_url; }, true),
      text(
          "channels.joint_state", "joint samples in (joint_state_t)",
          [](C& c) -> std::string& { return c.channels.joint_state; }, true),
      text(
          "channels.environment", "environment states in (environment_t)",
          [](C& c) -> std::string& { return c.channels.environment; }, true),
      text(
          "channels.config", "run-time controller configuration in (controller_config_t)",
          [](C& c) -> std::string& { return c.channels.config; }, true),
      text(
          "channels.command", "arm and disarm requests in (command_t)",
          [](C& c) -> std::string& { return c.channels.command; }, true),
      text(
          "channels.proxy_state", "proxy and controller state out (proxy_state_t)",
          [](C& c) -> std::string& { return c.channels.proxy_state; }, true),
      text(
          "channels.status", "status out (status_t)",
          [](C& c) -> std::string& { return c.channels.status; }, true),
      text(
          "channels.arm_status", "with an arm: its state in (Drake's lcmt_panda_status)",
          [](C& c) -> std::string& { return c.channels.arm_status; }, true),
      text(
          "channels.arm_command", "with an arm: its joint velocities out (lcmt_panda_command)",
          [](C& c) -> std::string& { return c.channels.arm_command; }, true),
      mode<ClockPolicy>(
          "clocks.joint_state",
          "joint samples' utime: send-time (another host) | wall (this host's clock) | arrival",
          [](C& c) -> ClockPolicy& { return c.clocks.joint_state; }, parse_clock_policy,
          clock_policy_name, "\"send-time\", \"wall\", \"arrival\""),
      mode<ClockPolicy>(
          "clocks.environment",
          "environment states' utime: send-time (another host) | wall (this host's clock) | "
          "arrival",
          [](C& c) -> ClockPolicy& { return c.clocks.environment; }, parse_clock_policy,
          clock_policy_name, "\"send-time\", \"wall\", \"arrival\""),
      text(
          "security.keys",
          "folder of the role keys (console, device, environment, daemon .key); \"\": an "
          "open bus, any process on it can drive the daemon",
          [](C& c) -> std::string& { return c.security.keys; }, false),
      number(
          "security.window", "s", "a signed message stamped this far from this host's clock: stale",
          [](C& c) -> double& { return c.security.window; }, Check::kPositive),
      number(
          "timing.haptic_rate", "Hz", "estimator and proxy tick",
          [](C& c) -> double& { return c.cycle.haptic_rate; }, Check::kPositive),
      number(
          "timing.control_rate", "Hz", "DVF law; divides haptic_rate",
          [](C& c) -> double& { return c.cycle.control_rate; }, Check::kPositive),
      number(
          "timing.transport_delay", "s", "command to proxy, whole ticks",
          [](C& c) -> double& { return c.cycle.transport_delay; }, Check::kNonNegative),
      number(
          "timing.status_rate", "Hz", "status reports",
          [](C& c) -> double& { return c.status_rate; }, Check::kPositive),
      number(
          "controller.k_p", "1/s", "log-feedback gain (eq. 23)",
          [](C& c) -> double& { return c.cycle.controller.k_p; }, Check::kPositive),
      number(
          "controller.k_r", "-", "rotation-translation ratio",
          [](C& c) -> double& { return c.cycle.controller.k_r; }, Check::kPositive),
      number(
          "controller.c_r", "rad/(s N m)", "rotational admittance gain",
          [](C& c) -> double& { return c.cycle.controller.c_r; }, Check::kNonNegative),
      number(
          "controller.c_p", "m/(s N)", "translational admittance gain",
          [](C& c) -> double& { return c.cycle.controller.c_p; }, Check::kNonNegative),
      mode<FeedForward>(
          "controller.feedforward", "none | dc | dft",
          [](C& c) -> FeedForward& { return c.cycle.controller.feedforward; }, parse_feedforward,
          feedforward_name, "\"none\", \"dc\", \"dft\""),
      mode<FeedbackLaw>(
          "controller.law", "separate | double_geodesic | logarithmic",
          [](C& c) -> FeedbackLaw& { return c.cycle.controller.law; }, parse_law, law_name,
          "\"separate\", \"double_geodesic\", \"logarithmic\""),
      number(
          "controller.v_max", "m/s", "proxy speed limit, 0: none",
          [](C& c) -> double& { return c.cycle.controller.v_max; }, Check::kNonNegative),
      number(
          "controller.w_max", "rad/s", "proxy angular speed limit, 0: none",
          [](C& c) -> double& { return c.cycle.controller.w_max; }, Check::kNonNegative),
      number(
          "controller.a_max", "m/s^2", "proxy acceleration limit, 0: none",
          [](C& c) -> double& { return c.cycle.controller.a_max; }, Check::kNonNegative),
      number(
          "controller.alpha_max", "rad/s^2", "proxy angular acceleration limit, 0: none",
          [](C& c) -> double& { return c.cycle.controller.alpha_max; }, Check::kNonNegative),
      number(
          "controller.blend_time", "s", "bumpless transfer after a change",
          [](C& c) -> double& { return c.cycle.controller.blend_time; }, Check::kNonNegative),
      text(
          "device.urdf", "device model, \"\": the shipped PHANToM Omni",
          [](C& c) -> std::string& { return c.urdf; }, false),
      text(
          "device.base", "base link of the chain", [](C& c) -> std::string& { return c.base; },
          true),
      text(
          "device.tip", "stylus link of the chain", [](C& c) -> std::string& { return c.tip; },
          true),
      vector3("device.rpy", "rad", "device base in the proxy's world (roll, pitch, yaw)",
              [](C& c) -> Vec3& { return c.device_rpy; }),
      number(
          "device.force_scale", "-", "device wrench to proxy wrench",
          [](C& c) -> double& { return c.cycle.force_scale; }, Check::kPositive),
      mode<EstimatorMode>(
          "estimator.mode", "sg (eq. 29) | observer (momentum observer)",
          [](C& c) -> EstimatorMode& { return c.cycle.estimator.mode; }, parse_estimator_mode,
          estimator_mode_name, "\"sg\", \"observer\""),
      number(
          "estimator.observer_gain", "1/s", "observer: K_O",
          [](C& c) -> double& { return c.cycle.estimator.observer_gain; }, Check::kPositive),
      integer(
          "estimator.velocity_window", "-", "observer: velocity filter window (odd)",
          [](C& c) -> int& { return c.cycle.estimator.velocity_window; }, 5, 401),
      integer(
          "estimator.friction_window", "-",
          "observer: longest adaptive window of the friction's velocity, 0: off",
          [](C& c) -> int& { return c.cycle.estimator.friction_window; }, 0, 1000),
      number(
          "estimator.encoder_step", "rad", "observer: encoder resolution (adaptive window band)",
          [](C& c) -> double& { return c.cycle.estimator.encoder_step; }, Check::kPositive),
      integer(
          "estimator.downsample", "-", "sg: keep every n-th joint sample",
          [](C& c) -> int& { return c.cycle.estimator.downsample; }, 1, 100),
      integer(
          "estimator.window", "-", "sg: Savitzky-Golay window (odd)",
          [](C& c) -> int& { return c.cycle.estimator.window; }, 3, 401),
      integer(
          "estimator.order", "-", "sg: Savitzky-Golay polynomial order",
          [](C& c) -> int& { return c.cycle.estimator.order; }, 2, 10),
      number(
          "estimator.damping", "-", "largest damping of the least squares",
          [](C& c) -> double& { return c.cycle.estimator.damping; }, Check::kNonNegative),
      number(
          "estimator.singular_threshold", "-", "sigma_min below which it damps",
          [](C& c) -> double& { return c.cycle.estimator.singular_threshold; }, Check::kPositive),
      number(
          "estimator.max_gap", "s", "samples further apart restart the filter",
          [](C& c) -> double& { return c.cycle.estimator.max_gap; }, Check::kPositive),
      number(
          "estimator.max_speed_factor", "-", "joint jumps past this x velocity limit rejected",
          [](C& c) -> double& { return c.cycle.estimator.max_speed_factor; }, Check::kPositive),
      text(
          "arm.urdf", "the arm the fixture acts on (docs/robot.md), \"\": none, the proxy",
          [](C& c) -> std::string& { return c.arm.urdf; }, false),
      text(
          "arm.base", "its base link (the world)", [](C& c) -> std::string& { return c.arm.base; },
          true),
      text(
          "arm.tool", "its flange link, the tool fixed on it",
          [](C& c) -> std::string& { return c.arm.tool; }, true),
      vector3("arm.tool_xyz", "m", "the tool on the flange: position",
              [](C& c) -> Vec3& { return c.arm.tool_xyz; }),
      vector3("arm.tool_rpy", "rad", "the tool on the flange: roll, pitch, yaw",
              [](C& c) -> Vec3& { return c.arm.tool_rpy; }),
      numbers("arm.acceleration", "rad/s^2", "each joint's acceleration limit (the maker's)",
              [](C& c) -> std::vector<double>& { return c.arm.acceleration; }),
      numbers("arm.jerk", "rad/s^3", "each joint's jerk limit (the maker's)",
              [](C& c) -> std::vector<double>& { return c.arm.jerk; }),
      numbers("arm.q0", "rad",
              "the joints the cycle starts from (the arm's state replaces them until ARMED)",
              [](C& c) -> std::vector<double>& { return c.arm.q0; }),
      numbers("arm.workspace", "m",
              "the box the tool's origin stays in (W): [x_min, y_min, z_min, x_max, y_max, "
              "z_max]; the twist scaled to stop before its faces, outside it (measured): "
              "HOLD; []: none",
              [](C& c) -> std::vector<double>& { return c.arm.workspace; }),
      number(
          "arm.workspace_margin", "m",
          "the commands keep this far inside the box's faces (the servo's lag, overshoot)",
          [](C& c) -> double& { return c.cycle.workspace.margin; }, Check::kNonNegative),
      number(
          "arm.workspace_deceleration", "m/s^2",
          "the tool's braking toward a face, the twist scaled down with it",
          [](C& c) -> double& { return c.cycle.workspace.deceleration; }, Check::kPositive),
      number(
          "arm.servo_bandwidth", "Hz",
          "its joint servo as the dft forecast sees it (docs/robot.md): bandwidth, 0: infinite",
          [](C& c) -> double& { return c.cycle.servo.bandwidth; }, Check::kNonNegative),
      number(
          "arm.servo_delay", "s", "its servo's command delay (whole haptic ticks), 0: none",
          [](C& c) -> double& { return c.cycle.servo.delay; }, Check::kNonNegative),
      number(
          "arm.servo_filter_cutoff", "Hz", "its servo's command low-pass, 0: none",
          [](C& c) -> double& { return c.cycle.servo.filter_cutoff; }, Check::kNonNegative),
      vector3("proxy.position", "m", "proxy start in the world",
              [](C& c) -> Vec3& { return c.proxy_position; }),
      vector3("proxy.rpy", "rad", "proxy start orientation (roll, pitch, yaw)",
              [](C& c) -> Vec3& { return c.proxy_rpy; }),
      number(
          "safety.joint_stale", "s", "joint stream older than this: HOLD",
          [](C& c) -> double& { return c.safety.joint_stale; }, Check::kPositive),
      number(
          "safety.environment_stale", "s", "environment older than this: HOLD (or frozen)",
          [](C& c) -> double& { return c.safety.environment_stale; }, Check::kPositive),
      mode<EnvironmentStaleAction>(
          "safety.environment_stale_action",
          "hold | freeze (ARMED on, the reference where the last state put it) | retract "
          "(frozen and offset along its normal by retract_standoff: the tool backs off)",
          [](C& c) -> EnvironmentStaleAction& { return c.safety.environment_stale_action; },
          parse_environment_stale_action, environment_stale_action_name,
          "\"hold\", \"freeze\", \"retract\""),
      number(
          "safety.retract_standoff", "m",
          "retract: the frozen surface's offset along its normal (more than the motion's "
          "amplitude)",
          [](C& c) -> double& { return c.safety.retract_standoff; }, Check::kPositive),
      number(
          "safety.environment_sigma", "m",
          "an environment state estimated with a larger 1-sigma is taken for none (stale)",
          [](C& c) -> double& { return c.safety.environment_sigma; }, Check::kPositive),
      confidence_bits(
          "safety.environment_distrust",
          "an environment state whose confidence has one of these is taken for none (stale)",
          [](C& c) -> int32_t& { return c.safety.environment_distrust; }),
      integer(
          "safety.bad_input_limit", "-", "non-finite inputs in a row that give HOLD",
          [](C& c) -> int& { return c.safety.bad_input_limit; }, 1, 1000),
      number(
          "safety.rearm_after", "s", "fresh data needed to leave HOLD",
          [](C& c) -> double& { return c.safety.rearm_after; }, Check::kNonNegative),
      number(
          "safety.stall_limit", "s", "a tick this late means the loop stalled: HOLD",
          [](C& c) -> double& { return c.safety.stall_limit; }, Check::kPositive),
      number(
          "safety.enable_timeout", "s",
          "ARMED only while the console's enabling device was heard this recently (command_t "
          "ENABLE), else HOLD; 0: none required",
          [](C& c) -> double& { return c.safety.enable_timeout; }, Check::kNonNegative),
      number(
          "safety.arm_stale", "s", "with an arm: its state older than this: HOLD",
          [](C& c) -> double& { return c.safety.arm_stale; }, Check::kPositive),
      number(
          "safety.arm_parting", "rad",
          "with an arm: measured joints this far from each of the commands' integrals over the "
          "last safety.arm_stale: HOLD",
          [](C& c) -> double& { return c.safety.arm_parting; }, Check::kPositive),
      flag("realtime.enabled", "SCHED_FIFO and mlockall when permitted (a warning when not)",
           [](C& c) -> bool& { return c.realtime; }),
      integer(
          "realtime.priority", "-", "SCHED_FIFO priority", [](C& c) -> int& { return c.priority; },
          1, 99),
      integer(
          "realtime.cpu", "-", "CPU of the real-time thread, LCM threads kept off it; -1: any",
          [](C& c) -> int& { return c.cpu; }, -1, 1023),
      number(
          "run.duration", "s", "stop after this long, 0: at SIGINT/SIGTERM",
          [](C& c) -> double& { return c.duration; }, Check::kNonNegative),
  };
  return all;
}

const Key* find_key(const std::string& name) {
  for (const Key& k : keys())
    if (k.name == name) return &k;
  return nullptr;
}

void read_table(DaemonConfig& c, const toml::table& table, const std::string& source) {
  for (const auto& [section, node] : table) {
    const std::string sec(section.str());
    if (sec == "peers") continue;  // dvf-rt up's peers (environment, device): not the daemon's
    const toml::table* inner = node.as_table();
    if (inner == nullptr) fail(source + ":" + sec, "expected a [" + sec + "] table");
    for (const auto& [name, value] : *inner) {
      const std::string key = sec + "." + std::string(name.str());
      const Key* k = find_key(key);
      if (k == nullptr) fail(source + ":" + key, "unknown key; dvf-rtd --print-config lists them");
      k->read(c, value, source + ":" + key);
    }
  }
}

// The conditions that tie keys together.
void check_whole(DaemonConfig& c) {
  const std::string& s = c.source;
  c.cycle.estimator.sample_rate = c.cycle.haptic_rate;
  if (c.cycle.control_rate > c.cycle.haptic_rate ||
      whole_ticks(1.0 / c.cycle.control_rate, c.cycle.haptic_rate) <= 0) {
    fail(s + ":timing.control_rate",
         number_text(c.cycle.control_rate) + " Hz does not divide haptic_rate " +
             number_text(c.cycle.haptic_rate) + " Hz; expected haptic_rate / n");
  }
  if (whole_ticks(1.0 / c.cycle.control_rate, c.cycle.haptic_rate) > kMaxTicksPerCycle) {
    const std::string most = std::to_string(kMaxTicksPerCycle);
    fail(s + ":timing.control_rate", "more than " + most +
                                         " haptic ticks per control cycle (what a record "
                                         "holds); expected control_rate >= haptic_rate / " +
                                         most);
  }
  if (whole_ticks(c.cycle.transport_delay, c.cycle.haptic_rate) < 0) {
    fail(s + ":timing.transport_delay", "not a whole number of haptic ticks");
  }
  const double period = 1.0 / c.cycle.control_rate;
  if (const char* problem = config_problem(c.cycle.controller, period)) {
    fail(s + ":controller", problem);
  }
  if (c.cycle.estimator.window % 2 == 0 || c.cycle.estimator.window < c.cycle.estimator.order + 2) {
    fail(s + ":estimator.window", "expected an odd number of samples >= order + 2");
  }
  if (c.status_rate > c.cycle.haptic_rate) {
    fail(s + ":timing.status_rate", "expected at most haptic_rate");
  }
  const ServoModelConfig& servo = c.cycle.servo;
  if (c.arm.urdf.empty() && !servo.perfect()) {
    fail(s + ":arm.servo_*", "a servo model without an arm; expected arm.urdf, or all zero");
  }
  if (whole_ticks(servo.delay, c.cycle.haptic_rate) < 0) {
    fail(s + ":arm.servo_delay", "not a whole number of haptic ticks");
  }
  c.cycle.device_to_proxy = rotation_from_rpy(c.device_rpy);
}

}  // namespace

DaemonConfig load_daemon_config(const std::string& file, const std::vector<std::string>& sets) {
  DaemonConfig c;
  if (!file.empty()) {
    c.source = file;
    toml::table table;
    try {
      table = toml::parse_file(file);
    } catch (const toml::parse_error& e) {
      const auto& where = e.source().begin;
      fail(file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column),
           std::string(e.description()) + "; expected TOML");
    }
    read_table(c, table, file);
  }
  for (const std::string& set : sets) {
    const size_t eq = set.find('=');
    if (eq == std::string::npos) fail("--set " + set, "expected KEY=VALUE, e.g. controller.k_p=20");
    const std::string key = set.substr(0, eq);
    const Key* k = find_key(key);
    if (k == nullptr) fail("--set " + key, "unknown key; dvf-rtd --print-config lists them");
    toml::table snippet;
    try {
      snippet = toml::parse("v = " + set.substr(eq + 1));
    } catch (const toml::parse_error& e) {
      fail("--set " + key,
           std::string(e.description()) + "; expected a TOML value (strings in quotes)");
    }
    k->read(c, *snippet.get("v"), "--set " + key);
  }
  check_whole(c);
  return c;
}

std::string config_as_toml(const DaemonConfig& c) {
  std::string out, section;
  for (const Key& k : keys()) {
    const std::string sec = k.name.substr(0, k.name.find('.'));
    if (sec != section) {
      out += (out.empty() ? "[" : "\n[") + sec + "]\n";
      section = sec;
    }
    const std::string unit = k.unit.empty() || k.unit == "-" ? "" : " [" + k.unit + "]";
    out += k.name.substr(sec.size() + 1) + " = " + k.show(c) + "  # " + k.doc + unit + "\n";
  }
  return out;
}

}  // namespace dvf_rt
