#include "dvf_rt/daemon/clock_policy.hpp"

namespace dvf_rt {
namespace {
struct Named {
  ClockPolicy policy;
  const char* name;
};
constexpr Named kNames[] = {
    {ClockPolicy::kSendTime, "send-time"},
    {ClockPolicy::kWall, "wall"},
    {ClockPolicy::kArrival, "arrival"},
};
}  // namespace

bool parse_clock_policy(const std::string& name, ClockPolicy* policy) {
  for (const Named& n : kNames) {
    if (name == n.name) {
      *policy = n.policy;
      return true;
    }
  }
  return false;
}

const char* clock_policy_name(ClockPolicy policy) {
  for (const Named& n : kNames) {
    if (n.policy == policy) return n.name;
  }
  return "?";
}

}  // namespace dvf_rt
