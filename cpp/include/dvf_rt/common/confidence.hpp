// Why an environment state estimated from images is weak: the bits of environment_t's
// `confidence`, set by the heart tracker (dvf-rt track, dvf_rt.tracking) and judged by dvf-rtd
// against safety.environment_distrust (docs/environment.md). Python: dvf_rt.core.CONFIDENCE.
#pragma once

#include <cstdint>

namespace dvf_rt {

struct ConfidenceBit {
  const char* name;
  int32_t bit;
  const char* meaning;
  bool distrusted;  // in safety.environment_distrust by default
};

constexpr ConfidenceBit kConfidenceBits[] = {
    {"warming_up", 1, "not yet enough frames and beats for a forecast", true},
    {"frames_lost", 2, "no frame for longer than the tracker's frames_lost", true},
    {"outliers", 4, "the newest frames were all refused by the tracker's gate", true},
    {"ectopic", 8, "the beat in progress came premature: its shape is not the model's", false},
    {"no_ecg", 16, "no R-wave for longer than the tracker's ecg_lost", true},
};

constexpr int32_t default_distrust() {
  int32_t bits = 0;
  for (const ConfidenceBit& b : kConfidenceBits) bits |= b.distrusted ? b.bit : 0;
  return bits;
}

}  // namespace dvf_rt
