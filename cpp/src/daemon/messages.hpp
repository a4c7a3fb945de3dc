// LCM messages to the core's types, shared by the daemon and replay so that both read a
// message the same way.
#pragma once

#include "dvf_lcm/controller_config_t.hpp"
#include "dvf_lcm/environment_t.hpp"
#include "dvf_rt/control/controller.hpp"
#include "dvf_rt/reference/environment_state.hpp"

namespace dvf_rt {

inline ControllerConfig controller_config_from(const dvf_lcm::controller_config_t& m) {
  ControllerConfig c;
  c.k_p = m.k_p;
  c.k_r = m.k_r;
  c.c_r = m.c_r;
  c.c_p = m.c_p;
  c.feedforward = static_cast<FeedForward>(m.feedforward);
  c.law = static_cast<FeedbackLaw>(m.law);
  c.v_max = m.v_max;
  c.w_max = m.w_max;
  c.a_max = m.a_max;
  c.alpha_max = m.alpha_max;
  c.blend_time = m.blend_time;
  return c;
}

// The state of `m` at t_env on the run clock; false when its arrays do not fit.
inline bool environment_state_from(const dvf_lcm::environment_t& m, double t_env,
                                   EnvironmentState* state) {
  const bool fits = m.num_params >= 0 && m.num_params <= EnvironmentState::kMaxParams;
  state->kind = static_cast<EnvironmentKind>(m.kind);
  state->num_params = fits ? m.num_params : 0;
  state->t_env = t_env;
  for (int i = 0; i < state->num_params; ++i) {
    state->params[i] = m.params[i];
    state->dparams[i] = m.dparams[i];
    state->ddparams[i] = m.ddparams[i];
  }
  return fits;
}

}  // namespace dvf_rt
