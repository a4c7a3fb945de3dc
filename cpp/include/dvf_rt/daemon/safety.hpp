// The daemon's safety state machine, judged on the cycle's clock (so it is tested in simulated
// time). DISARMED at start; ARMED on an explicit request once the joint and environment
// streams are fresh, no other daemon is on the bus and (with enable_timeout) the console's
// enabling device is held; HOLD when a stream goes stale, inputs are non-finite several times
// in a row, the loop itself stalled, another daemon appears (two controllers must never both
// drive) or the enabling device is released; ARMED again only after `rearm_after` without
// fault.
// In every state but ARMED the cycle holds: its command ramps to zero within the
// acceleration limits and the proxy comes to rest.
#pragma once

#include <cstdint>
#include <string>

#include "dvf_rt/common/confidence.hpp"

namespace dvf_rt {

// Values match status_t's SAFETY_* constants.
enum class SafetyState : int8_t { kDisarmed = 0, kArmed = 1, kHold = 2, kStopped = 3 };
const char* safety_state_name(SafetyState state);

// What an ARMED daemon does when the environment stream goes stale: HOLD, or go on with the
// reference frozen where the last state put it at the stale limit (MeasuredEnvironment's
// horizon), saying so; a fresh state makes it live again. Freeze: for a still or slow
// constraint, where stopping the tool costs more than guiding it on the last known surface.
// Retract: the frozen surface offset along its normal by retract_standoff, so the fixture backs
// the tool off to a stand-off larger than the motion's amplitude (within the controller's and
// the arm's limits) and keeps it there: for a beating surface, which goes on moving at tens of
// mm/s while the tool, held or frozen on it, would not.
enum class EnvironmentStaleAction : int8_t { kHold = 0, kFreeze = 1, kRetract = 2 };
const char* environment_stale_action_name(EnvironmentStaleAction action);
bool parse_environment_stale_action(const std::string& name, EnvironmentStaleAction* action);

struct SafetyConfig {
  double joint_stale = 0.02;        // [s] joint stream older than this: HOLD
  double environment_stale = 0.05;  // [s] environment older than this: HOLD (or frozen)
  EnvironmentStaleAction environment_stale_action = EnvironmentStaleAction::kHold;
  double retract_standoff = 0.012;  // [m] the retracted surface's offset along its normal
  // An estimated state (environment_t's sigma and confidence) is taken for none when its
  // sigma exceeds environment_sigma or its confidence has a bit of environment_distrust
  // (common/confidence.hpp): the environment then goes stale as above.
  double environment_sigma = 0.002;  // [m]
  int32_t environment_distrust = default_distrust();
  int bad_input_limit = 3;    // [-] non-finite inputs in a row that give HOLD
  double rearm_after = 0.1;   // [s] fresh data needed before HOLD returns to ARMED
  double stall_limit = 0.02;  // [s] a tick this late means the loop stalled: HOLD
  // [s] > 0: ARMED only while the console's enabling device is held, an ENABLE no older than
  // this (docs/security.md); else HOLD. 0: no enabling device (the proxy test bed).
  double enable_timeout = 0.0;
  // With an arm: its state older than this gives HOLD, as does its measured joints parting
  // by more than arm_parting from each of the commands' integrals over the last arm_stale (a
  // state as old as that is allowed), or past a joint's position limit, or its driver in a
  // reflex.
  double arm_stale = 0.02;    // [s]
  double arm_parting = 0.01;  // [rad] (the servo lags by up to 3 mrad in the robot experiment)
};

// What the machine sees at one tick.
struct SafetyInputs {
  double now = 0.0;        // [s] the tick's time on the run clock
  bool has_joint = false;  // a joint sample was ever accepted
  double t_joint = 0.0;    // [s] the newest accepted one's time
  bool has_environment = false;
  double t_environment = 0.0;           // [s] the newest accepted environment state's time
  bool environment_distrusted = false;  // states came since then, each taken for none
  int bad_in_a_row = 0;                 // [-] non-finite inputs in a row, on any input stream
  double lateness = 0.0;                // [s] how late the tick woke
  bool other_daemon = false;        // another dvf-rtd (another run id) was heard on the bus lately
  bool has_enable = false;          // an ENABLE (the enabling device held) was ever heard
  double t_enable = 0.0;            // [s] the newest one's arrival
  bool with_arm = false;            // the fixture acts on an arm
  bool has_arm = false;             // an arm state was ever accepted
  double t_arm = 0.0;               // [s] the newest accepted one's time
  const char* arm_fault = nullptr;  // the arm's own fault (reflex, past a limit, parted), or none
  bool arm = false;                 // an arm request arrived
  bool disarm = false;              // a disarm request arrived
  bool stop = false;                // the daemon is stopping
};

class SafetyMachine {
 public:
  explicit SafetyMachine(const SafetyConfig& config) : config_(config) {}
  // One tick; true when the state changed (or an arm request was refused): reason() says why.
  bool update(const SafetyInputs& in) noexcept;
  SafetyState state() const { return state_; }
  const char* reason() const { return reason_; }
  long transitions() const { return transitions_; }
  long hold_episodes() const { return hold_episodes_; }
  // Whether the reference is to be frozen at `in` (environment_stale_action = "freeze" and the
  // environment stale): the one decision the announcement and the reference both follow, at
  // the tick's time. It is frozen where the newest state puts it at freeze_time(in).
  bool freezes(const SafetyInputs& in) const noexcept {
    return config_.environment_stale_action != EnvironmentStaleAction::kHold &&
           in.has_environment && environment_stale(in);
  }
  // The frozen surface's offset along its normal [m]: retract_standoff when retracting.
  double freeze_standoff() const noexcept {
    return config_.environment_stale_action == EnvironmentStaleAction::kRetract
               ? config_.retract_standoff
               : 0.0;
  }
  double freeze_time(const SafetyInputs& in) const noexcept {
    return in.t_environment + config_.environment_stale;
  }

 private:
  // The first fault at `in`, or nullptr; a stale environment is none when `frozen_ok`.
  const char* fault(const SafetyInputs& in, bool frozen_ok) const noexcept;
  bool environment_stale(const SafetyInputs& in) const noexcept {
    return in.now - in.t_environment > config_.environment_stale;
  }
  bool go(SafetyState next, const char* why) noexcept;

  SafetyConfig config_;
  SafetyState state_ = SafetyState::kDisarmed;
  const char* reason_ = "started: waiting for an arm request";
  bool fresh_ = false;
  double fresh_since_ = 0.0;
  long transitions_ = 0;
  long hold_episodes_ = 0;
};

}  // namespace dvf_rt
