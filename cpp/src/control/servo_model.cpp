#include "dvf_rt/control/servo_model.hpp"

#include <cmath>

#include "dvf_rt/common/check.hpp"

namespace dvf_rt {

void check_servo_model_config(const ServoModelConfig& c, const std::string& where) {
  const auto need = [&](bool ok, const std::string& what) { require(ok, where + "." + what); };
  need(std::isfinite(c.bandwidth) && c.bandwidth >= 0.0, "bandwidth must be >= 0 [Hz] (0: none)");
  need(std::isfinite(c.delay) && c.delay >= 0.0, "delay must be >= 0 [s]");
  need(std::isfinite(c.filter_cutoff) && c.filter_cutoff >= 0.0,
       "filter_cutoff must be >= 0 [Hz] (0: none)");
}

ServoLead servo_lead(const ServoModelConfig& c) {
  constexpr double kTwoPi = 2.0 * M_PI;
  ServoLead lead;
  if (c.filter_cutoff > 0.0) lead.lead_1 = 1.0 / (kTwoPi * c.filter_cutoff);
  if (c.bandwidth > 0.0) lead.lead_2 = 1.0 / std::pow(kTwoPi * c.bandwidth, 2);
  return lead;
}

}  // namespace dvf_rt
