// Run-time status flags: the third error tier. Code inside the real-time loop never throws;
// it returns a bit set of these flags and takes the safe behaviour documented at each flag.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dvf_rt {

enum StatusFlag : uint32_t {
  kOk = 0,
  // Reference search (reference.hpp).
  kNotConverged = 1u << 0,          // iteration cap hit; the best iterate is returned
  kAtBoundary = 1u << 1,            // minimiser at an end of an open curve
  kNonUnique = 1u << 2,             // norm flat in lambda: several minimisers; the warm one kept
  kDegenerateNormal = 1u << 3,      // normal undefined (tool at a sphere's centre): tool axis used
  kIllConditionedNormal = 1u << 4,  // |grad f| at the foot < 1e-8 of |grad f| at the tool
  kRollAmbiguous = 1u << 5,         // tool axis opposite the normal: swing axis chosen as tool x
  kBadInput = 1u << 6,              // non-finite input: the previous reference is held
  // Controller (controller.hpp).
  kSpeedLimited = 1u << 8,  // command scaled down to the speed limits (screw axis kept)
  kAccelLimited = 1u << 9,  // change of command scaled down to the acceleration limits
  kBlending = 1u << 10,     // bumpless transfer after a change of gains or modes in progress
  kBadWrench = 1u << 11,    // non-finite manual wrench: treated as zero
  // Wrench estimator (device.hpp).
  kSingular = 1u << 12,        // Jacobian near singular: damped least squares, bounded estimate
  kRejectedSample = 1u << 13,  // joint sample rejected (non-finite, time not advancing, limits)
  kGap = 1u << 14,             // samples resumed after a gap: the filter restarted
  kStale = 1u << 15,           // no sample for longer than max_gap: the estimate decays to zero
  // The real-time cycle (control/cycle.hpp): its output invariant and its inputs.
  kUnsafeCommand = 1u << 16,  // command non-finite or past a limit: replaced by a stop ramp
  kBadTiming = 1u << 17,      // non-finite or non-positive time step: the step is skipped
  kProxyHeld = 1u << 18,      // proxy step would leave SE(3) or be non-finite: pose held
  kHold = 1u << 19,           // the cycle is holding: command ramps to zero, proxy holds
  // Twist to joints (arm/twist_to_joints.hpp).
  kJointLimited = 1u << 20,      // twist scaled along its screw to what the joints' limits allow
  kArmSingular = 1u << 21,       // the twist leaves the directions the arm can move in: scaled to 0
  kLimitsInfeasible = 1u << 22,  // no acceleration keeps a joint's every limit: it brakes at
                                 // its acceleration limit, the jerk limit given up
  kTwistBent = 1u << 23,         // no multiple of the twist fits this tick: moving toward it, bent
  // The cycle with an arm (cycle/rt_cycle.hpp).
  kArmStale = 1u << 24,  // no (finite) arm state this tick: the last one is used
  // The workspace (arm/workspace.hpp).
  kWorkspace = 1u << 25,  // twist scaled along its screw to stop before a face in time
  kLastFlag = kWorkspace,
};

// Name of one flag ("ok" for kOk).
const char* status_flag_name(StatusFlag flag);
// Names of the flags set in bits, lowest bit first (not for the real-time loop: allocates).
std::vector<std::string> status_names(uint32_t bits);

}  // namespace dvf_rt
