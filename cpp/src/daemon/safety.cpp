#include "dvf_rt/daemon/safety.hpp"

namespace dvf_rt {

const char* safety_state_name(SafetyState state) {
  switch (state) {
    case SafetyState::kDisarmed:
      return "DISARMED";
    case SafetyState::kArmed:
      return "ARMED";
    case SafetyState::kHold:
      return "HOLD";
    case SafetyState::kStopped:
      return "STOPPED";
  }
  return "?";
}

const char* environment_stale_action_name(EnvironmentStaleAction action) {
  switch (action) {
    case EnvironmentStaleAction::kFreeze:
      return "freeze";
    case EnvironmentStaleAction::kRetract:
      return "retract";
    case EnvironmentStaleAction::kHold:
      break;
  }
  return "hold";
}

bool parse_environment_stale_action(const std::string& name, EnvironmentStaleAction* action) {
  if (name == "hold")
    *action = EnvironmentStaleAction::kHold;
  else if (name == "freeze")
    *action = EnvironmentStaleAction::kFreeze;
  else if (name == "retract")
    *action = EnvironmentStaleAction::kRetract;
  else
    return false;
  return true;
}

namespace {
constexpr const char* kFrozen = "environment stale: reference frozen";
constexpr const char* kRetracted = "environment stale: retracting to the stand-off";
constexpr const char* kLiveAgain = "environment fresh: reference live again";
}  // namespace

const char* SafetyMachine::fault(const SafetyInputs& in, bool frozen_ok) const noexcept {
  if (in.other_daemon) return "another dvf-rtd on this bus";
  if (config_.enable_timeout > 0.0 &&
      (!in.has_enable || in.now - in.t_enable > config_.enable_timeout)) {
    return "enabling device released";
  }
  if (!in.has_joint) return "no joint sample yet";
  if (in.now - in.t_joint > config_.joint_stale) return "joint stream stale";
  if (!in.has_environment) {
    return in.environment_distrusted ? "environment distrusted (its sigma or confidence)"
                                     : "no environment state yet";
  }
  if (!frozen_ok && environment_stale(in)) {
    return in.environment_distrusted ? "environment distrusted (its sigma or confidence): stale"
                                     : "environment stale";
  }
  if (in.bad_in_a_row >= config_.bad_input_limit) return "non-finite inputs in a row";
  if (in.lateness > config_.stall_limit) return "loop stalled past the stale limit";
  if (in.with_arm) {
    if (!in.has_arm) return "no arm state yet";
    if (in.now - in.t_arm > config_.arm_stale) return "arm state stale";
    if (in.arm_fault != nullptr) return in.arm_fault;
  }
  return nullptr;
}

bool SafetyMachine::go(SafetyState next, const char* why) noexcept {
  const bool changed = next != state_ || why != reason_;
  if (next != state_) {
    ++transitions_;
    if (next == SafetyState::kHold) ++hold_episodes_;
  }
  state_ = next;
  reason_ = why;
  return changed;
}

bool SafetyMachine::update(const SafetyInputs& in) noexcept {
  if (state_ == SafetyState::kStopped) return false;
  if (in.stop) return go(SafetyState::kStopped, "stopped by a signal");
  if (in.disarm) return go(SafetyState::kDisarmed, "disarm requested");
  // Only an ARMED daemon goes on with a frozen reference: arming and re-arming want it fresh.
  const bool freeze = config_.environment_stale_action != EnvironmentStaleAction::kHold;
  const char* frozen =
      config_.environment_stale_action == EnvironmentStaleAction::kRetract ? kRetracted : kFrozen;
  const char* problem = fault(in, freeze && state_ == SafetyState::kArmed);
  switch (state_) {
    case SafetyState::kDisarmed:
      if (!in.arm) return false;
      if (problem != nullptr) {
        reason_ = problem;  // refused: the reason is published, the state stays
        return true;
      }
      return go(SafetyState::kArmed, "armed on request");
    case SafetyState::kArmed:
      if (problem != nullptr) {
        fresh_ = false;
        return go(SafetyState::kHold, problem);
      }
      if (freeze) {  // said once each way
        const bool stale = freezes(in);
        if (stale && reason_ != frozen) return go(SafetyState::kArmed, frozen);
        if (!stale && reason_ == frozen) return go(SafetyState::kArmed, kLiveAgain);
      }
      return false;
    case SafetyState::kHold:
      if (problem != nullptr) {
        fresh_ = false;
        return problem != reason_ ? go(SafetyState::kHold, problem) : false;
      }
      if (!fresh_) {
        fresh_ = true;
        fresh_since_ = in.now;
      }
      if (in.now - fresh_since_ >= config_.rearm_after) {
        return go(SafetyState::kArmed, "inputs fresh again");
      }
      return false;
    case SafetyState::kStopped:
      break;
  }
  return false;
}

}  // namespace dvf_rt
