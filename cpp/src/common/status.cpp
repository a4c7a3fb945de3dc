#include "dvf_rt/common/status.hpp"

namespace dvf_rt {

const char* status_flag_name(StatusFlag flag) {
  switch (flag) {
    case kOk:
      return "ok";
    case kNotConverged:
      return "not_converged";
    case kAtBoundary:
      return "at_boundary";
    case kNonUnique:
      return "non_unique";
    case kDegenerateNormal:
      return "degenerate_normal";
    case kIllConditionedNormal:
      return "ill_conditioned_normal";
    case kRollAmbiguous:
      return "roll_ambiguous";
    case kBadInput:
      return "bad_input";
    case kSpeedLimited:
      return "speed_limited";
    case kAccelLimited:
      return "accel_limited";
    case kBlending:
      return "blending";
    case kBadWrench:
      return "bad_wrench";
    case kSingular:
      return "singular";
    case kRejectedSample:
      return "rejected_sample";
    case kGap:
      return "gap";
    case kStale:
      return "stale";
    case kUnsafeCommand:
      return "unsafe_command";
    case kBadTiming:
      return "bad_timing";
    case kProxyHeld:
      return "proxy_held";
    case kHold:
      return "hold";
    case kJointLimited:
      return "joint_limited";
    case kArmSingular:
      return "arm_singular";
    case kLimitsInfeasible:
      return "limits_infeasible";
    case kTwistBent:
      return "twist_bent";
    case kArmStale:
      return "arm_stale";
    case kWorkspace:
      return "workspace";
  }
  return "unknown";
}

std::vector<std::string> status_names(uint32_t bits) {
  std::vector<std::string> names;
  for (uint32_t b = 1; b != 0 && b <= kLastFlag; b <<= 1) {
    if (bits & b) names.emplace_back(status_flag_name(static_cast<StatusFlag>(b)));
  }
  return names;
}

}  // namespace dvf_rt
