// The cycle record to and from proxy_state_t, through the record's one field list: the daemon
// publishes with to_lcm, replay reads the log with from_lcm (daemon/cycle_record.hpp).
#pragma once

#include <algorithm>
#include <cstdint>

#include "dvf_lcm/proxy_state_t.hpp"
#include "dvf_rt/daemon/cycle_record.hpp"

namespace dvf_rt {

inline void to_lcm(const CycleRecord& r, int64_t run_id, dvf_lcm::proxy_state_t* m) {
  m->utime = r.utime;
  m->seq = r.seq;
  m->run_id = run_id;
  m->schema = dvf_lcm::proxy_state_t::SCHEMA;
  m->tick = r.tick;
  m->t = r.t;
  m->num_ticks = r.num_ticks;
  const size_t n = static_cast<size_t>(r.num_ticks);
  m->joint_seq.resize(n);
  m->t_joint.resize(n);
  m->env_seq.resize(n);
  m->t_env.resize(n);
  m->config_seq.resize(n);
  m->hold.resize(n);
  m->wake.resize(n);
  m->slept.resize(n);
  for_each_field(r, *m, [](const char*, FieldRole, const auto* from, auto* to, int count) {
    std::copy(from, from + count, to);
  });
  const ArrivalLog& a = r.arrivals;
  m->num_arrivals = a.n;
  m->arrival_stream.assign(a.stream, a.stream + a.n);
  m->arrival_tick.assign(a.tick, a.tick + a.n);
  m->arrival_seq.assign(a.seq, a.seq + a.n);
  m->arrival_utime.assign(a.utime, a.utime + a.n);
  m->arrival_t_recv.assign(a.t_recv, a.t_recv + a.n);
  m->arrival_flags.assign(a.flags, a.flags + a.n);
  m->arrivals_lost = a.lost;
}

// False when the message holds more ticks or arrivals than a record can.
inline bool from_lcm(const dvf_lcm::proxy_state_t& m, CycleRecord* r) {
  if (m.num_ticks < 0 || m.num_ticks > kMaxTicksPerCycle || m.num_arrivals < 0 ||
      m.num_arrivals > kMaxArrivals) {
    return false;
  }
  r->utime = m.utime;
  r->seq = m.seq;
  r->tick = m.tick;
  r->t = m.t;
  r->num_ticks = m.num_ticks;
  for_each_field(m, *r, [](const char*, FieldRole, const auto* from, auto* to, int count) {
    std::copy(from, from + count, to);
  });
  ArrivalLog& a = r->arrivals;
  a.n = m.num_arrivals;
  a.lost = m.arrivals_lost;
  std::copy(m.arrival_stream.begin(), m.arrival_stream.end(), a.stream);
  std::copy(m.arrival_tick.begin(), m.arrival_tick.end(), a.tick);
  std::copy(m.arrival_seq.begin(), m.arrival_seq.end(), a.seq);
  std::copy(m.arrival_utime.begin(), m.arrival_utime.end(), a.utime);
  std::copy(m.arrival_t_recv.begin(), m.arrival_t_recv.end(), a.t_recv);
  std::copy(m.arrival_flags.begin(), m.arrival_flags.end(), a.flags);
  return true;
}

}  // namespace dvf_rt
