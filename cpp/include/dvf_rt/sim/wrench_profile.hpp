// Scripted manual wrenches: the operator's hand for experiments without hardware.
// A profile gives the moment and force (m, f) the hand applies at the tool tip, in world axes
// (the paper's operator pushes "along x in the inertial frame"); body_wrench() turns it into
// F^b = (R^T m, R^T f), the wrench in the tool frame of eq. 19.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <random>
#include <vector>

#include "dvf_rt/math/se3.hpp"

namespace dvf_rt {

// kFigureEightTwist: the figure-eight drag while twisting the pen, as a person's hand does: a
// moment about the shaft (r_z) M sin(wt + pi/3) and a wobble across it (about r_x)
// M/2 sin(3wt), at a harmonic the drag (w, 2w) does not have: the hand's across-shaft moment
// is its own, not locked to the turn of the surface's normal under the drag (Table 4's RFI).
// kCircle: a force turning in the tangent plane, F (-sin wt r_x + cos wt r_y): the tool is
// driven round a circle (Fig. 7).
enum class WrenchKind {
  kNone,
  kConstant,
  kSinusoid,
  kFigureEight,
  kPivot,
  kNoise,
  kFigureEightTwist,
  kCircle
};
enum class Intensity { kLow, kMedium, kHigh };  // amplitude x 0.5, 1, 2

// Their names, indexed by the enum's value (the command line's and Python's spelling).
constexpr const char* kWrenchKindNames[] = {"none",  "constant", "sinusoid",      "figure8",
                                            "pivot", "noise",    "figure8_twist", "circle"};
constexpr const char* kIntensityNames[] = {"low", "medium", "high"};
static_assert(std::size(kWrenchKindNames) == static_cast<size_t>(WrenchKind::kCircle) + 1);
static_assert(std::size(kIntensityNames) == static_cast<size_t>(Intensity::kHigh) + 1);

struct WrenchProfileConfig {
  WrenchKind kind = WrenchKind::kSinusoid;
  Intensity intensity = Intensity::kMedium;
  Vec3 axis = Vec3::UnitX();  // force direction (constant, sinusoid) or moment axis (pivot)
  double frequency = 0.5;     // [Hz] sinusoid, figure-eight, pivot, circle
  double force = 0.1;         // [N] medium force amplitude (c_p = 0.1 m/(s N): 10 mm/s)
  double moment = 0.5;        // [N m] medium moment amplitude (c_r = 0.1: 0.05 rad/s)
  double noise_cutoff = 2.0;  // [Hz] band limit of the noise
  uint64_t seed = 0;          // noise seed
};

// Throws std::invalid_argument "<where>: ..." for a bad profile.
void check_profile(const WrenchProfileConfig& config, const char* where);

class WrenchProfile {
 public:
  explicit WrenchProfile(const WrenchProfileConfig& config);  // throws on a bad config
  // (m, f) at the tip, world axes, at time t; call once per sample with increasing t and a
  // fixed dt (the noise filter advances one step per call). g_d is the current reference:
  // the figure-eight is drawn in its tangent plane (axes r_x, r_y).
  Vec6 sample(double t, double dt, const SE3& g_d);

 private:
  WrenchProfileConfig config_;
  double scale_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Vec6 stage1_ = Vec6::Zero(), stage2_ = Vec6::Zero();
};

// n = round(duration rate) samples of a profile at `rate` [Hz], (m, f) at the tip in world
// axes, drawn against the fixed reference frame g_d. Throws for a bad duration or rate.
std::vector<Vec6> sample_profile(const WrenchProfileConfig& config, double duration, double rate,
                                 const SE3& g_d);

// F^b = Ad*_g F^s for a wrench (m, f) applied at the tool origin in world axes: (R^T m, R^T f).
Vec6 body_wrench(const SE3& g, const Vec6& F_world_at_tip);

}  // namespace dvf_rt
